"""``chisel export --format inp``: the 3D model as a CalculiX/Abaqus input file.

The file holds the mesh (C3D10 from P2 or C3D4 from P1) in metres, the material, the clamp as
node set ``CLAMP`` with ``*BOUNDARY``, node sets ``IMPACT``, ``LATERAL`` and ``GAUGE`` (at the
solid's gauge), and a ``*FREQUENCY`` step (:func:`chisel.fem3d.calculix.inp_text`) asking for
every mode up to past the ``--n-axial``-th axial one (an inertia count at 1.12 × that mode of
the sliced rod), unless ``--n-modes`` is given. ``ccx -i NAME`` runs it unchanged and gives the
frequencies ``chisel modes --model 3d --mesh`` gives on the same mesh.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

import numpy as np
from chisel.geometry import ChiselParams
from chisel.geometry.mesh import DEFAULT_H_MM
from chisel.geometry.source import SolidSource
from chisel.studies.cli import options as opts
from chisel.studies.cli.commands import summary
from chisel.studies.report.output import atomic_path, format_table, print_json

FORMATS = {"inp": (".inp",)}  #: export format and the file suffixes it allows
CUTOFF_MARGIN = 1.12  #: the *FREQUENCY step reaches this × the n-th axial rod frequency
EXTRA_MODES = 2  #: modes asked for beyond the inertia count below that cutoff


def register(sub: argparse._SubParsersAction, common: argparse.ArgumentParser) -> None:
    """Add ``export``."""
    e = sub.add_parser("export", parents=[common], help=summary("export"))
    e.add_argument("--format", choices=tuple(FORMATS), default="inp", help="file format (inp)")
    where = e.add_mutually_exclusive_group()
    where.add_argument("--h-mm", type=float, default=None,
                       help=f"size of the graded curved level [mm] (default {DEFAULT_H_MM:g})")
    where.add_argument("--mesh", type=Path, default=None, metavar="FILE.vtu",
                       help="export this tet mesh (with its clamp tag), e.g. from `chisel mesh`")
    e.add_argument("--order", type=int, choices=(1, 2), default=2,
                   help="element order: 2 = C3D10 (default), 1 = C3D4")
    e.add_argument("--n-axial", type=int, default=4,
                   help="the *FREQUENCY step reaches past this axial mode (default 4)")
    e.add_argument("--n-modes", type=int, default=None,
                   help="modes of the *FREQUENCY step (default: every mode up to past the "
                        "--n-axial-th axial one, by an inertia count)")
    e.add_argument("--out", type=Path, default=Path("chisel.inp"), metavar="FILE.inp",
                   help="the CalculiX/Abaqus input to write (default chisel.inp)")
    opts.add_solid_command_options(e)
    e.set_defaults(func=run)


def _check(args: argparse.Namespace) -> None:
    """Bad options fail here, before any meshing."""
    if args.h_mm is not None and not args.h_mm > 0:
        raise ValueError(f"--h-mm must be > 0, got {args.h_mm}")
    if args.n_modes is not None and args.n_modes < 1:
        raise ValueError(f"--n-modes must be >= 1, got {args.n_modes}")
    if args.n_axial < 1:
        raise ValueError(f"--n-axial must be >= 1, got {args.n_axial}")
    if args.out.suffix.lower() not in FORMATS[args.format]:
        raise ValueError(f"--out {args.out}: a {args.format} file must end in "
                         f"{' or '.join(FORMATS[args.format])}")
    if args.mesh is not None and not args.mesh.is_file():
        raise ValueError(f"--mesh {args.mesh}: no such file (write one with `chisel mesh`)")


def modes_past_axial(mesh: Any, source: SolidSource, *, order: int, n_axial: int) -> int:
    """Modes below 1.12 × the sliced rod's ``n_axial``-th frequency (inertia count), + 2."""
    from chisel.fem1d import rod_modes
    from chisel.fem1d.rods import source_sliced_rod
    from chisel.fem3d import Material, assemble
    from chisel.fem3d.modal import count_modes_below

    rod = rod_modes(source_sliced_rod(source), n_axial).frequencies_hz
    assembly = assemble(mesh, Material.from_params(source.params), order=order)
    return count_modes_below(assembly, CUTOFF_MARGIN * float(rod[-1]))[1] + EXTRA_MODES


def run(args: argparse.Namespace, params: ChiselParams) -> int:
    """Mesh (or read ``--mesh``) and write the ``.inp``; print its node sets."""
    _check(args)
    from chisel.fem3d.calculix import inp_text
    from chisel.fem3d.forms import Material
    from chisel.fem3d.mesh import skfem_mesh
    from chisel.geometry.graded_mesh import graded_mesh
    from chisel.geometry.params import MM
    from chisel.geometry.tetmesh import TetMesh, check_extent, read_vtu
    from chisel.studies.memory import check_source, memory_bound

    source = opts.source_from(args, params)
    if args.mesh is not None:
        mesh = read_vtu(args.mesh)
        check_extent(mesh, source.length_mm, where=f"--mesh {args.mesh}")
        mesh = TetMesh(points_mm=mesh.points_mm, tets=mesh.tets, tags=mesh.tags,
                       gauge_mm=np.array(source.gauge_mm), info=mesh.info)
    else:
        h_mm = DEFAULT_H_MM if args.h_mm is None else args.h_mm
        check_source(source, h_mm=h_mm, order=args.order,
                     bound_gb=memory_bound(args.max_memory_gb))
        mesh = graded_mesh(source, h_mm=h_mm, cache_dir=opts.mesh_cache(args))
    m = skfem_mesh(mesh)
    n_modes = args.n_modes or modes_past_axial(m, source, order=args.order, n_axial=args.n_axial)
    text = inp_text(m, Material.from_params(params), order=args.order, n_modes=n_modes,
                    gauge_z_m=source.gauge_z_mm * MM,
                    heading=f"chisel: {source.label}, {m.p.shape[1]} vertices, {m.t.shape[1]} "
                            f"tets, order {args.order}")
    with atomic_path(args.out) as tmp:
        tmp.write_text(text)
    sets = [line.split("=")[1] for line in text.splitlines() if line.startswith("*NSET")]
    data = {"out": str(args.out), "format": args.format, "order": args.order,
            "element": "C3D10" if args.order == 2 else "C3D4", "n_modes": n_modes,
            "vertices": int(m.p.shape[1]), "tets": int(m.t.shape[1]), "node_sets": sets,
            "gauge_z_mm": source.gauge_z_mm, "units": "m, kg, s, N, Pa"}
    if args.json:
        print_json(args, data)
        return 0
    print(format_table(("quantity", "value"), [(k, str(v)) for k, v in data.items()]))
    print(f"run it with: cd {args.out.parent or '.'} && ccx -i {args.out.stem}")
    return 0
