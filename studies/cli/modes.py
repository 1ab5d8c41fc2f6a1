"""``chisel modes --model 1d|3d`` and ``chisel compare``: natural modes and the 1D-vs-3D check."""

from __future__ import annotations

import argparse
import logging
from functools import partial
from pathlib import Path
from typing import Any

from chisel.geometry import ChiselParams
from chisel.geometry.solids import DEFAULT_KIND
from chisel.studies.cad_input import add_cad_options, check_cad_memory, read_cad_args
from chisel.studies.cli import certified
from chisel.studies.cli.options import default_of, options_from
from chisel.studies.damping_law import add_damping_arguments, law_label
from chisel.studies.damping_law import options_from_args as damping_options_from_args
from chisel.studies.memory import add_memory_option, check_solve_memory, memory_bound
from chisel.studies.modes import (
    MODELS,
    ModesOptions,
    rod_modes_result,
    solid_modes_result,
)
from chisel.studies.report.output import check_writable, format_table, print_json
from chisel.studies.study import STUDY_RTOL

log = logging.getLogger(__name__)


def _positive(name: str, value: float | None) -> None:
    if value is not None and not value > 0:
        raise ValueError(f"{name} must be > 0, got {value}")


def register(sub: argparse._SubParsersAction, common: argparse.ArgumentParser) -> None:
    """Add ``modes`` and ``compare``."""
    d = partial(default_of, ModesOptions)
    m = sub.add_parser("modes", parents=[common],
                       help="natural modes: the 1D rod, or the 3D solid with its axial modes")
    m.add_argument("--model", choices=MODELS, required=True)
    m.add_argument("--n-axial", type=int, help=f"axial modes wanted (default {d('n_axial')})")
    m.add_argument("--elements", type=int, nargs=4, metavar="N",
                   help="1D: elements per section, top to bottom (default: the paper's "
                        f"{' '.join(map(str, d('elements')))})")
    m.add_argument("--element-length-mm", type=float, metavar="MM",
                   help="1D: longest element of the converged rod shown beside it "
                        f"(default {d('element_length_mm'):g} mm)")
    m.add_argument("--order", type=int, choices=(1, 2),
                   help=f"3D element order (default {d('order')})")
    where = m.add_mutually_exclusive_group()
    where.add_argument("--h-mm", type=float, help="3D mesh size [mm]")
    where.add_argument("--mesh", type=Path, metavar="FILE.vtu",
                       help="solve this tet mesh (with its clamp tag), e.g. from `chisel mesh`")
    m.add_argument("--mesh-units", choices=("mm", "m"),
                   help=f"coordinate units of --mesh (default {d('mesh_units')})")
    m.add_argument("--vtu", type=Path, metavar="DIR",
                   help="3D: every mode as DIR/modes.pvd (ParaView; time step = mode number)")
    m.add_argument("--uff", type=Path, metavar="FILE.uff",
                   help="3D: every mode as UFF dataset 55 (with the nodes, dataset 2411)")
    add_memory_option(m)
    certified.add_arguments(m)
    add_cad_options(m)
    m.set_defaults(func=run_modes)

    c = sub.add_parser("compare", parents=[common],
                       help="1D rod vs 3D solid: axial frequencies, MAC, areas, error budget")
    c.add_argument("--h-mm", type=float, default=None, help="3D mesh size [mm]")
    c.add_argument("--n-axial", type=int, help=f"axial modes compared (default {d('n_axial')})")
    c.add_argument("--no-budget", action="store_true",
                   help="skip the error budget (3D runs on the simpler solids)")
    add_damping_arguments(c)
    add_memory_option(c)
    certified.add_arguments(c)
    c.add_argument("--no-certify", action="store_true",
                   help="skip the certified 3D frequencies (by default compare refines graded "
                        f"meshes until every axial error bar is below --rtol, default "
                        f"{STUDY_RTOL:g})")
    add_cad_options(c)
    c.set_defaults(func=run_compare)


_MODES_OPTIONS = {"n_axial": "n_axial", "elements": "elements",
                  "element_length_mm": "element_length_mm", "order": "order", "h_mm": "h_mm",
                  "mesh": "mesh", "mesh_units": "mesh_units"}


