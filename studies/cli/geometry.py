"""``chisel geometry`` (the solid, its sliced A(z) against the nominal law, STEP/STL) and
``chisel mesh`` (a tagged VTU)."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from chisel.geometry import ChiselParams
from chisel.geometry.mesh import DEFAULT_H_MM, MESHERS, check_request
from chisel.studies.cli import options as opts
from chisel.studies.cli.commands import summary
from chisel.studies.report.output import atomic_path, check_writable, format_table, print_json

_SUFFIXES = {"step": (".step", ".stp"), "stl": (".stl",), "out": (".vtu",)}


def register(sub: argparse._SubParsersAction, common: argparse.ArgumentParser) -> None:
    """Add ``geometry`` and ``mesh``."""
    g = sub.add_parser("geometry", parents=[common], help=summary("geometry"))
    g.add_argument("--step", type=Path, metavar="FILE", help="write the solid as STEP (mm)")
    g.add_argument("--stl", type=Path, metavar="FILE", help="write the solid as STL (mm)")
    g.add_argument("--samples", type=int, default=8, metavar="N",
                   help="parametric: area slices per section against the nominal law (8)")
    opts.add_source_options(g, kind=True)
    g.set_defaults(func=run_geometry)

    m = sub.add_parser("mesh", parents=[common], help=summary("mesh"))
    m.add_argument("--h-mm", type=float, default=DEFAULT_H_MM,
                   help=f"target element size [mm] (default {DEFAULT_H_MM:g})")
    m.add_argument("--out", type=Path, default=Path("out/chisel.vtu"), metavar="FILE.vtu",
                   help="the mesh file to write (default out/chisel.vtu)")
    m.add_argument("--mesher", default="pytetwild", help=f"one of {', '.join(MESHERS)}")
    opts.add_solid_command_options(m)
    m.set_defaults(func=run_mesh)


def _check_suffix(option: str, path: Path | None) -> None:
    allowed = _SUFFIXES[option]
    if path is not None and path.suffix.lower() not in allowed:
        raise ValueError(f"--{option} {path}: the file name must end in {' or '.join(allowed)}")


def run_geometry(args: argparse.Namespace, params: ChiselParams) -> int:
    """Slice the solid, print its sections (and the parametric area check); write STEP/STL."""
    from chisel.geometry.cad import area_check, check_samples, export_step, export_stl

    _check_suffix("step", args.step)
    _check_suffix("stl", args.stl)
    check_samples(args.samples)
    source = opts.source_from(args, params)
    data: dict[str, Any] = {"source": source.describe().to_dict(),
                            "profile": source.sliced.to_dict(),
                            "mass_kg": params.density_kg_m3 * source.sliced.volume_m3}
    if not source.is_step:
        data["area_check"] = area_check(params, kind=source.kind, samples_per_section=args.samples,
                                        shape=source.shape).to_dict()
    for option, export in (("step", export_step), ("stl", export_stl)):
        path = getattr(args, option)
        if path is not None:
            with atomic_path(path) as tmp:
                export(source.shape, tmp)
            data[f"{option}_file"] = str(path)
    print_json(args, data) if args.json else print(geometry_text(data))
    return 0


def geometry_text(data: dict[str, Any]) -> str:
    """The human-readable form of ``chisel geometry``."""
    s = data["source"]
    rows = [(x["name"], f"{1e3 * x['z_bottom_m']:.3f}", f"{1e3 * x['z_top_m']:.3f}",
             "constant" if x["constant"] else "varying", f"{1e6 * x['area_min_m2']:.3f}",
             f"{1e6 * x['area_max_m2']:.3f}", f"{1e6 * x['mean_area_m2']:.3f}")
            for x in data["profile"]["sections"]]
    lines = [f"{s['label']}: {s['length_mm']:.3f} mm, gauge {s['gauge_z_mm']:.3f} mm above the "
             f"clamp face, mass {data['mass_kg']:.6g} kg (B-rep), "
             f"{data['profile']['samples']} slices",
             format_table(("section", "z min [mm]", "z max [mm]", "area", "A min [mm^2]",
                           "A max [mm^2]", "A mean [mm^2]"), rows)]
    check = data.get("area_check")
    if check is not None:
        nominal = [(x["name"], f"{1e6 * x['nominal_area_m2']:.3f}",
                    f"{1e6 * x['measured_area_m2']:.3f}",
                    f"{100 * (x['measured_area_m2'] / x['nominal_area_m2'] - 1):+.4f} %")
                   for x in check["sections"]]
        lines += ["against the paper's nominal law, section by section:",
                  format_table(("section", "A nominal [mm^2]", "A solid [mm^2]", "diff"),
                               nominal)]
    lines += [f"wrote {data[k]}" for k in ("step_file", "stl_file") if k in data]
    return "\n".join(lines)


def run_mesh(args: argparse.Namespace, params: ChiselParams) -> int:
    """Mesh (cached), check, write the VTU and print its size and quality."""
    from chisel.geometry.mesh import mesh_report, mesh_solid
    from chisel.studies.memory import check_source, memory_bound

    check_request(h_mm=args.h_mm, mesher=args.mesher)
    _check_suffix("out", args.out)
    check_writable(args.out, option="--out")
    source = opts.source_from(args, params)
    check_source(source, h_mm=args.h_mm, order=None, bound_gb=memory_bound(args.max_memory_gb))
    mesh = mesh_solid(source, h_mm=args.h_mm, mesher=args.mesher, cache_dir=opts.mesh_cache(args))
    if source.is_step:
        report = {"file": str(source.cad.path), "nodes": mesh.n_points, "tets": mesh.n_tets,
                  "volume_rel_error": float(mesh.volume_mm3() / source.cad.volume_mm3 - 1.0)}
    else:
        report = mesh_report(mesh, params, source.kind).to_dict()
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
