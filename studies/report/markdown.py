"""The study's report as markdown, from the typed :class:`~chisel.studies.study.StudyResult`.

One report for every source: a section appears when the source supports what it shows, and the
last section lists what was not run and why (the source's ``limits``). It states its
conclusions in words first, then the tables, each once. Every number goes through
:func:`num`, :func:`pct` or :func:`sci`, so what a reader sees is a value of ``results.json``
(the same result's ``to_dict()``) printed to a stated precision; a missing or non-finite value
prints as "n/a".
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING

from chisel.studies.comparison import RodName
from chisel.studies.convergence.richardson import CONVERGED_REL, ConvergenceResult
from chisel.studies.paper import PAPER, discrepancies, rel

if TYPE_CHECKING:
    from chisel.geometry import ChiselParams
    from chisel.studies.comparison import AxialRow, Comparison
    from chisel.studies.study import StudyResult

ROD_TITLES = {RodName.PAPER: "paper's 15-element rod", RodName.NOMINAL: "converged nominal rod",
              RodName.SLICED: "sliced rod",
              RodName.INFORMED: "informed rod"}  #: the rods as the report names them


def _missing(value: float | None) -> bool:
    return value is None or not math.isfinite(float(value))


def num(value: float | None, digits: int = 1) -> str:
    """A number with ``digits`` decimals ("n/a" for a missing value)."""
    return "n/a" if _missing(value) else f"{float(value):.{digits}f}"


def pct(value: float | None, digits: int = 2, *, signed: bool = True) -> str:
    """A relative value as a (signed) percentage with ``digits`` decimals."""
    sign = "+" if signed else ""
    return "n/a" if _missing(value) else f"{100.0 * float(value):{sign}.{digits}f} %"


def sci(value: float | None) -> str:
    """Three significant digits."""
    return "n/a" if _missing(value) else f"{float(value):.3g}"


def table(header: Sequence[str], rows: Sequence[Sequence[object]]) -> str:
    """A markdown table."""
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(map(str, r)) + " |" for r in rows]
    return "\n".join(lines)


def _rods(c: Comparison) -> list[RodName]:
    return [r for r in RodName if c.rods[r] is not None]


def _f3d(a: AxialRow) -> str:
    return num(a.f3d_hz) if a.f3d_error_hz is None else f"{num(a.f3d_hz)} ± {num(a.f3d_error_hz)}"


def _gap(a: AxialRow, rod: RodName) -> str:
    error = a.gap_error(rod)
    return pct(a.gap(rod), 3) + ("" if error is None else f" ± {pct(error, 3, signed=False)}")


def _findings(r: StudyResult) -> list[str]:
    """The conclusions in words, before any table."""
    c = r.compare
    cert = c.certified
    three_d = ("3D values (one level, no error bar)" if cert is None else
               "certified 3D values (error bars at most "
               f"{pct(max(cert.relative_errors), 3, signed=False)}; {cert.stop_reason}, request "
               f"{pct(cert.rtol, 3, signed=False)})")
    out = [f"- The {three_d}: " + ", ".join(f"mode {a.mode} {_f3d(a)} Hz" for a in c.axial) + "."]
    sliced = max(c.axial, key=lambda a: abs(a.gap(RodName.SLICED)))
    out.append("- The sliced rod (this solid's own areas, 1 mm elements) is within "
               f"{pct(abs(sliced.gap(RodName.SLICED)), 2, signed=False)} of 3D (mode "
               f"{sliced.mode}): what a rod cannot see (lateral inertia, the clamp, the stress "
               "flow round the steps).")
    informed = c.worst(RodName.INFORMED)
    if informed is not None:
        bars = [a.gap_error(RodName.INFORMED) for a in c.axial]
        bar = ("" if None in bars else
               f"; the 3D bars are at most {pct(max(bars), 3, signed=False)}")
        out.append(f"- The informed rod (the sliced rod with lateral inertia and the static "
                   f"compliance of {len(c.informed.regions)} regions, nothing fitted to 3D) is "
                   f"within {pct(abs(informed.gap(RodName.INFORMED)), 3, signed=False)} of 3D "
                   f"(mode {informed.mode}{bar}).")
    split = c.gap_split()
    worst = c.worst(RodName.PAPER)
    if split is not None and worst is not None:
        k = worst.mode - 1
        parts = ", ".join(f"{t.name} {pct(t.rel[k], 2)}" for t in split)
        out.append(f"- The paper's 15-element rod is {pct(worst.gap(RodName.PAPER), 2)} off 3D "
                   f"on mode {worst.mode}. Term by term: {parts}.")
    if c.areas is not None:
        a = c.areas
        big = max(a.effects, key=lambda e: abs(e.rel_change[0]))
        out.append(f"- Of the area assumptions, the {big.section.replace('_', ' ')}'s "
                   f"({big.assumption}) moves mode 1 most: {pct(big.rel_change[0], 2)}. The "
                   f"grooves remove {pct(a.shank.real_mean_reduction, 1, signed=False)} of the "
                   "upper shank's area, not the "
                   f"{pct(a.shank.assumed_reduction, 0, signed=False)} assumed.")
    return ["## What it finds", "\n".join(out)]


def parameters_table(params: ChiselParams, *, step: bool) -> tuple[str, str]:
    """(a sentence, the parameter table): those that differ from the default first; of a
    STEP solid only the material and the gauge (its dimensions come from the file)."""
    from chisel.geometry import parameter_table

    rows = parameter_table(params)
    if step:
        rows = [x for x in rows if x["name"] in USED_BY_STEP]
    changed = [x for x in rows if x["value"] != x["default"]]
    lines = [[x["name"], f"{x['value']:g}", f"{x['default']:g}", x["unit"],
              "changed" if x in changed else ""] for x in changed + [
                  x for x in rows if x not in changed]]
    intro = ("The paper's default chisel." if not changed else
             f"Not the paper's default chisel: {len(changed)} parameter(s) changed.")
    return intro, table(["parameter", "value", "default", "unit", ""], lines)


def _solid_section(r: StudyResult) -> list[str]:
    c, s = r.compare, r.source
    intro, params = parameters_table(r.meta.params, step=s.step is not None)
    if s.step is not None:
        st = s.step
        intro = (f"Read from STEP: `{st['file']}`, units {st['units']}, axis {st['axis']}, "
                 f"clamped at the end face of {st['clamp_end']} area; every dimension comes from "
                 "the file.")
    sections = [[x.name, num(1e3 * x.z_bottom_m, 3), num(1e3 * x.z_top_m, 3),
                 "constant" if x.constant else "varying", num(1e6 * x.area_min_m2, 3),
                 num(1e6 * x.area_max_m2, 3), num(1e6 * x.mean_area_m2, 3)]
                for x in c.profile.sections]
    rod = c.rods[RodName.SLICED]
    return ["## The chisel", f"{intro} Length {num(s.length_mm, 3)} mm, the gauge "
            f"{num(s.gauge_z_mm, 3)} mm above the clamp face; mass "
            f"{sci(c.cad_mass_kg)} kg (B-rep), {sci(rod.mass_kg)} kg (sliced rod).", params,
            f"Sections found on A(z) ({c.profile.samples} slices of the B-rep, "
            f"{len(c.profile.jumps_m)} area jumps):",
            table(["section", "z min [mm]", "z max [mm]", "area", "A min [mm²]", "A max [mm²]",
                   "A mean [mm²]"], sections),
            f"![A(z) sliced on the B-rep]({r.figures.area})"]


#: The parameters a STEP solid uses (its dimensions come from the file).
USED_BY_STEP = ("youngs_modulus_pa", "density_kg_m3", "poisson_ratio", "gauge_from_impact_mm")


def solve_sentence(c: Comparison) -> str:
    """How the 3D modes of a comparison ``c`` were found (mesh, cutoff, inertia count)."""
    m = c.mesh
    return (f"3D: graded curved P{m.order} tetrahedra, finest level h = {num(m.h_mm, 2)} mm, "
            f"{m.nodes} nodes, {m.dofs} DOFs; every mode below {num(c.cutoff_hz, 0)} Hz was "
            f"found ({c.modes_below_cutoff} modes, checked by the inertia count), and the axial "
            "ones picked by their axial kinetic energy.")


def _comparison_section(r: StudyResult) -> list[str]:
    c = r.compare
    rods = _rods(c)
    header = ["mode", "3D [Hz]", *[f"{ROD_TITLES[x]} [Hz]" for x in rods],
              *[f"3D vs {ROD_TITLES[x]}" for x in rods], "MAC", "3D mode no."]
    rows = [[a.mode, _f3d(a), *[num(a.rods_hz[x]) for x in rods],
             *[_gap(a, x) for x in rods], num(a.mac, 4), a.mode_index_3d] for a in c.axial]
    return ["## How close is each rod to 3D?", solve_sentence(c), table(header, rows),
            "MAC compares the sliced rod's shape with the cross-section-averaged 3D axial "
            "displacement; a gap's bound is the 3D error bar over the rod's frequency."]


def _why_section(r: StudyResult) -> list[str]:
    conv: ConvergenceResult = r.convergence_1d
    labels = conv.first_converged_labels
    disc = [[k + 1, num(conv.frequencies_hz[0, k]), num(conv.extrapolated_hz[k], 2),
             pct(conv.relative_errors[0, k]), labels[k] or "not reached"]
            for k in range(conv.n_modes)]
    out = ["## Why they differ",
           f"**Discretisation** ({conv.level_labels[0]} refined): the coarsest rod's error "
           "against the converged (Richardson-extrapolated) rod, and the level where the error "
           f"first falls below {pct(CONVERGED_REL, 1, signed=False)}:",
           table(["mode", f"{conv.level_labels[0]} [Hz]", "converged [Hz]", "error",
                  "converged at"], disc), f"![1D convergence]({r.figures.convergence_1d})"]
    c = r.compare
    out += _split_lines(c)
    if c.areas is not None:
        a = c.areas
        modes = [f"mode {k + 1}" for k in range(len(a.f1d_nominal_hz))]
        rows = [[e.section, e.assumption, *[pct(x, 3) for x in e.rel_change],
                 *[num(x, 2) for x in e.share_of_gap or ()]] for e in (*a.effects, a.together)]
        out += ["**Area assumptions** (the converged rod with each section's areas sliced on "
                "the solid instead of the paper's assumption; change of frequency and share of "
                "the nominal rod's gap to 3D):",
                table(["sliced", "paper's assumption", *modes, *[f"share {m}" for m in modes]],
                      rows),
                "Interaction (all − sum of the sections): "
                + ", ".join(pct(x, 4) for x in a.interaction_rel) + "; what the areas leave "
                "(3D / sliced rod − 1): " + ", ".join(pct(x, 3) for x in a.remainder_rel or ())
                + "."]
    if c.error_budget is not None:
        rows = [[b.solid, *[pct(x, 3) for x in b.rel_diff], *[pct(x, 3) for x in b.increment]]
                for b in c.error_budget]
        n = len(c.error_budget[0].rel_diff)
        out += ["**Error budget** (3D against the exact rod of solids of growing complexity; "
                "increment over the simpler solid):",
                table(["solid", *[f"3D/1D − 1, mode {k + 1}" for k in range(n)],
                       *[f"increment, mode {k + 1}" for k in range(n)]], rows)]
    return out


def _split_lines(c: Comparison) -> list[str]:
    """The gap term by term (one table), and the informed rod's regions."""
    split = c.gap_split()
    if split is None:
        return []
    modes = [f"mode {a.mode}" for a in c.axial]
    out = [f"**The gap term by term** (from the {ROD_TITLES[c.split_start]} to 3D: each term's "
           "change of frequency; 1 + gap is the product of 1 + each):",
           table(["term", *modes, "what"],
                 [[t.name, *[pct(x, 3) for x in t.rel], t.what] for t in split])]
    if c.informed is not None:
        d = c.informed
        rows = [[x.region.name, f"{num(1e3 * x.region.z_lo, 1)}–{num(1e3 * x.region.z_hi, 1)}",
                 x.method, num(x.sliding.total, 4),
                 "" if x.clamped is None else num(x.clamped.total, 4)] for x in d.regions]
        out += [f"The informed rod's regions (static solves, E-normalised compliance E·C; one "
                f"design with them cached takes {num(1e3 * d.seconds_per_design, 1)} ms):",
                table(["region", "z [mm]", "solve", "E·C sliding [1/m]", "E·C clamped [1/m]"],
                      rows)]
    return out


