"""``chisel study [--out DIR] [--quick] [--cad FILE.step]``: the end-to-end cross-check and
its report, on the parametric chisel or on a STEP solid."""

from __future__ import annotations

import argparse
from pathlib import Path

from chisel.geometry import ChiselParams
from chisel.studies.cli import options as opts
from chisel.studies.cli.commands import summary
from chisel.studies.cli.progress import command_progress
from chisel.studies.report.output import (
    check_writable,
    output_lock,
    print_json,
    remove_stale_temporaries,
)
from chisel.studies.study import StudyOptions


def register(sub: argparse._SubParsersAction, common: argparse.ArgumentParser) -> None:
    """Add ``study``."""
    s = sub.add_parser("study", parents=[common], help=summary("study"))
    s.add_argument("--out", type=Path, default=Path("out"), help="output directory (out)")
    s.add_argument("--quick", action="store_true",
                   help="coarse settings (seconds; used by the test suite)")
    s.add_argument("--method-checks", action="store_true",
                   help="also the nested P1/P2 refinement of a pytetwild mesh and the faceting "
                        "sweep (minutes; `chisel converge --model 3d` alone)")
    s.add_argument("--cache", type=Path, default=None,
                   help="step cache for resuming (default: OUT/.cache)")
    opts.add_solid_command_options(s, certify=True, damping=True)
    opts.add_informed_options(s, optional=True)
    s.set_defaults(func=run)


def study_options(args: argparse.Namespace) -> StudyOptions:
    """The :class:`StudyOptions` of the command line (the preset's certified sequence with the
    certified-sequence options given, :data:`~chisel.studies.cli.options.CERTIFY_OPTIONS`)."""
    from dataclasses import replace

    preset = StudyOptions.preset(quick=args.quick)
    given = {k: getattr(args, k) for k in opts.CERTIFY_OPTIONS if getattr(args, k) is not None}
    certify = opts.options_from(type(preset.certify), argparse.Namespace(**given),
                           {k: k for k in given}, **{k: v for k, v in vars(preset.certify).items()
                                                     if k not in given})
    informed = opts.optional_informed_options(args, preset.informed)
    return replace(preset, certify=certify, method_checks=args.method_checks, informed=informed,
                   damping=opts.damping_options(args), max_memory_gb=args.max_memory_gb,
                   mesh_cache=opts.mesh_cache(args))


def run(args: argparse.Namespace, params: ChiselParams) -> int:
    """Run the study into ``--out``; print where the report is (``--json``: the paths)."""
    from chisel.studies.memory import check_certified, memory_bound
    from chisel.studies.report import write_report
    from chisel.studies.steps import StepCache
    from chisel.studies.study import run_study

    bound = memory_bound(args.max_memory_gb)
    options = study_options(args)
    source = opts.source_from(args, params)
    check_certified(source, h0_mm=options.certify.h0_mm, bound_gb=bound)
    check_writable(args.out, option="--out", directory=True)
    if args.cache is not None:
        check_writable(args.cache, option="--cache", directory=True)
    cache_dir = args.cache or args.out / ".cache"
    with output_lock(args.out), command_progress(args):
        if args.cache is not None:
            remove_stale_temporaries(cache_dir)
        result = run_study(source, options, cache=StepCache(cache_dir), out=args.out)
        paths = write_report(result, args.out)
    if args.json:
        print_json(args, {"paths": paths, "seconds": result.meta.seconds,
                          "steps_computed": list(result.meta.steps_computed)})
    else:
        print(f"report: {paths['markdown']} and {paths['html']}; numbers: {paths['results']} "
              f"({result.meta.seconds:.0f} s)")
    return 0
