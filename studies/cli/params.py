"""``chisel params``: every parameter with its unit, default, current value and range."""

from __future__ import annotations

import argparse

from chisel.geometry import ChiselParams, parameter_table
from chisel.studies.cli.commands import summary
from chisel.studies.report.output import format_table, print_json


def register(sub: argparse._SubParsersAction, common: argparse.ArgumentParser) -> None:
    """Add ``params``."""
    p = sub.add_parser("params", parents=[common], help=summary("params"))
    p.set_defaults(func=run)


#: ``chisel params`` fits a terminal this wide; the meaning column wraps
WIDTH = 100


def run(args: argparse.Namespace, params: ChiselParams) -> int:
    """Print the parameter table (``--json``: a list of {name, unit, default, value, min, max})."""
    table = parameter_table(params)
    if args.json:
        print_json(args, {"table": table})
        return 0
    rows = [
        (r["name"], r["unit"], f"{r['value']:g}", f"{r['default']:g}",
         f"{'[' if r['min_inclusive'] else '('}{r['min']:g}, "
         f"{r['max']:g}{']' if r['max_inclusive'] else ')'}", r["doc"])
        for r in table
    ]
    print(format_table(("name", "unit", "value", "default", "allowed", "meaning"), rows,
                       width=WIDTH))
    return 0