def _certified_section(r: StudyResult) -> list[str]:
    c = r.compare.certified
    if c is None:
        return ["## How exact are the 3D numbers?",
                "One graded level, no error bar (the study was run without certification)."]
    levels = table(["level", "h [mm]", "DOFs", "volume error",
                    *[f"axial {k + 1} [Hz]" for k in range(len(c.frequencies_hz))]],
                   [[i + 1, num(lv.h_mm, 2), lv.dofs, sci(lv.volume_rel_error),
                     *[num(x, 2) for x in lv.axial_hz]] for i, lv in enumerate(c.levels)])
    rows = [[k + 1, f"{num(f, 2)} ± {num(e, 2)}", pct(e / f, 3, signed=False), num(q, 2),
             "yes" if a else "no"]
            for k, (f, e, q, a) in enumerate(zip(c.frequencies_hz, c.errors_hz, c.orders,
                                                 c.asymptotic, strict=True))]
    out = ["## How exact are the 3D numbers?",
           "Graded, curved (isoparametric P2), deterministic gmsh meshes of the solid, refined "
           "by 1/sqrt(2) in h; each error bar is twice the Richardson estimate from the last "
           f"three levels with the observed order capped at 2 ({c.stop_reason}, request "
           f"{pct(c.rtol, 3, signed=False)}).", levels,
           table(["mode", "3D [Hz]", "error bar", "observed order (h)", "asymptotic"], rows),
           f"![3D convergence]({r.figures.convergence_3d})"]
    return out + _method_checks(r)


