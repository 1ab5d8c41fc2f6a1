"""What the tool writes: the study's report and results, pictures, exchange files.

:func:`write_report` writes ``results.json``, ``report.md`` and a self-contained
``report.html``, all three from one typed :class:`~chisel.studies.study.StudyResult`:
``results.json`` is its ``to_dict()`` (NaN as null), the markdown is rendered from the result
itself (:mod:`.markdown`) and the HTML from the markdown (:mod:`.html`). The rest of the room:

* :mod:`.figures`: the matplotlib figures and the mode pictures a study writes;
* :mod:`.render`: off-screen PNG/GIF of mode shapes; :mod:`.viewer` (+ ``viewer.js``): the
  report's in-browser mode viewer;
* :mod:`.modeset`, :mod:`.paraview`: every 3D mode as UFF 55 and as a ParaView collection;
* :mod:`.plots`, :mod:`.measurement_figure`, :mod:`.stabplot`: strain, 3D gauge and
  stabilisation figures;
* :mod:`.output`: atomic file writers, JSON, the context block, locks.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from chisel.studies.study import StudyResult


def write_report(result: StudyResult, out: Path) -> dict[str, str]:
    """Write results.json, report.md and report.html of ``result`` into ``out``; their
    paths."""
    from chisel.studies.report.html import render_html
    from chisel.studies.report.markdown import render_markdown
    from chisel.studies.report.output import write_json, write_text

    markdown = render_markdown(result)
    paths = {"results": write_json(out / "results.json", result.to_dict()),
             "markdown": write_text(out / "report.md", markdown),
             "html": write_text(out / "report.html", render_html(markdown, out))}
    return {k: str(v) for k, v in paths.items()}
