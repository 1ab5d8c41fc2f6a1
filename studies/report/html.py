"""The report's markdown as one self-contained HTML page, pictures embedded as base64 data.

Handles the subset of markdown :mod:`chisel.studies.report.markdown` writes: headings, pipe
tables, bullet lists, paragraphs, ``**bold**`` and images (``![alt](path)``, read from the
output directory), so the page can be mailed as one file. A paragraph that is only a link to a
page of the output directory (``[text](viewer.html)``: the mode viewer) is embedded whole, as
an ``<iframe srcdoc>``.
"""

from __future__ import annotations

import base64
import html
import re
from pathlib import Path

_IMAGE = re.compile(r"!\[([^\]]*)\]\(([^)]+)\)")
_MIME = {".png": "image/png", ".gif": "image/gif"}
_PAGE = re.compile(r"^\[([^\]]+)\]\(([^)/]+\.html)\)$")


def _inline(text: str, out: Path) -> str:
    def image(m: re.Match) -> str:
        path = out / m.group(2)
        data = base64.b64encode(path.read_bytes()).decode()
        return (f'<img alt="{html.escape(m.group(1))}" title="{html.escape(m.group(1))}" '
                f'src="data:{_MIME[path.suffix]};base64,{data}" style="max-width:100%">')

    text = html.escape(text, quote=False)
    text = re.sub(r"\*\*([^*]+)\*\*", r"<b>\1</b>", text)
    return _IMAGE.sub(image, text)


def _block(block: str, out: Path) -> str:
    if block.startswith("#"):
        level = len(block) - len(block.lstrip("#"))
        return f"<h{level}>{_inline(block[level:].strip(), out)}</h{level}>"
    lines = block.splitlines()
    if lines[0].startswith("|"):
        cells = [[c.strip() for c in ln.strip("|").split("|")] for ln in lines if "---|" not in ln]
        head = "".join(f"<th>{_inline(c, out)}</th>" for c in cells[0])
        body = "".join("<tr>" + "".join(f"<td>{_inline(c, out)}</td>" for c in row) + "</tr>"
                       for row in cells[1:])
        return f"<table><tr>{head}</tr>{body}</table>"
    page = _PAGE.match(block)
    if page:
        return (f'<iframe title="{html.escape(page.group(1))}" style="width:100%;height:540px;'
                f'border:0" srcdoc="{html.escape((out / page.group(2)).read_text())}"></iframe>')
    if lines[0].startswith("- "):
        return "<ul>" + "".join(f"<li>{_inline(ln[2:], out)}</li>" for ln in lines) + "</ul>"
    return f"<p>{_inline(block, out)}</p>"


def render_html(markdown: str, out: Path) -> str:
    """Self-contained HTML of the report's markdown, images embedded (read from ``out``)."""
    body = "\n".join(_block(b.strip(), out) for b in markdown.split("\n\n") if b.strip())
    style = ("body{font-family:sans-serif;max-width:1100px;margin:auto}table{border-collapse:"
             "collapse;margin:1em 0}td,th{border:1px solid #bbb;padding:2px 6px;"
             "text-align:right}")
    return (f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>Chisel study</title>"
            f"<style>{style}</style></head><body>\n{body}\n</body></html>\n")
