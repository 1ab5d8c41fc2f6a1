"""``chisel study [--out DIR] [--quick] [--cad FILE.step]``: the end-to-end cross-check and
its report, on the parametric chisel or on a STEP solid."""

from __future__ import annotations

import argparse
from pathlib import Path

from chisel.geometry import ChiselParams
from chisel.geometry.solids import DEFAULT_KIND
from chisel.studies.cad_input import (
    add_cad_options,
    cad_gauge_z_mm,
    check_cad_memory,
    read_cad_args,
)
from chisel.studies.cli.options import default_of
from chisel.studies.cli.progress import command_progress
from chisel.studies.damping_law import add_damping_arguments, options_from_args
from chisel.studies.memory import add_memory_option, check_solve_memory, memory_bound
from chisel.studies.report.output import (
    check_writable,
    output_lock,
    print_json,
    remove_stale_temporaries,
)
from chisel.studies.study import StudyOptions


def register(sub: argparse._SubParsersAction, common: argparse.ArgumentParser) -> None:
    """Add ``study``."""
    s = sub.add_parser("study", parents=[common],
                       help="paper, 1D and 3D models, comparison, convergence, renders, report")
    s.add_argument("--out", type=Path, default=Path("out"), help="output directory (out)")
    s.add_argument("--quick", action="store_true",
                   help="coarse settings (a few minutes at most; used by the test suite)")
    s.add_argument("--h-mm", type=float, default=None,
                   help="chisel mesh size of the 1D-vs-3D comparison [mm] (default "
                        f"{default_of(StudyOptions, 'h_mm'):g})")
    s.add_argument("--cache", type=Path, default=None,
                   help="step cache for resuming (default: OUT/.cache)")
    s.add_argument("--mesh-cache", type=Path, default=None,
                   help="mesh cache directory (default: the mesher's)")
    add_damping_arguments(s)
    add_memory_option(s)
    add_cad_options(s)
    s.set_defaults(func=run)


def run(args: argparse.Namespace, params: ChiselParams) -> int:
    """Run the study into ``--out``; print where the report is (``--json``: the paths)."""
    from chisel.studies.report import write_report
    from chisel.studies.steps import StepCache
    from chisel.studies.study import run_study

    values = {"h_mm": args.h_mm, "max_memory_gb": args.max_memory_gb,
              "mesh_cache": None if args.mesh_cache is None else str(args.mesh_cache),
              "damping": options_from_args(args)}
    options = StudyOptions.preset(quick=args.quick,
                                  **{k: v for k, v in values.items() if v is not None})
    cad = read_cad_args(args)
    bound = memory_bound(args.max_memory_gb)
    if not options.quick and options.max_memory_gb > bound:
        raise ValueError(f"the study's 3D sweeps plan up to {options.max_memory_gb:g} GB per "
                         f"solve, more than the {bound:.3g} GB this machine allows (half its "
                         "available memory); pass --max-memory-gb (fewer sweep levels) or "
                         "--quick")
    if cad is None:
        check_solve_memory(params, h_mm=options.h_mm, kind=DEFAULT_KIND, order=2,
                           bound_gb=bound)
    else:
        cad_gauge_z_mm(cad, params)  # a gauge off the solid fails here, before any step
        check_cad_memory(cad, h_mm=options.h_mm, bound_gb=bound)
    check_writable(args.out, option="--out", directory=True)
    if args.cache is not None:
        check_writable(args.cache, option="--cache", directory=True)
    cache_dir = args.cache or args.out / ".cache"
    with output_lock(args.out), command_progress(args):
        if args.cache is not None:
            remove_stale_temporaries(cache_dir)
        if cad is None:
            result = run_study(params, options, cache=StepCache(cache_dir), out=args.out)
        else:
            from chisel.studies.cad_study import run_cad_study

            result = run_cad_study(cad, params, options, cache=StepCache(cache_dir),
                                   out=args.out)
        paths = write_report(result, args.out)
    if args.json:
        print_json(args, {"paths": paths, "seconds": result.meta.seconds,
                          "steps_computed": list(result.meta.steps_computed)})
    else:
        print(f"report: {paths['markdown']} and {paths['html']}; numbers: {paths['results']} "
              f"({result.meta.seconds:.0f} s)")
    return 0
