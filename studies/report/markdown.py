"""The study's report as markdown, from the typed :class:`~chisel.studies.study.StudyResult`.

Every number goes through :func:`num`, :func:`pct` or :func:`sci`, so what a reader sees is a
value of ``results.json`` (the same result's ``to_dict()``) printed to a stated precision; a
missing or non-finite value prints as "n/a".
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
from chisel.fem1d import PAPER_ELEMENTS
from chisel.geometry import ChiselParams
from chisel.studies.convergence.richardson import CONVERGED_REL, ConvergenceResult
from chisel.studies.paper import PAPER, discrepancies, rel

PAPER_ROD_ELEMENTS = sum(PAPER_ELEMENTS)  #: elements of the paper's rod


def _missing(value: Any) -> bool:
    return value is None or not math.isfinite(float(value))


def num(value: Any, digits: int = 1) -> str:
    """A number with ``digits`` decimals ("n/a" for a missing value)."""
    return "n/a" if _missing(value) else f"{float(value):.{digits}f}"


def pct(value: Any, digits: int = 2, *, signed: bool = True) -> str:
    """A relative value as a (signed) percentage with ``digits`` decimals."""
    sign = "+" if signed else ""
    return "n/a" if _missing(value) else f"{100.0 * float(value):{sign}.{digits}f} %"


def sci(value: Any) -> str:
    """Three significant digits."""
    return "n/a" if _missing(value) else f"{float(value):.3g}"


def table(header: Sequence[str], rows: Sequence[Sequence[str]]) -> str:
    """A markdown table."""
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(map(str, r)) + " |" for r in rows]
    return "\n".join(lines)


def solve_sentence(c: Any) -> str:
    """How the 3D modes of a comparison ``c`` were found (mesh, cutoff, inertia count)."""
    m = c.mesh
    return (f"3D: P{m.order} tetrahedra, {m.nodes} nodes, {m.dofs} DOFs, mesh size "
            f"{num(m.h_mm)} mm; every mode below {num(c.cutoff_hz, 0)} Hz was found "
            f"({c.modes_below_cutoff} modes, checked by the inertia count), and the axial ones "
            "picked by their axial kinetic energy.")


def _comparison_section(r: Any) -> list[str]:
    c, t1 = r.compare, PAPER["table1_hz"]
    rows = [[a.mode, num(t1[i], 0), num(a.f1d_hz), num(a.f1d_fine_hz), num(a.f3d_hz),
             pct(a.rel_diff), pct(a.rel_diff_fine), num(a.mac, 4), a.mode_index_3d]
            for i, a in enumerate(c.axial)]
    worst = max(c.axial, key=lambda a: abs(a.rel_diff))
    fine = max(c.axial, key=lambda a: abs(a.rel_diff_fine))
    return [
        "## How close is the 1D model to 3D?",
        solve_sentence(c),
        table(["mode", "paper Table 1 [Hz]", "1D, paper's rod [Hz]", "1D converged [Hz]",
               "3D [Hz]", "3D vs paper's rod", "3D vs converged 1D", "MAC", "3D mode no."],
              rows),
        f"The paper's rod differs from 3D by up to {pct(worst.rel_diff)} (mode "
        f"{worst.mode}); a converged rod with the same areas by at most "
        f"{pct(fine.rel_diff_fine)} (mode {fine.mode}). MAC compares the rod's shape "
        "with the cross-section-averaged 3D axial displacement.",
    ]


def _why_section(r: Any) -> list[str]:
    conv: ConvergenceResult = r.convergence_1d
    labels = conv.first_converged_labels
    disc = [[k + 1, num(conv.frequencies_hz[0, k]), num(conv.extrapolated_hz[k], 2),
             pct(conv.relative_errors[0, k]), labels[k] or "not reached"]
            for k in range(conv.n_modes)]
    aa = r.compare.area_assumptions
    cases = [[case.measured_sections, case.paper_assumption]
             + [pct(x, 3) for x in aa.rel_diff_vs_nominal(case)] for case in aa.cases]
    modes = [f"mode {k + 1}" for k in range(len(aa.gap_rel))]
    out = [
        "## Why they differ",
        f"**Discretisation of the paper's rod.** The {PAPER_ROD_ELEMENTS}-element rod's error "
        "against the converged (Richardson-extrapolated) rod, and the level where the error "
        f"first falls below {pct(CONVERGED_REL, 1, signed=False)}:",
        table(["mode", f"{PAPER_ROD_ELEMENTS} elements [Hz]", "converged [Hz]", "error",
               "converged at"], disc),
        "**Area assumptions.** The converged rod with each section's areas taken from the CAD "
        "solid instead of the paper's assumptions (change of frequency; the 1D-3D gap of the "
        "converged nominal rod is " + ", ".join(pct(g) for g in aa.gap_rel) + "):",
        table(["measured", "paper's assumption", *modes], cases),
    ]
    budget = r.compare.error_budget
    if budget:
        out += ["**Error budget** (3D against the exact rod on simpler solids):",
                table(["solid", *modes], [[b.solid] + [pct(x) for x in b.rel_diff]
                                          for b in budget])]
    return out


def _sweep_table(s: ConvergenceResult) -> str:
    modes = range(s.n_modes)
    err = s.relative_errors
    header = ["level", "DOFs"] + [f"mode {k + 1} [Hz]" for k in modes]
    rows = [[lab, int(s.dofs[i])] + [f"{num(s.frequencies_hz[i, k])} ({pct(err[i, k], 3)})"
                                     for k in modes]
            for i, lab in enumerate(s.level_labels)]
    rows.append(["observed order", f"theory {num(s.theory_order, 0)}"]
                + [num(s.observed_order[k], 2) for k in modes])
    rows.append(["extrapolated", ""] + [f"{num(s.extrapolated_hz[k], 1)} ± "
                                        f"{sci(s.extrapolation_error_hz[k])}" for k in modes])
    rows.append([f"first below {pct(CONVERGED_REL, 1, signed=False)}", ""]
                + [lab or "not reached" for lab in s.first_converged_labels])
    return table(header, rows)


def _geometry_table(g: Any) -> str:
    rows = [[num(h), int(d), pct(v, 3)] + [f"{num(f)} ({pct(a, 3)} / {pct(b, 3)})"
                                           for f, a, b in zip(fr, da, gb, strict=True)]
            for h, d, v, fr, da, gb in zip(g.h_mm, g.dofs, g.volume_rel_error,
                                           g.frequencies_hz, g.discretisation_rel,
                                           g.geometry_rel, strict=True)]
    return table(["base h [mm]", "DOFs", "volume error",
                  *[f"mode {k + 1}: f (discretisation / geometry)"
                    for k in range(np.shape(g.frequencies_hz)[1])]], rows)


def _convergence_section(r: Any) -> list[str]:
    c3 = r.convergence_3d
    out = ["## How converged are the 3D numbers?",
           f"Discretisation error: nested uniform refinement of one base mesh of the "
           f"{c3.solid} (the faceted surface is fixed, h halves per level). Theory for a "
           "smooth mode: P1 eigenvalue errors O(h^2), P2 O(h^4). A clamp where the fixed face "
           "meets a free face is singular when the Poisson ratio is above zero, and both "
           "orders then fall towards about one.",
           f"![3D convergence]({r.figures.convergence_3d})"]
    for s in c3.sweeps:
        out += [f"**{s.model}**", _sweep_table(s)]
        if s.stopped:
            out.append(f"Sweep stopped: {s.stopped}.")
    if c3.geometry is not None:
        out += ["Geometry (faceting) error: independent meshes per base size, P2; the "
                "discretisation part is scaled from the refinement sweep and removed, the rest "
                "is relative to the finest mesh:", _geometry_table(c3.geometry)]
    out += _certified_lines(getattr(r, "certified", None))
    out.append(f"![1D convergence]({r.figures.convergence_1d})")
    return out


def _certified_lines(c: Any) -> list[str]:
    """The certified 3D frequencies and their gaps with error bars (none if not run): to both
    rods, or, on a STEP chisel (no paper rod), to its own sliced rod."""
    if c is None:
        return []
    f = c.frequencies
    levels = table(["level", "h [mm]", "DOFs", "volume error",
                    *[f"axial {k + 1} [Hz]" for k in range(len(f.frequencies_hz))]],
                   [[i + 1, num(lv.h_mm, 2), lv.dofs, sci(lv.volume_rel_error),
                     *[num(x, 2) for x in lv.axial_hz]] for i, lv in enumerate(f.levels)])
    rods = [("3D/converged rod - 1", c.gaps_converged_rod)] if c.gaps_paper_rod is None else [
        ("3D/paper rod - 1", c.gaps_paper_rod), ("3D/converged rod - 1", c.gaps_converged_rod)]
    rows = [[k + 1, f"{num(f3, 1)} ± {num(e, 1)}", pct(e / f3, 3, signed=False), num(q, 2),
             *[x for _, gaps in rods for x in (
                 f"{pct(gaps[k].gap, 3)} ± {pct(gaps[k].gap_error, 3, signed=False)}",
                 "yes" if gaps[k].sign_resolved else "NO")]]
            for k, (f3, e, q) in enumerate(zip(f.frequencies_hz, f.errors_hz, f.orders,
                                               strict=True))]
    return ["### Certified 3D frequencies",
            "Graded, curved (isoparametric P2), deterministic gmsh meshes of the same solid, "
            "refined by 1/sqrt(2) in h; the error bar is twice the Richardson estimate from "
            f"the last three levels with the observed order capped at 2 ({f.stop_reason}, "
            f"request {pct(f.rtol, 3, signed=False)}).", levels,
            table(["mode", "3D [Hz]", "error bar", "order (h)",
                   *[x for name, _ in rods for x in (name, "sign resolved")]], rows)]


def _damping_section(r: Any) -> list[str]:
    rows = [[d.mode, num(d.xi_1d, 4), num(d.xi_3d, 4), num(d.xi_3d_projected, 4),
             num(d.damped_f1d_hz), num(d.damped_f3d_hz)] for d in r.compare.damping.rows]
    law = r.compare.damping_law
    return ["## What the damping does",
            f"The Rayleigh law alpha = {num(law.coefficients.alpha, 1)} 1/s and beta = "
            f"{sci(law.coefficients.beta)} s ({law.source}) gives each mode "
            "its own damping ratio xi = alpha/(2 omega) + beta omega/2; the 3D check projects "
            "C = alpha M + beta K on the 3D mode.",
            table(["mode", "xi (1D)", "xi (3D)", "xi (3D, projected C)", "damped f 1D [Hz]",
                   "damped f 3D [Hz]"], rows),
            f"![Fig. 6]({r.figures.fig6})", *_gauge_3d_lines(r)]


def _gauge_3d_lines(r: Any) -> list[str]:
    """The Fig. 6 3D panel and its numbers (none when the study made no 3D gauge record)."""
    if not r.gauge_3d or r.figures.fig6_3d is None:
        return []
    centred, eccentric = r.gauge_3d[0], r.gauge_3d[-1]
    length, width = centred.options.gauge_mm
    return [f"The gauge simulated in 3D (quarter bridge, {num(length, 1)} x {num(width, 1)} mm "
            f"foil on the +y flat, every 3D mode below {num(centred.options.cutoff_hz, 0)} Hz, "
            "the same pulse "
            f"and damping for the rod): peak strain {sci(centred.strain_peak)} centred "
            f"against the rod's {sci(centred.strain_1d_peak)}; a "
            f"{num(eccentric.options.eccentric_mm, 1)} mm eccentric blow puts up to "
            f"{pct(eccentric.bending_share, 1, signed=False)} of the largest axial amplitude "
            "into a bending mode at the gauge (labelled B + mode number in the spectrum).",
            f"![Fig. 6, 3D]({r.figures.fig6_3d})"]


def _chisel_section(r: Any) -> list[str]:
    """The chisel's parameters, those that differ from the default first."""
    from chisel.geometry import parameter_table

    rows = parameter_table(r.meta.params)
    changed = [x for x in rows if x["value"] != x["default"]]
    lines = [[x["name"], f"{x['value']:g}", f"{x['default']:g}", x["unit"],
              "changed" if x in changed else ""] for x in changed + [
                  x for x in rows if x not in changed]]
    intro = ("The paper's default chisel." if not changed else
             f"Not the paper's default chisel: {len(changed)} parameter(s) changed.")
    return ["## The chisel", intro, table(["parameter", "value", "default", "unit", ""], lines)]