def _method_checks(r: StudyResult) -> list[str]:
    """The nested refinement and the faceting sweep, each value's distance to the certified
    value in error bars (a method check, not a 3D answer)."""
    m, c = r.method_checks, r.compare.certified
    if m is None:
        return []
    out = ["**Method checks** (not 3D answers: a pytetwild mesh's faceted surface stays fixed "
           "under nested refinement, so its extrapolation is that faceted solid's):"]
    for s in m.sweeps:
        dist = [(f - fc) / e for f, fc, e in zip(s.extrapolated_hz, c.frequencies_hz,
                                                 c.errors_hz, strict=False)]
        out.append(f"{s.model}: extrapolated " + ", ".join(
            f"{num(f)} ± {sci(e)} Hz" for f, e in zip(s.extrapolated_hz,
                                                      s.extrapolation_error_hz, strict=True))
            + "; distance to the certified values " + ", ".join(f"{num(d, 1)} ε" for d in dist)
            + ".")
    return out


def _damping_section(r: StudyResult) -> list[str]:
    d = r.compare.damping
    rows = [[x.mode, num(x.xi_1d, 4), num(x.xi_3d, 4), num(x.xi_3d_projected, 4),
             num(x.damped_f1d_hz), num(x.damped_f3d_hz)] for x in d.rows]
    law = d.law
    out = ["## What the damping does",
           f"The Rayleigh law alpha = {num(law.coefficients.alpha, 1)} 1/s and beta = "
           f"{sci(law.coefficients.beta)} s ({law.source}) gives each mode its own damping "
           "ratio xi = alpha/(2 omega) + beta omega/2; the 3D check projects C = alpha M + "
           "beta K on the 3D mode.",
           table(["mode", "xi (sliced rod)", "xi (3D)", "xi (3D, projected C)",
                  "damped f 1D [Hz]", "damped f 3D [Hz]"], rows),
           f"![the sliced rod's gauge strain]({r.figures.gauge_strain})"]
    if r.figures.fig6 is not None:
        out.append(f"![Fig. 6]({r.figures.fig6})")
    return out + _gauge_3d_lines(r)


