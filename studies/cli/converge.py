"""``chisel converge --model 1d|3d``: convergence table, ``--json``, CSV and a log-log PNG."""

from __future__ import annotations

import argparse
from functools import partial
from pathlib import Path

import numpy as np
from chisel.geometry import ChiselParams
from chisel.studies.cli import options as opts
from chisel.studies.cli.commands import summary
from chisel.studies.cli.progress import command_progress
from chisel.studies.convergence.nested import Sweep3DOptions
from chisel.studies.convergence.richardson import ConvergenceResult
from chisel.studies.convergence.rod import convergence_1d
from chisel.studies.report.figures import error_figure
from chisel.studies.report.output import (
    check_writable,
    format_table,
    output_lock,
    print_json,
    save_figure,
    write_csv,
)

#: the solid ``converge --model 3d`` refines unless told: its rod is exact (analytic reference)
DEFAULT_3D_KIND = "uniform_cylinder"


def register(sub: argparse._SubParsersAction, common: argparse.ArgumentParser) -> None:
    """Add ``converge``."""
    c = sub.add_parser("converge", parents=[common], help=summary("converge"))
    c.add_argument("--model", choices=("1d", "3d"), required=True,
                   help="1d: the rod refined; 3d: nested P1/P2 refinement and the faceting sweep")
    d = partial(opts.default_of, Sweep3DOptions)
    c.add_argument("--levels", type=int, default=None,
                   help="1D: doublings of 4/4/4/3 (default "
                        f"{opts.default_arg(convergence_1d, 'levels')}); 3D: uniform refinements "
                        f"(default {d('levels')})")
    c.add_argument("--modes", type=int, default=None,
                   help=f"axial modes to follow (default {d('n_axial')})")
    c.add_argument("--out", type=Path, default=Path("out/converge"),
                   help="directory for convergence.csv and convergence.png")
    c.add_argument("--h-mm", type=float, default=None,
                   help=f"3D: base mesh size [mm] (default {d('h_mm'):g})")
    c.add_argument("--orders", type=int, nargs="+", default=None, choices=(1, 2),
                   help=f"3D: element orders (default {' '.join(map(str, d('orders')))})")
    c.add_argument("--base-h-mm", type=float, nargs="*", default=None,
                   help="3D: base mesh sizes of the geometry (faceting) sweep [mm]")
    c.add_argument("--cache", type=Path, default=None,
                   help="3D: step cache directory for resuming (default: OUT/.cache)")
    opts.add_solid_command_options(c, default_kind=f"{DEFAULT_3D_KIND} for 3D (its rod is "
                                                   "exact), drawing for 1D")
    c.set_defaults(func=run)


def run(args: argparse.Namespace, params: ChiselParams) -> int:
    """Run the sweep(s), print the table (or JSON), write CSV and PNG."""
    if args.modes is not None and args.modes < 1:
        raise ValueError(f"--modes must be >= 1, got {args.modes}")
    check_writable(args.out, option="--out", directory=True)
    with output_lock(args.out), command_progress(args):
        results, geometry = _sweeps(args, params)
    rows: list = []
    header: list[str] = []
    for res in results:
        header, more = res.to_rows()
        rows += more
    csv_path = write_csv(args.out / "convergence.csv", header, rows)
    png = save_figure(error_figure(results, title=f"Convergence ({args.model})"),
                      args.out / "convergence.png", dpi=120)
    if args.json:
        print_json(args, {"sweeps": [r.to_dict() for r in results], "csv": csv_path, "png": png,
                          "geometry": None if geometry is None else geometry.to_dict()})
        return 0
    print("\n\n".join(convergence_text(r) for r in results))
    if geometry is not None:
        print("\n" + geometry_text(geometry))
    print(f"\nwrote {csv_path} and {png}")
    return 0