def _check_mode_files(args: argparse.Namespace) -> None:
    """``--vtu`` and ``--uff`` need the 3D model and a known suffix (checked before work)."""
    for option in ("vtu", "uff"):
        if getattr(args, option) is not None and args.model != "3d":
            raise ValueError(f"--{option} needs --model 3d (the 1D rod has no mode shapes "
                             "on a mesh)")
    if args.uff is not None:
        if args.uff.suffix.lower() not in (".uff", ".unv"):
            raise ValueError(f"--uff {args.uff}: the file name must end in .uff or .unv")
        check_writable(args.uff, option="--uff")
    if args.vtu is not None:
        check_writable(args.vtu, option="--vtu", directory=True)


def _write_mode_files(args: argparse.Namespace, result: Any) -> dict[str, str]:
    """``--vtu`` (PVD collection) and ``--uff`` (dataset 55) of every computed 3D mode."""
    from chisel.studies.report.modeset import mode_set, write_modes_uff
    from chisel.studies.report.paraview import write_mode_collection

    if args.model != "3d" or (args.vtu is None and args.uff is None):
        return {}
    modes, files = mode_set(result.tet_mesh, result.axial), {}
    if args.vtu is not None:
        files["vtu"] = str(write_mode_collection(modes, args.vtu))
    if args.uff is not None:
        files["uff"] = str(write_modes_uff(modes, args.uff))
    return files


def run_modes(args: argparse.Namespace, params: ChiselParams) -> int:
    """Solve and print the modes (``--json``: every computed mode); write ``--vtu``/``--uff``."""
    cad = read_cad_args(args)
    if cad is not None:
        return _run_cad_modes(args, params, cad)
    if args.rtol is not None:
        return certified.run_certified(args, params)
    certified.refuse_level_options(args, "they need --rtol")
    options = options_from(ModesOptions, args, _MODES_OPTIONS, model=args.model)
    _check_mode_files(args)
    if options.model == "1d":
        result = rod_modes_result(params, options)
    else:
        result = solid_modes_result(params, options,
                                    max_memory_gb=memory_bound(args.max_memory_gb))
    data = result.to_dict() | _write_mode_files(args, result)
    if args.json:
        print_json(args, data)
        return 0
    print(modes_text(data))
    for key, what in (("vtu", "ParaView collection"), ("uff", "UFF dataset 55")):
        if key in data:
            print(f"{what}: {data[key]}")
    return 0


def _run_cad_modes(args: argparse.Namespace, params: ChiselParams, cad: Any) -> int:
    """``modes --cad``: the rod of the sliced B-rep, or the 3D solid of the STEP file."""
    from chisel.studies.cad_input import cad_modes

    if args.mesh is not None or args.elements is not None:
        raise ValueError("--cad takes neither --mesh nor --elements: the rod's sections come "
                         "from the solid's profile (size them with --element-length-mm)")
    options = options_from(ModesOptions, args, _MODES_OPTIONS, model=args.model)
    if args.rtol is not None:
        return certified.run_certified(args, params, cad)
    certified.refuse_level_options(args, "they need --rtol")
    if options.model == "3d":
        from chisel.geometry.mesh import DEFAULT_H_MM

        check_cad_memory(cad, h_mm=options.h_mm or DEFAULT_H_MM,
                         bound_gb=memory_bound(args.max_memory_gb))
    data = cad_modes(cad, params, options)
    if args.json:
        print_json(args, data)
        return 0
    print(cad_modes_text(data))
    return 0


def cad_modes_text(data: dict[str, Any]) -> str:
    """The human-readable form of ``chisel modes --cad``."""
    solid = data["cad"]["solid"] if data["model"] == "1d" else data["cad"]
    head = (f"{solid['file']}: {1e3 * solid['length_m']:.3f} mm, units {solid['units']}, "
            f"axis {solid['axis_direction']}, clamp end {solid['clamp_end']}")
    if data["model"] == "3d":
        return head + "\n" + modes_text(data)
    rows = [(r["mode"], f"{r['f_hz']:.1f}") for r in data["modes"]]
    mass = data["cad"]["mass_kg"]
    return (head + f"\nrod of {data['cad']['elements']} elements on "
            f"{len(data['cad']['profile']['sections'])} sections; mass CAD {mass['cad']:.6g} kg, "
            f"rod {mass['rod']:.6g} kg\n" + format_table(("mode", "f [Hz]"), rows))


