"""``chisel modes --model 1d|3d``: the rods of a solid, or its 3D modes (one level, a mesh file,
or the certified sequence with ``--rtol``)."""

from __future__ import annotations

import argparse
import itertools
import sys
from functools import partial
from pathlib import Path
from typing import TYPE_CHECKING, Any

from chisel.geometry import ChiselParams
from chisel.studies.cli import options as opts
from chisel.studies.cli.commands import summary
from chisel.studies.comparison import RodName
from chisel.studies.modes import MODELS, ModesOptions, ModesRod, RodModesResult, SolidModesResult
from chisel.studies.report.output import check_writable, format_table, print_json

if TYPE_CHECKING:
    from chisel.geometry.source import SolidSource
    from chisel.studies.convergence.certified import CertifiedFrequencies
    from chisel.studies.informed import InformedDesign

_MODES_OPTIONS = {"n_axial": "n_axial", "elements": "elements",
                  "element_length_mm": "element_length_mm", "order": "order", "h_mm": "h_mm",
                  "mesh": "mesh", "mesh_units": "mesh_units", "rods": "rod"}


def register(sub: argparse._SubParsersAction, common: argparse.ArgumentParser) -> None:
    """Add ``modes``."""
    d = partial(opts.default_of, ModesOptions)
    m = sub.add_parser("modes", parents=[common], help=summary("modes"))
    m.add_argument("--model", choices=MODELS, required=True,
                   help="1d: the rods; 3d: the solid")
    m.add_argument("--n-axial", type=int, help=f"axial modes wanted (default {d('n_axial')})")
    m.add_argument("--rod", nargs="+", choices=[str(r) for r in ModesRod], metavar="ROD",
                   help="1D: the rods to solve, any of paper (the paper's 15 elements, nominal "
                        "areas), converged (1 mm elements: the nominal and the sliced rod), "
                        "informed (the sliced rod with lateral inertia and the regions' "
                        f"compliances) (default: {' '.join(d('rods'))})")
    m.add_argument("--elements", type=int, nargs=4, metavar="N",
                   help="1D: the paper rod's elements per section, top to bottom (default "
                        f"{' '.join(map(str, d('elements')))})")
    m.add_argument("--element-length-mm", type=float, metavar="MM",
                   help="1D: longest element of the converged rods "
                        f"(default {d('element_length_mm'):g} mm)")
    where = m.add_mutually_exclusive_group()
    where.add_argument("--h-mm", type=float,
                       help=f"3D: size of the graded curved level [mm] (default {d('h_mm'):g})")
    where.add_argument("--mesh", type=Path, metavar="FILE.vtu",
                       help="3D: solve this tet mesh (with its clamp tag), e.g. from `chisel mesh`")
    m.add_argument("--order", type=int, choices=(1, 2),
                   help=f"3D on --mesh: element order (default {d('order')})")
    m.add_argument("--mesh-units", choices=("mm", "m"),
                   help=f"coordinate units of --mesh (default {d('mesh_units')})")
    m.add_argument("--vtu", type=Path, metavar="DIR",
                   help="3D: every mode as DIR/modes.pvd (ParaView; time step = mode number)")
    m.add_argument("--uff", type=Path, metavar="FILE.uff",
                   help="3D: every mode as UFF dataset 55 (with the nodes, dataset 2411)")
    opts.add_solid_command_options(m, certify=True)
    opts.add_informed_options(m)
    m.set_defaults(func=run)


def _check_mode_files(args: argparse.Namespace) -> None:
    """``--vtu`` and ``--uff`` need the 3D model and a known suffix (checked before work)."""
    for option in ("vtu", "uff"):
        if getattr(args, option) is not None and (args.model != "3d" or args.rtol is not None):
            raise ValueError(f"--{option} needs --model 3d without --rtol (the modes of one "
                             "mesh)")
    if args.uff is not None:
        if args.uff.suffix.lower() not in (".uff", ".unv"):
            raise ValueError(f"--uff {args.uff}: the file name must end in .uff or .unv")
        check_writable(args.uff, option="--uff")
    if args.vtu is not None:
        check_writable(args.vtu, option="--vtu", directory=True)