#: Sweep3DOptions field -> ``chisel converge`` option
_SWEEP_3D_OPTIONS = {"h_mm": "h_mm", "orders": "orders", "levels": "levels",
                     "n_axial": "modes", "base_h_mm": "base_h_mm",
                     "max_memory_gb": "max_memory_gb"}


def _sweeps(args: argparse.Namespace, params: ChiselParams) -> tuple[list, object]:
    """The sweeps and the geometry sweep (3D only, else None)."""
    if args.model == "1d":
        from chisel.geometry.source import Capability
        from chisel.studies.convergence.rod import convergence_1d, sliced_convergence

        source = opts.source_from(args, params)
        levels = args.levels or opts.default_arg(convergence_1d, "levels")
        n_modes = args.modes or opts.default_arg(convergence_1d, "n_modes")
        if source.supports(Capability.PAPER):
            return [convergence_1d(params, levels=levels, n_modes=n_modes)], None
        return [sliced_convergence(source, levels=levels, n_modes=n_modes)], None
    from chisel.studies.convergence.nested import convergence_3d
    from chisel.studies.steps import StepCache

    if args.cad is None and args.kind is None:
        args.kind = DEFAULT_3D_KIND
    source = opts.source_from(args, params)
    from chisel.studies.memory import memory_bound

    args.max_memory_gb = memory_bound(args.max_memory_gb)  # the machine's, if not given
    options = opts.options_from(Sweep3DOptions, args, _SWEEP_3D_OPTIONS,
                                mesh_cache=opts.mesh_cache(args))
    result = convergence_3d(source, options, cache=StepCache(args.cache or args.out / ".cache"))
    return list(result.sweeps), result.geometry


def geometry_text(geometry) -> str:
    """The geometry (faceting) sweep table."""
    header = ["base h [mm]", "DOFs", "volume err"] + [
        f"mode {k + 1}: f [Hz] (disc. / geom.)" for k in range(geometry.frequencies_hz.shape[1])]
    rows = [[f"{h:g}", int(d), f"{100 * v:+.3f} %"] + [
        f"{f:.1f} ({100 * a:+.3f} % / {100 * g:+.3f} %)"
        for f, a, g in zip(geometry.frequencies_hz[i], geometry.discretisation_rel[i],
                           geometry.geometry_rel[i], strict=True)]
        for i, (h, d, v) in enumerate(zip(geometry.h_mm, geometry.dofs,
                                          geometry.volume_rel_error, strict=True))]
    return ("Geometry (faceting) sweep, P2 on independent meshes: discretisation part scaled "
            "from the refinement sweep, geometry part relative to the finest mesh\n"
            + format_table(header, rows))


def convergence_text(res: ConvergenceResult) -> str:
    """The terminal table of one sweep: f per level, order, f∞ ± error, converged level."""
    f, err = res.frequencies_hz, res.relative_errors
    header = ["level", "DOFs"] + [f"mode {k + 1} [Hz] (err)" for k in range(res.n_modes)]
    rows = [[lab, int(d)] + [f"{f[i, k]:.1f} ({100 * err[i, k]:+.3f} %)"
                             for k in range(res.n_modes)]
            for i, (lab, d) in enumerate(zip(res.level_labels, res.dofs, strict=True))]
    first = res.first_converged_level
    rows.append(["order", f"theory {res.theory_order:g}"]
                + [f"{p:.3f}" if np.isfinite(p) else "n/a" for p in res.observed_order])
    rows.append(["f∞ ± err", ""] + [f"{a:.2f} ± {e:.2g}" for a, e in
                                    zip(res.extrapolated_hz, res.extrapolation_error_hz,
                                        strict=True)])
    rows.append(["< 0.1 % at", ""] + [res.level_labels[i] if i >= 0 else "not reached"
                                      for i in first])
    lines = [f"Convergence of the axial frequencies: {res.model}", format_table(header, rows)]
    lines += [f"note: {n}" for n in res.notes]
    if res.stopped:
        lines.append(f"sweep stopped early: {res.stopped}")
    return "\n".join(lines)
