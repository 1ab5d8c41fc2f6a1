"""``chisel export --format inp``: the 3D model as a CalculiX/Abaqus input file.

The file holds the mesh (C3D10 from P2 or C3D4 from P1) in metres, the material, the clamp as
node set ``CLAMP`` with ``*BOUNDARY``, node sets ``IMPACT``, ``LATERAL`` and ``GAUGE``, and a
``*FREQUENCY`` step (:func:`chisel.fem3d.calculix.inp_text`). ``ccx -i NAME`` runs it
unchanged and gives the frequencies ``chisel modes --model 3d --mesh`` gives on the same mesh.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from chisel.geometry import ChiselParams
from chisel.geometry.solids import DEFAULT_KIND
from chisel.studies.report.output import atomic_path, format_table, print_json

FORMATS = {"inp": (".inp",)}  #: export format and the file suffixes it allows


def register(sub: argparse._SubParsersAction, common: argparse.ArgumentParser) -> None:
    """Add ``export``."""
    e = sub.add_parser("export", parents=[common],
                       help="the 3D model as a CalculiX/Abaqus .inp (mesh, material, clamp, "
                            "*FREQUENCY)")
    e.add_argument("--format", choices=tuple(FORMATS), default="inp", help="file format (inp)")
    where = e.add_mutually_exclusive_group()
    where.add_argument("--h-mm", type=float, default=None, help="mesh size [mm]")
    where.add_argument("--mesh", type=Path, default=None, metavar="FILE.vtu",
                       help="export this tet mesh (with its clamp tag), e.g. from `chisel mesh`")
    e.add_argument("--order", type=int, choices=(1, 2), default=2,
                   help="element order: 2 = C3D10 (default), 1 = C3D4")
    e.add_argument("--n-modes", type=int, default=10, help="modes of the *FREQUENCY step (10)")
    e.add_argument("--mesh-cache", type=Path, default=None, help="mesh cache directory")
    e.add_argument("--out", type=Path, default=Path("chisel.inp"), metavar="FILE.inp")
    e.set_defaults(func=run)


def _check(args: argparse.Namespace) -> None:
    """Bad options fail here, before any meshing."""
    if args.h_mm is not None and not args.h_mm > 0:
        raise ValueError(f"--h-mm must be > 0, got {args.h_mm}")
    if args.n_modes < 1:
        raise ValueError(f"--n-modes must be >= 1, got {args.n_modes}")
    if args.out.suffix.lower() not in FORMATS[args.format]:
        raise ValueError(f"--out {args.out}: a {args.format} file must end in "
                         f"{' or '.join(FORMATS[args.format])}")
    if args.mesh is not None and not args.mesh.is_file():
        raise ValueError(f"--mesh {args.mesh}: no such file (write one with `chisel mesh`)")


def run(args: argparse.Namespace, params: ChiselParams) -> int:
    """Mesh (or read ``--mesh``) and write the ``.inp``; print its node sets."""
    _check(args)
    from chisel.fem3d.calculix import inp_text
    from chisel.fem3d.forms import Material
    from chisel.fem3d.mesh import skfem_mesh
    from chisel.geometry.mesh import DEFAULT_H_MM, check_request, mesh_solid, with_gauge
    from chisel.geometry.params import MM
    from chisel.geometry.tetmesh import read_vtu

    if args.mesh is not None:
        mesh = with_gauge(read_vtu(args.mesh), params)
    else:
        h_mm = DEFAULT_H_MM if args.h_mm is None else args.h_mm
        check_request(h_mm=h_mm, kind=DEFAULT_KIND, mesher="pytetwild")
        mesh = mesh_solid(params, h_mm=h_mm, cache_dir=args.mesh_cache)
    m = skfem_mesh(mesh)
    text = inp_text(m, Material.from_params(params), order=args.order, n_modes=args.n_modes,
                    gauge_z_m=float(mesh.gauge_mm[2]) * MM,
                    heading=f"chisel: {mesh.n_points} vertices, {mesh.n_tets} tets, "
                            f"order {args.order}")
    with atomic_path(args.out) as tmp:
        tmp.write_text(text)
    sets = [line.split("=")[1] for line in text.splitlines() if line.startswith("*NSET")]
    data = {"out": str(args.out), "format": args.format, "order": args.order,
            "element": "C3D10" if args.order == 2 else "C3D4", "n_modes": args.n_modes,
            "vertices": mesh.n_points, "tets": mesh.n_tets, "node_sets": sets,
            "units": "m, kg, s, N, Pa"}
    if args.json:
        print_json(args, data)
        return 0
    print(format_table(("quantity", "value"), [(k, str(v)) for k, v in data.items()]))
    print(f"run it with: cd {args.out.parent or '.'} && ccx -i {args.out.stem}")
    return 0
