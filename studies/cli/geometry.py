"""``chisel geometry`` (the CAD solid, its areas, STEP/STL) and ``chisel mesh`` (a tagged VTU)."""

from __future__ import annotations

import argparse
from pathlib import Path

from chisel.geometry import ChiselParams
from chisel.geometry.mesh import DEFAULT_H_MM, MESHERS, build_solid, check_request
from chisel.geometry.solids import DEFAULT_KIND, KINDS, check_kind
from chisel.studies.cad_input import add_cad_options, read_cad_args
from chisel.studies.memory import add_memory_option, check_mesh_memory, memory_bound
from chisel.studies.report.output import atomic_path, check_writable, format_table, print_json

_SUFFIXES = {"step": (".step", ".stp"), "stl": (".stl",), "out": (".vtu",)}


def register(sub: argparse._SubParsersAction, common: argparse.ArgumentParser) -> None:
    """Add ``geometry`` and ``mesh``."""
    g = sub.add_parser("geometry", parents=[common],
                       help="build the CAD solid, compare its sliced areas with A(z)")
    g.add_argument("--kind", default=DEFAULT_KIND, help=f"solid variant: {', '.join(KINDS)}")
    g.add_argument("--step", type=Path, metavar="FILE", help="write the solid as STEP (mm)")
    g.add_argument("--stl", type=Path, metavar="FILE", help="write the solid as STL (mm)")
    g.add_argument("--samples", type=int, default=8, metavar="N",
                   help="area slices per section (default 8)")
    add_cad_options(g)
    g.set_defaults(func=run_geometry)

    m = sub.add_parser("mesh", parents=[common], help="tetrahedral mesh with tags, as VTU")
    m.add_argument("--h-mm", type=float, default=DEFAULT_H_MM,
                   help=f"target element size [mm] (default {DEFAULT_H_MM:g})")
    m.add_argument("--out", type=Path, default=Path("out/chisel.vtu"), metavar="FILE.vtu")
    m.add_argument("--mesher", default="pytetwild", help=f"one of {', '.join(MESHERS)}")
    m.add_argument("--kind", default=DEFAULT_KIND, help=f"solid variant: {', '.join(KINDS)}")
    m.add_argument("--cache-dir", type=Path, metavar="DIR",
                   help="mesh cache (default $CHISEL_CACHE or ~/.cache/chisel)")
    add_cad_options(m)
    add_memory_option(m)
    m.set_defaults(func=run_mesh)


def _check_suffix(option: str, path: Path | None) -> None:
    allowed = _SUFFIXES[option]
    if path is not None and path.suffix.lower() not in allowed:
        raise ValueError(f"--{option} {path}: the file name must end in {' or '.join(allowed)}")


def run_geometry(args: argparse.Namespace, params: ChiselParams) -> int:
    """Slice the solid, print the area check; write STEP/STL if asked."""
    check_kind(args.kind)
    _check_suffix("step", args.step)
    _check_suffix("stl", args.stl)
    from chisel.geometry.cad import area_check, check_samples, export_step, export_stl

    check_samples(args.samples)
    cad = read_cad_args(args)
    if cad is not None:
        return _geometry_of_cad(args, params, cad)
    shape = build_solid(params, args.kind)
    data = area_check(params, kind=args.kind, samples_per_section=args.samples,
                      shape=shape).to_dict()
    for option, export in (("step", export_step), ("stl", export_stl)):
        path = getattr(args, option)
        if path is not None:
            with atomic_path(path) as tmp:
                export(shape, tmp)
            data[f"{option}_file"] = str(path)
    print_json(args, data) if args.json else print(geometry_text(data))
    return 0


def _geometry_of_cad(args: argparse.Namespace, params: ChiselParams, cad) -> int:
    """``geometry --cad``: the solid, its sliced sections, mass and length beside its rod's."""
    from chisel.geometry.cad import export_step, export_stl
    from chisel.studies.cad_input import cad_rod

    data = cad_rod(cad, params).to_dict(params.density_kg_m3)
    for option, export in (("step", export_step), ("stl", export_stl)):
        path = getattr(args, option)
        if path is not None:
            with atomic_path(path) as tmp:
                export(cad.shape, tmp)
            data[f"{option}_file"] = str(path)
    print_json(args, data) if args.json else print(cad_text(data))
    return 0