def modes_text(data: dict[str, Any]) -> str:
    """The human-readable form of ``chisel modes``."""
    if data["model"] == "1d":
        rows = [(r["mode"], f"{r['f_hz']:.1f}", f"{r['converged_f_hz']:.1f}",
                 f"{100 * r['discretisation_rel']:+.3f} %") for r in data["modes"]]
        return (f"Axial modes of the {sum(data['elements'])}-element rod "
                f"({' '.join(map(str, data['elements']))}) beside a converged rod "
                f"({sum(data['converged_elements'])} elements)\n"
                + format_table(("mode", "f [Hz]", "converged [Hz]", "discretisation"), rows))
    rows = [(r["mode"], f"{r['f_hz']:.1f}", r["kind"], r.get("axial_index") or "",
             f"{r['axial_energy_fraction']:.3f}", f"{r['residual']:.1e}") for r in data["modes"]]
    m = data["mesh"]
    return (format_table(("mode", "f [Hz]", "kind", "axial #", "axial energy", "residual"), rows)
            + f"\n\nP{m['order']}, {m['nodes']} nodes, {m['tets']} tets, {m['dofs']} dofs; "
              f"{data['count_below_cutoff']} modes below {data['cutoff_hz']:.0f} Hz "
              "(all found: inertia check)")


def compare_text(data: dict[str, Any]) -> str:
    """The human-readable form of ``chisel compare``."""
    axial = format_table(
        ("mode", "1D paper [Hz]", "1D fine [Hz]", "3D [Hz]", "3D/paper - 1", "3D/fine - 1",
         "MAC"),
        [(r["mode"], f"{r['f1d_hz']:.0f}", f"{r['f1d_fine_hz']:.0f}", f"{r['f3d_hz']:.0f}",
          f"{100 * r['rel_diff']:+.2f} %", f"{100 * r['rel_diff_fine']:+.2f} %",
          f"{r['mac']:.4f}") for r in data["axial"]])
    mac = "\n".join("  ".join(f"{v:.3f}" for v in row) for row in data["mac_matrix"])
    areas = format_table(
        ("measured", "paper assumption", "rel. change of f1..f4", "share of 1D(fine)-3D gap"),
        [(c["measured_sections"], c["paper_assumption"],
          " ".join(f"{100 * x:+.4f}%" for x in c["rel_diff_vs_nominal"]),
          " ".join(f"{x:+.3f}" for x in c["share_of_gap"])) for c in
         data["area_assumptions"]["cases"]])
    damping = format_table(
        ("mode", "xi 1D", "f* 1D [Hz]", "xi 3D", "f* 3D [Hz]"),
        [(r["mode"], f"{r['xi_1d']:.4f}", f"{r['damped_f1d_hz']:.0f}", f"{r['xi_3d']:.4f}",
          f"{r['damped_f3d_hz']:.0f}") for r in data["damping"]])
    parts = [f"Axial modes, 1D rod vs 3D P{data['mesh']['order']} "
             f"({data['mesh']['dofs']} dofs)\n{axial}", f"MAC (rows 1D, columns 3D)\n{mac}",
             f"Area assumptions (converged rod)\n{areas}",
             f"Rayleigh damping, {law_label(data['damping_law'])}\n{damping}"]
    if data.get("area_measurement"):
        parts.append(measurement_text(data["area_measurement"]))
    if data["error_budget"]:
        budget = format_table(
            ("solid", "3D/1D - 1 (modes 1..n)", "increment over the simpler solid"),
            [(r["solid"], " ".join(f"{100 * x:+.2f}%" for x in r["rel_diff"]),
              " ".join(f"{100 * x:+.2f}%" for x in r["increment"])) for r in
             data["error_budget"]])
        rl = data["error_budget"][0]["rayleigh_love_rel"]
        parts.append(f"Error budget (3D vs converged 1D of each solid)\n{budget}\n"
                     "Rayleigh-Love lateral inertia on the uniform cylinder: "
                     + " ".join(f"{100 * x:+.3f}%" for x in rl))
    return "\n\n".join(parts)


