"""``chisel render``: off-screen PNGs of the chisel's modes (+ GIF, + VTU for ParaView)."""

from __future__ import annotations

import argparse
from functools import partial
from pathlib import Path

from chisel.geometry import ChiselParams
from chisel.geometry.solids import DEFAULT_KIND
from chisel.studies.cli.options import default_of
from chisel.studies.cli.progress import command_progress
from chisel.studies.memory import add_memory_option, check_solve_memory, memory_bound
from chisel.studies.report.output import check_writable, print_json
from chisel.studies.study import StudyOptions


def register(sub: argparse._SubParsersAction, common: argparse.ArgumentParser) -> None:
    """Add ``render``."""
    r = sub.add_parser("render", parents=[common],
                       help="PNG of each mode (deformed, coloured by |u|), GIF, VTU; no display")
    r.add_argument("--out", type=Path, default=Path("out"), help="output directory (out)")
    r.add_argument("--h-mm", type=float, default=None, help="chisel mesh size [mm]")
    d = partial(default_of, StudyOptions)
    r.add_argument("--axial", type=int, default=d("n_axial"),
                   help=f"axial modes to draw (default {d('n_axial')})")
    r.add_argument("--bending", type=int, default=d("n_bending"),
                   help=f"bending modes to draw (default {d('n_bending')})")
    r.add_argument("--gif", action="store_true", help="also animate the first axial mode")
    r.add_argument("--mesh-cache", type=Path, default=None, help="mesh cache directory")
    add_memory_option(r)
    r.set_defaults(func=run)


def run(args: argparse.Namespace, params: ChiselParams) -> int:
    """Mesh, solve (P2), pick the modes, write the pictures; print what was written."""
    from chisel.fem3d.axial import find_axial_modes
    from chisel.fem3d.forms import Material
    from chisel.geometry.mesh import DEFAULT_H_MM, check_request, mesh_solid
    from chisel.studies.report.figures import write_renders
    from chisel.studies.report.render import pick_modes

    h_mm = DEFAULT_H_MM if args.h_mm is None else args.h_mm
    check_request(h_mm=h_mm, kind=DEFAULT_KIND, mesher="pytetwild")
    if args.axial < 1 or args.bending < 0:
        raise ValueError(f"--axial must be >= 1 and --bending >= 0, got {args.axial}, "
                         f"{args.bending}")
    check_writable(args.out, option="--out", directory=True)
    check_solve_memory(params, h_mm=h_mm, kind=DEFAULT_KIND, order=2,
                       bound_gb=memory_bound(args.max_memory_gb))
    with command_progress(args):
        mesh = mesh_solid(params, h_mm=h_mm, cache_dir=args.mesh_cache)
        found = find_axial_modes(mesh, Material.from_params(params), n_axial=args.axial)
        renders = pick_modes(mesh, found, n_axial=args.axial, n_bending=args.bending)
        written = write_renders(renders, args.out, gif=args.gif)
    if args.json:
        print_json(args, written.to_dict())
        return 0
    for m in written.modes:
        print(f"mode {m.mode:3d} {m.kind:8s} {m.f_hz:10.1f} Hz  {args.out / m.png}")
    print(f"VTU: {args.out / written.vtu}" + (f", GIF: {args.out / written.gif}"
                                              if written.gif else ""))
    return 0