def cad_text(data: dict) -> str:
    """The human-readable form of ``chisel geometry --cad``."""
    rows = [(s["name"], f"{1e3 * s['z_bottom_m']:.3f}", f"{1e3 * s['z_top_m']:.3f}",
             "constant" if s["constant"] else "varying", f"{1e6 * s['area_min_m2']:.3f}",
             f"{1e6 * s['area_max_m2']:.3f}", f"{1e6 * s['mean_area_m2']:.3f}")
            for s in data["profile"]["sections"]]
    solid, mass = data["solid"], data["mass_kg"]
    lines = [f"{solid['file']}: {1e3 * solid['length_m']:.3f} mm along {solid['axis']} axis "
             f"{solid['axis_direction']}, units {solid['units']}, clamp end {solid['clamp_end']}",
             format_table(("section", "z min [mm]", "z max [mm]", "area", "A min [mm^2]",
                           "A max [mm^2]", "A mean [mm^2]"), rows),
             f"mass: CAD {mass['cad']:.6g} kg, rod {mass['rod']:.6g} kg "
             f"({data['elements']} elements); {data['profile']['samples']} slices"]
    lines += [f"wrote {data[k]}" for k in ("step_file", "stl_file") if k in data]
    return "\n".join(lines)


def geometry_text(data: dict) -> str:
    """The human-readable form of ``chisel geometry``."""
    rows = [(s["name"], f"{1e3 * s['z_min_m']:.2f}", f"{1e3 * s['z_max_m']:.2f}",
             f"{1e6 * s['nominal_area_m2']:.3f}", f"{1e6 * s['measured_area_m2']:.3f}",
             f"{100 * (s['measured_area_m2'] / s['nominal_area_m2'] - 1):+.4f} %")
            for s in data["sections"]]
    lines = [format_table(("section", "z min [mm]", "z max [mm]", "A nominal [mm^2]",
                           "A solid [mm^2]", "diff"), rows),
             f"volume {1e9 * data['volume_m3']:.2f} mm^3 (analytic "
             f"{1e9 * data['analytic_volume_m3']:.2f}), length {1e3 * data['length_m']:.2f} mm",
             f"worst area mismatch {100 * data['worst_rel_error']:+.4f} % at z = "
             f"{1e3 * data['worst_z_m']:.3f} mm"]
    lines += [f"wrote {data[k]}" for k in ("step_file", "stl_file") if k in data]
    return "\n".join(lines)


def run_mesh(args: argparse.Namespace, params: ChiselParams) -> int:
    """Mesh (cached), check, write the VTU and print the quality report."""
    check_request(h_mm=args.h_mm, kind=args.kind, mesher=args.mesher)
    _check_suffix("out", args.out)
    check_writable(args.out, option="--out")
    from chisel.geometry.mesh import mesh_report, mesh_solid
    from chisel.studies.cad_input import check_cad_memory, mesh_cad

    cad = read_cad_args(args)
    if cad is not None and args.mesher != "pytetwild":
        raise ValueError("--cad meshes with --mesher pytetwild only (gmsh sizes curved faces "
                         "from the parametric shank)")
    bound = memory_bound(args.max_memory_gb)
    if cad is None:
        check_mesh_memory(params, h_mm=args.h_mm, kind=args.kind, bound_gb=bound)
    else:
        check_cad_memory(cad, h_mm=args.h_mm, bound_gb=bound, order=None)
    if cad is None:
        mesh = mesh_solid(params, h_mm=args.h_mm, kind=args.kind, mesher=args.mesher,
                          cache_dir=args.cache_dir)
        report = mesh_report(mesh, params, args.kind).to_dict()
    else:
        mesh = mesh_cad(cad, params, h_mm=args.h_mm, cache_dir=args.cache_dir)
        report = {"file": str(cad.path), "nodes": mesh.n_points, "tets": mesh.n_tets,
                  "volume_rel_error": float(mesh.volume_mm3() / cad.volume_mm3 - 1.0)}
    with atomic_path(args.out) as tmp:
        mesh.write_vtu(tmp)
    report["out"] = str(args.out)
    report["gauge_z_mm"] = float(mesh.gauge_mm[2])
    if args.json:
        print_json(args, report)
        return 0
    print(format_table(("quantity", "value"),
                       [(k, f"{v:.6g}" if isinstance(v, float) else str(v))
                        for k, v in report.items()]))
    return 0