def _write_mode_files(args: argparse.Namespace, result: SolidModesResult) -> dict[str, str]:
    """``--vtu`` (PVD collection) and ``--uff`` (dataset 55) of every computed 3D mode."""
    from chisel.geometry.graded_mesh import corner_mesh
    from chisel.studies.report.modeset import mode_set, write_modes_uff
    from chisel.studies.report.paraview import write_mode_collection

    if args.vtu is None and args.uff is None:
        return {}
    modes, files = mode_set(corner_mesh(result.tet_mesh), result.axial), {}
    if args.vtu is not None:
        files["vtu"] = str(write_mode_collection(modes, args.vtu))
    if args.uff is not None:
        files["uff"] = str(write_modes_uff(modes, args.uff))
    return files


def run(args: argparse.Namespace, params: ChiselParams) -> int:
    """Solve and print the modes (``--json``: every computed mode); write ``--vtu``/``--uff``."""
    from chisel.studies.memory import memory_bound

    source = opts.source_from(args, params)
    if source.is_step and args.elements is not None:
        raise ValueError("--cad takes no --elements: a STEP solid's rods come from its sliced "
                         "sections (size them with --element-length-mm)")
    if args.model != "1d" and (args.rod is not None or args.region_h_mm is not None):
        raise ValueError("--rod and --region-h-mm choose the 1D rods: they need --model 1d")
    options = opts.options_from(ModesOptions, args, _MODES_OPTIONS, model=args.model,
                                informed=opts.informed_options(args))
    bound = memory_bound(args.max_memory_gb)
    if args.rtol is not None:
        return _run_certified(args, source, options, bound)
    opts.refuse_certify_options(args, "they need --rtol")
    _check_mode_files(args)
    if options.model == "1d":
        from chisel.studies.modes import rod_modes_result

        result: Any = rod_modes_result(source, options)
        data, text = result.to_dict(), rods_text(result)
    else:
        from chisel.studies.modes import solid_modes_result

        result = solid_modes_result(source, options, max_memory_gb=bound,
                                    cache_dir=opts.mesh_cache(args))
        data = result.to_dict() | _write_mode_files(args, result)
        text = modes_text(result)
    data["source"] = source.describe().to_dict()
    if args.json:
        print_json(args, data)
        return 0
    print(text)
    for key, what in (("vtu", "ParaView collection"), ("uff", "UFF dataset 55")):
        if key in data:
            print(f"{what}: {data[key]}")
    return 0


def _run_certified(args: argparse.Namespace, source: SolidSource, options: ModesOptions,
                   bound: float) -> int:
    """``modes --model 3d --rtol R``: the certified sequence (a line on stderr if ``--rtol``
    was not met: the bars printed hold, wider than asked)."""
    from chisel.fem1d import rod_modes
    from chisel.fem1d.rods import source_sliced_rod
    from chisel.studies.convergence.certified import certify_frequencies
    from chisel.studies.memory import check_certified

    if args.model != "3d":
        raise ValueError("--rtol needs --model 3d (the 1D rod is solved exactly per mesh)")
    if args.mesh is not None or args.h_mm is not None or args.order is not None:
        raise ValueError("--rtol builds its own graded P2 meshes: drop --mesh, --h-mm, --order")
    certify = opts.certify_options(args, rtol=args.rtol, n_axial=options.n_axial,
                                   max_memory_gb=bound)
    check_certified(source, h0_mm=certify.h0_mm, bound_gb=bound)
    estimates = rod_modes(source_sliced_rod(source), certify.n_axial).frequencies_hz
    result = certify_frequencies(source, options=certify, estimates_hz=estimates,
                                 cache_dir=opts.mesh_cache(args))
    if args.json:
        print_json(args, {"model": "3d", "certified": result.to_dict(),
                          "source": source.describe().to_dict()})
    else:
        print(certified_text(result))
    if not result.converged:  # the bars printed still hold; the request was not met
        print(f"chisel modes: --rtol {args.rtol:g} not reached: {result.stop_reason}",
              file=sys.stderr)
    return 0


