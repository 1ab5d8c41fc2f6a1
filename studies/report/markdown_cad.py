"""The report of ``chisel study --cad FILE.step`` as markdown, from the typed
:class:`~chisel.studies.cad_study_types.CadStudyResult`.

It is about that chisel: the solid as read (file, units, axis, clamp end), its length and mass
beside its rod's, the sections found on the sliced A(z) and the A(z) plot, the material and
gauge actually used, the rods against 3D, and this chisel's rod beside the paper's Table 1 as a
design comparison (not an error). The 3D convergence (with the certified 3D frequencies of a
full study and their gaps to this chisel's own sliced rod), damping and render sections are
those of the default report (:mod:`chisel.studies.report.markdown`); the steps not run are
listed with the reason.
"""

from __future__ import annotations

from typing import Any

from chisel.geometry import parameter_table
from chisel.studies.report.markdown import (
    _convergence_section,
    _damping_section,
    _renders_section,
    _sweep_table,
    num,
    pct,
    sci,
    solve_sentence,
    table,
)

#: The parameters a STEP study uses (the dimensions come from the file).
USED_PARAMETERS = ("youngs_modulus_pa", "density_kg_m3", "poisson_ratio", "gauge_from_impact_mm")


def _solid_section(r: Any) -> list[str]:
    p, s = r.solid, r.solid.solid
    units = f"{s.units} ({'named by the file' if s.units_from_file else '--cad-units'})"
    axis = ", ".join(num(round(c, 4) + 0.0, 4) for c in s.axis_direction)  # no "-0.0000"
    sizes = table(["quantity", "solid (B-rep)", "rod"], [
        ["length [mm]", num(s.length_mm, 3), num(1e3 * p.rod.length, 3)],
        ["mass [kg]", num(p.cad_mass_kg, 6), num(p.rod_mass_kg, 6)],
        ["clamp face area [mm²]", num(s.clamp_area_mm2, 3), ""],
        ["impact face area [mm²]", num(s.impact_area_mm2, 3), ""],
        ["volume [mm³]", num(s.volume_mm3, 1), ""]])
    rows = [[x.name, num(x.z_bottom_mm, 3), num(x.z_top_mm, 3),
             "constant" if x.constant else "varying", num(x.area_min_mm2, 3),
             num(x.area_max_mm2, 3), num(x.mean_area_mm2, 3)] for x in p.sections_mm()]
    used = [x for x in parameter_table(r.meta.params) if x["name"] in USED_PARAMETERS]
    params = [[x["name"], f"{x['value']:g}", f"{x['default']:g}", x["unit"],
               "changed" if x["value"] != x["default"] else ""] for x in used]
    return ["## The chisel",
            f"Read from STEP: `{s.file}`, units {units}, axis {s.axis} (direction {axis} in "
            f"the file's frame), clamped at the end face of {s.clamp_end} area. Its rod has "
            f"{len(p.rod.lengths)} elements of at most 1 mm on the sections found on the "
            f"sliced A(z), the gauge {num(s.length_mm - p.gauge_z_mm, 3)} mm below the impact "
            "face.", sizes,
            f"Sections found on A(z) ({p.sliced.samples} slices of the B-rep, "
            f"{len(p.sliced.jumps_m)} area jumps):",
            table(["section", "z min [mm]", "z max [mm]", "area", "A min [mm²]", "A max [mm²]",
                   "A mean [mm²]"], rows),
            f"![A(z) sliced on the B-rep]({r.figures.area})",
            "Material and gauge (every dimension comes from the file):",
            table(["parameter", "value", "default", "unit", ""], params)]


def _comparison_section(r: Any) -> list[str]:
    c, coarse = r.compare, r.convergence_1d.level_labels[0]
    rows = [[a.mode, num(a.f1d_coarse_hz), num(a.f1d_hz), num(a.f3d_hz), pct(a.rel_diff),
             num(a.mac, 4), a.mode_index_3d] for a in c.axial]
    worst = max(c.axial, key=lambda a: abs(a.rel_diff))
    return [
        "## How close is the 1D model to 3D?",
        solve_sentence(c),
        table(["mode", f"1D coarse rod, {coarse} [Hz]", "1D converged [Hz]", "3D [Hz]",
               "3D vs converged 1D", "MAC", "3D mode no."], rows),
        f"The converged rod has this chisel's own sliced areas, so what it misses against 3D, "
        f"at most {pct(worst.rel_diff)} (mode {worst.mode}), is 3D physics (lateral inertia, "
        "the clamp, stress flowing round the steps), not an area assumption.",
        "**Discretisation of the rod** (elements halved; error against the Richardson value):",
        _sweep_table(r.convergence_1d)]


def _paper_section(r: Any) -> list[str]:
    rows = [[x.mode, num(x.f1d_hz), num(x.paper_hz, 0), pct(x.rel_diff)]
            for x in r.beside_paper()]
    return ["## This chisel beside the paper's",
            "This chisel is not the paper's: the columns compare its converged rod with the "
            "paper's Table 1, so their differences are the design change, not errors of the "
            "model.",
            table(["mode", "this chisel's rod [Hz]", "paper Table 1 [Hz]",
                   "this chisel vs the paper's"], rows)]


def _omitted_section(r: Any) -> list[str]:
    return ["## Not run on a STEP chisel",
            "\n".join(f"- **{step}**: {why}." for step, why in r.omitted)]


def render_cad_markdown(result: Any) -> str:
    """The whole report of a :class:`~chisel.studies.cad_study_types.CadStudyResult`."""
    meta, name = result.meta, result.solid.solid.file
    head = [f"# Chisel study of {name.rsplit('/', 1)[-1]}: its 1D rod against its 3D solid",
            f"{'Quick' if meta.options.quick else 'Full'} study; computed in "
            f"{num(meta.seconds, 0)} s (cached steps loaded: "
            f"{', '.join(meta.steps_loaded) or 'none'}); mass of the rod "
            f"{sci(result.solid.rod_mass_kg)} kg against the solid's "
            f"{sci(result.solid.cad_mass_kg)} kg."]
    parts = (head + _solid_section(result) + _comparison_section(result)
             + _convergence_section(result) + _damping_section(result)
             + _renders_section(result) + _paper_section(result) + _omitted_section(result))
    return "\n\n".join(parts) + "\n"
