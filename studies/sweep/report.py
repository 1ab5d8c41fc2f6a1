"""The sweep's summary: ``DIR/summary.json`` (every number) and ``DIR/report.md`` (read from it).

:func:`summarise` gathers a :class:`SweepSummary` from a finished run; :func:`write_report`
saves the figures, the JSON and the markdown, each atomically.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from chisel.geometry import ChiselParams
from chisel.studies.report.output import context, save_figure, with_context, write_json, write_text
from chisel.studies.sweep.analysis import Indices, good_enough, sensitivity
from chisel.studies.sweep.design import base_dict, design_cases
from chisel.studies.sweep.plots import frequency_figure, map_figure
from chisel.studies.sweep.run import SweepRun
from chisel.studies.sweep.spec import SweepSpec


@dataclass(frozen=True, kw_only=True)
class SweepSummary:
    """What ``summary.json`` holds."""

    spec: SweepSpec
    base: ChiselParams
    run: SweepRun
    indices: tuple[Indices, ...]
    good: tuple[dict[str, Any], ...]  #: see :func:`chisel.studies.sweep.analysis.good_enough`

    def to_dict(self, figures: Sequence[Path] = (),
                ctx: dict[str, Any] | None = None) -> dict[str, Any]:
        """JSON data after the context block ``ctx`` (tool version, parameters, options).

        Default ``ctx``: :func:`chisel.studies.report.output.context` of the base chisel and
        the spec.
        """
        run = self.run
        failures = [{"index": r.index, "values": dict(r.values), "error": r.error}
                    for r in run.results if r.status != "ok"]
        ctx = ctx or context(base_dict(self.base), {"spec": self.spec.to_dict()})
        return with_context(ctx, {
                "spec": self.spec.to_dict(),
                "cases": {"total": len(run.results), "ok": len(run.results) - run.failed,
                          "failed": run.failed, "computed": run.computed, "loaded": run.loaded,
                          "lost": run.lost},
                "seconds": run.seconds, "worker_threads": run.workers, "table": str(run.table),
                "sensitivity": [i.to_dict() for i in self.indices],
                "good_enough": {"threshold": self.spec.threshold, "modes": list(self.good)},
                "failures": failures, "figures": [str(f) for f in figures]})


def summarise(spec: SweepSpec, base: ChiselParams, run: SweepRun) -> SweepSummary:
    """Sensitivity indices and the good-enough shares of a finished run."""
    cases = design_cases(spec)
    return SweepSummary(spec=spec, base=base, run=run,
                        indices=tuple(sensitivity(spec, cases, run.results)),
                        good=tuple(good_enough(spec, run.results)))


def write_report(summary: SweepSummary, out: str | Path,
                 ctx: dict[str, Any] | None = None) -> dict[str, Any]:
    """Write the figures, ``summary.json`` and ``report.md`` into ``out``; return the JSON.

    ``ctx``: the JSON context block (default: see :meth:`SweepSummary.to_dict`).
    """
    out = Path(out)
    figures = [save_figure(frequency_figure(summary.spec, summary.run.results),
                           out / "frequencies.png", dpi=110)]
    fig = map_figure(summary.spec, summary.run.results)
    if fig is not None:
        figures.append(save_figure(fig, out / "good_enough.png", dpi=110))
    data = summary.to_dict(figures, ctx)
    write_json(out / "summary.json", data)
    write_text(out / "report.md", markdown(data))
    return data


def sensitivity_table(entries: Sequence[dict[str, Any]]) -> str:
    """Markdown table: one row per output, S1 ± conf (and ST ± conf) per parameter."""
    if not entries:
        return "No sensitivity indices (a grid design, or too few cases).\n"
    names = [p["name"] for p in entries[0]["parameters"]]
    total = "ST" in entries[0]["parameters"][0]
    head = "| output | " + " | ".join(f"{n}: S1" + (" / ST" if total else "")
                                     for n in names) + " |"
    lines = [head, "|" + " --- |" * (len(names) + 1)]
    for e in entries:
        cells = [f"{p['S1']:.2f} ± {p['S1_conf']:.2f}" + (
            f" / {p['ST']:.2f} ± {p['ST_conf']:.2f}" if total else "") for p in e["parameters"]]
        lines.append(f"| {e['output']} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def markdown(data: dict[str, Any]) -> str:
    """The report, every number read from the summary JSON ``data``."""
    c, spec = data["cases"], data["spec"]
    lines = [f"# Design sweep (chisel {data['tool']['version']}, {data['created']})", "",
             f"Design `{spec['design']}` over {', '.join(spec['parameters'])}; models "
             f"{', '.join(spec['models'])} (3D: certified graded P2 levels from h = "
             f"{spec['h_mm']:g} mm to rtol {spec['rtol']:g}). "
             f"{c['total']} cases: {c['ok']} ok, {c['failed']} failed; {c['computed']} "
             f"computed and {c['loaded']} from the cache in {data['seconds']:.1f} s on "
             f"{data['worker_threads']} worker thread(s). Table: `{Path(data['table']).name}`.",
             "", "## Sensitivity (95 % intervals)", "", sensitivity_table(data["sensitivity"]),
             "## Where the paper's 15-element rod (and the informed rod) is good enough", "",
             f"Share of cases with |f_rod / f_ref − 1| ≤ "
             f"{100 * data['good_enough']['threshold']:g} %:", "",
             "| rod | mode | reference | cases | share | error range |",
             "| --- | --- | --- | --- | --- | --- |"]
    for m in data["good_enough"]["modes"]:
        share = "n/a" if m["good_share"] is None else f"{100 * m['good_share']:.0f} %"
        span = "n/a" if m["max_error"] is None else \
            f"{100 * m['min_error']:.2f}–{100 * m['max_error']:.2f} %"
        lines.append(f"| {m['rod']} | {m['mode']} | {m['reference']} | {m['cases']} | {share} "
                     f"| {span} |")
    lines.append("")
    for f in data["figures"]:
        lines += [f"![{Path(f).stem}]({Path(f).name})", ""]
    if data["failures"]:
        lines += ["## Failed cases", ""]
        lines += [f"- case {f['index']} {f['values']}: {f['error']}" for f in data["failures"]]
    return "\n".join(lines) + "\n"