def rods_text(r: RodModesResult) -> str:
    """The human-readable form of ``chisel modes --model 1d``."""
    rods = [n for n in RodName if r.rods[n] is not None]
    e = r.discretisation_rel
    n = len(r.rods[rods[0]].frequencies_hz)
    rows = [(k + 1, *[f"{r.rods[x].frequencies_hz[k]:.1f}" for x in rods],
             *(() if e is None else (f"{100 * e[k]:+.3f} %",))) for k in range(n)]
    head = ("mode", *[f"{x} rod, {r.rods[x].elements} el. [Hz]" for x in rods],
            *(() if e is None else ("paper rod's discretisation",)))
    parts = ["Axial modes of the rods\n" + format_table(head, rows)]
    if r.informed is not None:
        parts.append(informed_text(r.informed))
    return "\n\n".join(parts)


def informed_text(d: InformedDesign) -> str:
    """The informed rod's terms and regions (an ``InformedDesign``) as text."""
    terms = d.terms
    steps = format_table(
        ("term", *[f"mode {k + 1}" for k in range(len(d.informed_hz))], "C [m/N]"),
        [(t.name, *[f"{100 * (f / g - 1):+.3f} %" for f, g in zip(
            t.frequencies_hz, p.frequencies_hz, strict=True)],
          f"{t.compliance_m_per_n:+.3e}" if t.compliance_m_per_n else "")
         for p, t in itertools.pairwise(terms)])
    regions = format_table(
        ("region", "z [mm]", "solve", "E·C sliding [1/m]", "clamped [1/m]", "cache"),
        [(x.region.name, f"{1e3 * x.region.z_lo:.1f}-{1e3 * x.region.z_hi:.1f}", x.method,
          f"{x.sliding.total:+.4f}", "" if x.clamped is None else f"{x.clamped.total:+.4f}",
          "solved now" if x.computed else "read") for x in d.regions])
    return (f"The informed rod, term by term (each term's change of f, from the sliced rod)\n"
            f"{steps}\n\nIts regions (static solves; one design with them cached: "
            f"{1e3 * d.seconds_per_design:.1f} ms)\n{regions}")


def modes_text(r: SolidModesResult) -> str:
    """The human-readable form of ``chisel modes --model 3d``."""
    data = r.to_dict()
    rows = [(x["mode"], f"{x['f_hz']:.1f}", x["kind"], x.get("axial_index") or "",
             f"{x['axial_energy_fraction']:.3f}", f"{x['residual']:.1e}") for x in data["modes"]]
    m = r.mesh
    return (format_table(("mode", "f [Hz]", "kind", "axial #", "axial energy", "residual"), rows)
            + f"\n\nP{m.order}, {m.nodes} nodes, {m.tets} tets, {m.dofs} dofs ({r.source}); "
              f"{r.axial.count_below_cutoff} modes below {r.axial.cutoff_hz:.0f} Hz "
              "(all found: inertia check)")


def certified_text(c: CertifiedFrequencies) -> str:
    """Levels and certified frequencies (a ``CertifiedFrequencies``) as text."""
    levels = format_table(
        ("level", "h [mm]", "DOFs", "mesh [s]", "solve [s]", "volume error", "axial [Hz]"),
        [(i + 1, f"{lv.h_mm:.3g}", lv.dofs, f"{lv.mesh_seconds:.1f}", f"{lv.solve_seconds:.1f}",
          f"{lv.volume_rel_error:+.1e}", " ".join(f"{f:.1f}" for f in lv.axial_hz))
         for i, lv in enumerate(c.levels)])
    modes = format_table(
        ("axial #", "f [Hz]", "error [Hz]", "rel. error", "order (h)", "asymptotic"),
        [(k + 1, f"{f:.2f}", f"{e:.2f}", f"{r:.1e}", f"{q:.2f}", "yes" if a else "no")
         for k, (f, e, r, q, a) in enumerate(zip(
             c.frequencies_hz, c.errors_hz, c.relative_errors, c.orders, c.asymptotic,
             strict=True))])
    on = f" on {c.solved_on}" if c.solved_on else ""
    return (f"{levels}\n\n{modes}\n\n{c.stop_reason}: rtol {c.rtol:g}, {len(c.levels)} "
            f"levels{on}, {c.seconds:.0f} s")