def _gauge_3d_lines(r: StudyResult) -> list[str]:
    """The Fig. 6 3D panel and its numbers (none when the study made no 3D gauge record)."""
    if not r.gauge_3d:
        return []
    centred, eccentric = r.gauge_3d[0], r.gauge_3d[-1]
    length, width = centred.options.gauge_mm
    return [f"The gauge simulated in 3D (quarter bridge, {num(length, 1)} x {num(width, 1)} mm "
            f"foil on the +y flat, every 3D mode below {num(centred.options.cutoff_hz, 0)} Hz, "
            f"the same pulse and damping for the rod): peak strain {sci(centred.strain_peak)} "
            f"centred against the rod's {sci(centred.strain_1d_peak)}; a "
            f"{num(eccentric.options.eccentric_mm, 1)} mm eccentric blow puts up to "
            f"{pct(eccentric.bending_share, 1, signed=False)} of the largest axial amplitude "
            "into a bending mode at the gauge (labelled B + mode number in the spectrum).",
            f"![Fig. 6, 3D]({r.figures.fig6_3d})"]


def paper_section(r: StudyResult) -> list[str]:
    """The paper reproduced beside this chisel's rod, or (no paper rod) the sliced rod beside
    the paper's Table 1, a design comparison."""
    p = r.paper
    if p is None:
        rows = [[x.mode, num(x.f1d_hz), num(x.paper_hz, 0), pct(x.rel_diff)]
                for x in r.beside_paper]
        return ["## This chisel beside the paper's",
                "This chisel is not the paper's: the columns compare its sliced rod with the "
                "paper's Table 1, so their differences are the design change, not errors of the "
                "model.", table(["mode", "this chisel's rod [Hz]", "paper Table 1 [Hz]",
                                 "this chisel vs the paper's"], rows)]
    from chisel.geometry import ChiselParams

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
            table(["mode", "our 15-element rod [Hz]", "paper [Hz]", diff], t1),
            table(["mode", "xi", "damped, ours [Hz]", "paper Table 4 [Hz]",
                   "xi implied by the paper"], t4),
            "Discrepancies found:", "\n".join(f"- {d}" for d in discrepancies(p))]