def measurement_text(m: dict[str, Any]) -> str:
    """The area assumptions measured on the drawing solid (``studies.area_budget``)."""
    pct = " ".join
    rows = [(e["section"], pct(f"{100 * x:+.3f}%" for x in e["rel_change"]),
             pct(f"{x:+.3f}" for x in e["share_of_gap"] or ())) for e in
            [*m["effects"], m["together"]]]
    shank, tip, mass = m["shank"], m["tip"], m["mass_kg"]
    lines = [format_table(("sliced section", "rel. change of f1..fn", "share of 1D-3D gap"),
                          rows),
             "interaction (all - sum): " + pct(f"{100 * x:+.4f}%" for x in m["interaction_rel"]),
             f"shank area removed: {100 * shank['real_mean_reduction']:.1f} % over the upper "
             f"shank (assumed {100 * shank['assumed_reduction']:.0f} %), up to "
             f"{100 * shank['max_reduction']:.1f} %",
             f"tip mean area {1e6 * tip['mean_real_m2']:.2f} mm^2 against "
             f"{1e6 * tip['mean_linear_m2']:.2f} mm^2 linear",
             f"mass: CAD {mass['cad']:.5f} kg, sliced rod {mass['rod_sliced']:.5f} kg, "
             f"nominal rod {mass['rod_nominal']:.5f} kg"]
    if m["remainder_rel"] is not None:
        lines.append("3D effects (f3D / f1D of the sliced rod - 1): "
                     + pct(f"{100 * x:+.3f}%" for x in m["remainder_rel"]))
    return "Area assumptions measured on the drawing solid (converged rod)\n" + "\n".join(lines)


def cad_compare_text(data: dict[str, Any]) -> str:
    """The human-readable form of ``chisel compare --cad``."""
    mass = data["cad"]["mass_kg"]
    rows = [(r["mode"], f"{r['f1d_hz']:.1f}", f"{r['f3d_hz']:.1f}",
             f"{100 * r['rel_diff']:+.2f} %") for r in data["axial"]]
    return (f"{data['cad']['solid']['file']}: rod of {data['cad']['elements']} elements on the "
            f"sliced B-rep vs 3D P{data['mesh']['order']} ({data['mesh']['dofs']} dofs); mass "
            f"CAD {mass['cad']:.6g} kg, rod {mass['rod']:.6g} kg\n"
            + format_table(("mode", "1D [Hz]", "3D [Hz]", "3D/1D - 1"), rows))


def run_compare(args: argparse.Namespace, params: ChiselParams) -> int:
    """Run the comparison and print it (``--json``: axial, mac_matrix, area_assumptions, ...;
    ``certified`` unless ``--no-certify``)."""
    from chisel.geometry.mesh import DEFAULT_H_MM
    from chisel.studies.cad_input import cad_compare, check_certify_memory
    from chisel.studies.compare import compare_1d_3d

    _positive("--h-mm", args.h_mm)
    options = options_from(ModesOptions, args, {"n_axial": "n_axial"}, model="3d")
    damping = damping_options_from_args(args)
    certify = certified.compare_options(args)
    cad = read_cad_args(args)
    bound = memory_bound(args.max_memory_gb)
    if cad is None:
        check_solve_memory(params, h_mm=args.h_mm or DEFAULT_H_MM, kind=DEFAULT_KIND, order=2,
                           bound_gb=bound)
        data = compare_1d_3d(params, h_mm=args.h_mm, n_axial=options.n_axial,
                             budget=not args.no_budget, damping=damping).to_dict()
        if certify is not None:
            data["certified"] = certified.certified_block(params, data["axial"], certify)
    else:
        check_cad_memory(cad, h_mm=args.h_mm or DEFAULT_H_MM, bound_gb=bound)
        if certify is not None:
            check_certify_memory(cad, certify)
        data = cad_compare(cad, params, h_mm=args.h_mm, n_axial=options.n_axial,
                           certify=certify)
    if args.json:
        print_json(args, data)
        return 0
    text = compare_text(data) if cad is None else cad_compare_text(data)
    if certify is not None:
        text += "\n\n" + certified.certified_compare_text(data["certified"])
    print(text)
    return 0
