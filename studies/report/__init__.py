"""The study's outputs: ``results.json``, ``report.md`` and a self-contained ``report.html``.

All three come from one typed :class:`~chisel.studies.study.StudyResult`: ``results.json`` is
its ``to_dict()`` (NaN as null), the markdown is rendered from the result itself
(:mod:`chisel.studies.report.markdown`; a STEP chisel's: :mod:`chisel.studies.report.markdown_cad`)
and the HTML from the markdown (:mod:`chisel.studies.report.html`). The pictures were written
by the study (:mod:`chisel.studies.report.figures`). Every file goes through
:mod:`chisel.studies.report.output`'s atomic writers.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from chisel.studies.report.html import render_html
from chisel.studies.report.markdown import render_markdown
from chisel.studies.report.output import write_json, write_text


def write_report(result: Any, out: Path) -> dict[str, str]:
    """Write results.json, report.md and report.html of ``result`` into ``out``; their paths.

    ``result`` is a :class:`~chisel.studies.study.StudyResult` or, from ``study --cad``, a
    :class:`~chisel.studies.cad_study_types.CadStudyResult` (its own report,
    :mod:`chisel.studies.report.markdown_cad`).
    """
    from chisel.studies.cad_study_types import CadStudyResult
    from chisel.studies.report.markdown_cad import render_cad_markdown

    cad = isinstance(result, CadStudyResult)
    markdown = render_cad_markdown(result) if cad else render_markdown(result)
    paths = {"results": write_json(out / "results.json", result.to_dict()),
             "markdown": write_text(out / "report.md", markdown),
             "html": write_text(out / "report.html", render_html(markdown, out))}
    return {k: str(v) for k, v in paths.items()}