def _renders_section(r: StudyResult) -> list[str]:
    out = ["## Mode shapes", "Deformed shape coloured by displacement magnitude over the "
           f"undeformed outline; every computed mode is in {r.renders.vtu} for ParaView.",
           f"[Turn, pick and animate the modes in 3D]({r.renders.viewer})"]
    out += [f"![mode {m.mode}: {m.kind}, {num(m.f_hz)} Hz]({m.png})" for m in r.renders.modes]
    if r.renders.gif:
        out.append(f"![first axial mode, one period]({r.renders.gif})")
    return out


def _limits_section(r: StudyResult) -> list[str]:
    if not r.source.limits:
        return []
    return ["## Not run for this solid",
            "\n".join(f"- **{x.capability}**: {x.why}." for x in r.source.limits)]


def render_markdown(result: StudyResult) -> str:
    """The whole report of a :class:`~chisel.studies.study.StudyResult`."""
    meta, label = result.meta, result.source.label
    head = [f"# Chisel study of {label}: its 1D rods against its 3D solid",
            f"{'Quick' if meta.options.quick else 'Full'} study; computed in "
            f"{num(meta.seconds, 0)} s (cached steps loaded: "
            f"{', '.join(meta.steps_loaded) or 'none'})."]
    parts = (head + _findings(result) + _solid_section(result) + _comparison_section(result)
             + _why_section(result) + _certified_section(result) + _damping_section(result)
             + _renders_section(result) + paper_section(result) + _limits_section(result))
    return "\n\n".join(parts) + "\n"

