"""``chisel sweep SPEC.toml --out DIR``: a design sweep on Dask, its table, indices and report."""

from __future__ import annotations

import argparse
from functools import partial
from pathlib import Path

from chisel.geometry import ChiselParams
from chisel.studies.cli import options as opts
from chisel.studies.cli.commands import summary
from chisel.studies.cli.progress import command_progress
from chisel.studies.report.output import check_writable, dumps, output_lock
from chisel.studies.sweep.run import RunOptions

_OPTIONS = {"workers": "workers", "scheduler": "scheduler", "memory_limit_gb": "memory_limit_gb",
            "chunk_size": "chunk_size", "cache_dir": "mesh_cache", "max_memory_gb": "max_memory_gb"}


def register(sub: argparse._SubParsersAction, common: argparse.ArgumentParser) -> None:
    """Add ``sweep``."""
    s = sub.add_parser("sweep", parents=[common], help=summary("sweep"))
    d = partial(opts.default_of, RunOptions)
    s.add_argument("spec", type=Path, metavar="SPEC.toml", help="the sweep specification")
    s.add_argument("--out", type=Path, required=True,
                   help="directory for cases.parquet, summary.json, report.md, cases/")
    where = s.add_mutually_exclusive_group()
    where.add_argument("--workers", type=int, default=None,
                       help=f"local worker processes, one thread each (default {d('workers')}; "
                            "0: run in this process)")
    where.add_argument("--scheduler", default=None, metavar="tcp://HOST:PORT",
                       help="run on an existing Dask scheduler instead")
    s.add_argument("--memory-limit-gb", type=float, default=None,
                   help="memory limit of each local worker [GB] (default: Dask's share)")
    s.add_argument("--chunk-size", type=int, default=None,
                   help=f"1D-only cases per task (default {d('chunk_size')}: about 8 tasks per "
                        "worker)")
    opts.add_memory_option(s)
    opts.add_mesh_cache_option(s)
    s.set_defaults(func=run)


def run(args: argparse.Namespace, params: ChiselParams) -> int:
    """Validate the spec and options, run the sweep, write the report; print where it is."""
    from chisel.studies.sweep.report import summarise, write_report
    from chisel.studies.sweep.run import check_size, run_sweep
    from chisel.studies.sweep.spec import load_spec

    spec = load_spec(args.spec)
    options = opts.options_from(RunOptions, args, _OPTIONS)
    check_size(spec, options)
    check_writable(args.out, option="--out", directory=True)
    with output_lock(args.out), command_progress(args):
        result = run_sweep(spec, params, out=args.out, run=options)
        data = write_report(summarise(spec, params, result), args.out,
                            getattr(args, "context", None))
    if args.json:
        print(dumps(data))
    else:
        c = data["cases"]
        print(f"{c['total']} cases ({c['ok']} ok, {c['failed']} failed, {c['loaded']} from the "
              f"cache) in {data['seconds']:.0f} s; table {result.table}, report "
              f"{args.out / 'report.md'}")
    return 0