def _paper_section(r: Any) -> list[str]:
    p = r.paper
    t1 = [[i + 1, num(f), num(theirs, 0), pct(rel(f, theirs))]
          for i, (f, theirs) in enumerate(zip(p.frequencies_hz, PAPER["table1_hz"],
                                              strict=True))]
    t4 = [[i + 1, num(x, 4), num(f), num(theirs, 0), num(y, 4)]
          for i, (x, f, theirs, y) in enumerate(zip(
              p.damped_ratios, p.damped_hz, PAPER["table4_hz"], p.paper_table4_implied_xi,
              strict=True))]
    default = r.meta.params == ChiselParams()
    title, note, diff = (("## The paper reproduced", [], "difference") if default else (
        "## The paper's tables beside this chisel",
        ["This chisel is not the paper's: the columns below compare it with the paper's "
         "chisel, so their differences are the design change, not errors of the model."],
        "this chisel vs the paper's"))
    return [title, *note,
            table(["mode", f"our {PAPER_ROD_ELEMENTS}-element rod [Hz]", "paper [Hz]",
                   diff], t1),
            table(["mode", "xi", "damped, ours [Hz]", "paper Table 4 [Hz]",
                   "xi implied by the paper"], t4),
            "Discrepancies found:", "\n".join(f"- {d}" for d in discrepancies(p))]


def _renders_section(r: Any) -> list[str]:
    out = ["## Mode shapes", "Deformed shape coloured by displacement magnitude over the "
           f"undeformed outline; every computed mode is in {r.renders.vtu} for ParaView.",
           f"[Turn, pick and animate the modes in 3D]({r.renders.viewer})"]
    out += [f"![mode {m.mode}: {m.kind}, {num(m.f_hz)} Hz]({m.png})" for m in r.renders.modes]
    if r.renders.gif:
        out.append(f"![first axial mode, one period]({r.renders.gif})")
    return out


def render_markdown(result: Any) -> str:
    """The whole report from a :class:`~chisel.studies.study.StudyResult`."""
    meta = result.meta
    head = ["# Chisel study: the paper's 1D rod against the 3D solid",
            f"{'Quick' if meta.options.quick else 'Full'} study; computed in "
            f"{num(meta.seconds, 0)} s (cached steps loaded: "
            f"{', '.join(meta.steps_loaded) or 'none'})."]
    parts = (head + _chisel_section(result) + _comparison_section(result) + _why_section(result)
             + _convergence_section(result) + _damping_section(result)
             + _renders_section(result) + _paper_section(result))
    return "\n\n".join(parts) + "\n"
