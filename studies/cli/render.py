"""``chisel render``: off-screen PNGs of a solid's modes (+ GIF, + VTU for ParaView)."""

from __future__ import annotations

import argparse
from functools import partial
from pathlib import Path

from chisel.geometry import ChiselParams
from chisel.geometry.mesh import DEFAULT_H_MM
from chisel.studies.cli import options as opts
from chisel.studies.cli.commands import summary
from chisel.studies.cli.progress import command_progress
from chisel.studies.report.output import check_writable, print_json
from chisel.studies.study import StudyOptions


def register(sub: argparse._SubParsersAction, common: argparse.ArgumentParser) -> None:
    """Add ``render``."""
    r = sub.add_parser("render", parents=[common], help=summary("render"))
    r.add_argument("--out", type=Path, default=Path("out"), help="output directory (out)")
    r.add_argument("--h-mm", type=float, default=DEFAULT_H_MM,
                   help=f"size of the graded curved level [mm] (default {DEFAULT_H_MM:g})")
    d = partial(opts.default_of, StudyOptions)
    r.add_argument("--axial", type=int, default=d("n_axial"),
                   help=f"axial modes to draw (default {d('n_axial')})")
    r.add_argument("--bending", type=int, default=d("n_bending"),
                   help=f"bending modes to draw (default {d('n_bending')})")
    r.add_argument("--gif", action="store_true", help="also animate the first axial mode")
    opts.add_solid_command_options(r)
    r.set_defaults(func=run)


def run(args: argparse.Namespace, params: ChiselParams) -> int:
    """Mesh, solve (P2), pick the modes, write the pictures; print what was written."""
    from chisel.studies.convergence.certified import CertifyOptions, single_level
    from chisel.studies.memory import check_source, memory_bound
    from chisel.studies.report.figures import write_renders
    from chisel.studies.report.render import pick_modes

    if not args.h_mm > 0:
        raise ValueError(f"--h-mm must be > 0 mm, got {args.h_mm}")
    if args.axial < 1 or args.bending < 0:
        raise ValueError(f"--axial must be >= 1 and --bending >= 0, got {args.axial}, "
                         f"{args.bending}")
    source = opts.source_from(args, params)
    check_writable(args.out, option="--out", directory=True)
    bound = memory_bound(args.max_memory_gb)
    check_source(source, h_mm=args.h_mm, order=2, bound_gb=bound)
    with command_progress(args):
        level = single_level(source, h_mm=args.h_mm,
                             options=CertifyOptions(n_axial=args.axial, max_memory_gb=bound),
                             cache_dir=opts.mesh_cache(args))
        renders = pick_modes(level.mesh, level.axial, n_axial=args.axial,
                             n_bending=args.bending)
        written = write_renders(renders, args.out, gif=args.gif)
    if args.json:
        print_json(args, written.to_dict())
        return 0
    for m in written.modes:
        print(f"mode {m.mode:3d} {m.kind:8s} {m.f_hz:10.1f} Hz  {args.out / m.png}")
    print(f"VTU: {args.out / written.vtu}" + (f", GIF: {args.out / written.gif}"
                                              if written.gif else ""))
    return 0
