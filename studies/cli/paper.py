"""``chisel paper`` and ``chisel calibrate``: the paper's 1D workflow."""

from __future__ import annotations

import argparse
from pathlib import Path

from chisel.fem1d import PAPER_ELEMENTS
from chisel.geometry import ChiselParams
from chisel.geometry.source import parametric_source
from chisel.studies.calibrate import DEFAULT_FIT, TABLE1_HZ, calibrate
from chisel.studies.cli.commands import summary
from chisel.studies.paper import PAPER, reproduce_paper
from chisel.studies.report.output import (
    check_writable,
    format_table,
    print_json,
    save_figure,
)


def _elements(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--elements", type=int, nargs=4, default=list(PAPER_ELEMENTS),
                        metavar="N", help="elements per section, top to bottom (paper: 4 4 4 3)")


def register(sub: argparse._SubParsersAction, common: argparse.ArgumentParser) -> None:
    """Add ``paper`` and ``calibrate``."""
    p = sub.add_parser("paper", parents=[common], help=summary("paper"))
    p.add_argument("--out", type=Path, default=Path("out"), help="directory for fig6.png")
    p.set_defaults(func=run_paper)

    c = sub.add_parser("calibrate", parents=[common], help=summary("calibrate"))
    c.add_argument("--fit", nargs="+", default=list(DEFAULT_FIT), metavar="NAME",
                   help=f"parameters fitted (default {' '.join(DEFAULT_FIT)}; see chisel "
                        "params)")
    c.add_argument("--targets-hz", type=float, nargs="+", default=list(TABLE1_HZ), metavar="F",
                   help="target natural frequencies [Hz], lowest first (default the paper's "
                        "Table 1 measured ones)")
    _elements(c)
    c.set_defaults(func=run_calibrate)


def _pct(x: float) -> str:
    return f"{100 * x:+.3f} %"


def run_paper(args: argparse.Namespace, params: ChiselParams) -> int:
    """Print the paper's tables beside ours; write fig6.png."""
    from chisel.studies.report.plots import strain_figure

    check_writable(args.out, option="--out", directory=True)
    result = reproduce_paper(parametric_source(params).params)
    data = result.to_dict()
    fig = strain_figure(result.fig6, [f"xi = {x}" for x in PAPER["fig6_xi"]],
                        title="Gauge strain after an impact (paper Fig. 6)")
    data["fig6_png"] = str(save_figure(fig, args.out / "fig6.png", dpi=120))
    if args.json:
        print_json(args, data)
        return 0
    print(paper_text(data))
    return 0


def paper_text(data: dict) -> str:
    """The human-readable form of ``chisel paper``."""
    t1 = [(r["mode"], f"{r['f_hz']:.0f}", f"{r['paper_f_hz']:.0f}", _pct(r["rel_diff"]))
          for r in data["table1"]]
    t2 = [(r["xi"], f"{r['alpha']:.4f}", f"{r['paper_alpha']}", f"{r['beta']:.4g}",
           f"{r['paper_beta']:.3g}", _pct(r["rel_diff_beta"])) for r in data["table2"]]
    t4 = [(r["mode"], f"{r['xi']:.4f}", f"{r['f_hz']:.0f}", f"{r['from_paper_table1_hz']:.0f}",
           f"{r['paper_f_hz']:.0f}", f"{r['paper_implied_xi']:.4f}") for r in data["table4"]]
    m, ld = data["measured"], data["logdec"]
    return "\n\n".join([
        "Table 1: natural frequencies, 15-element rod\n" + format_table(
            ("mode", "ours [Hz]", "paper [Hz]", "diff"), t1),
        "Table 2: Rayleigh coefficients from w1 = 35419, w2 = 106257 rad/s\n" + format_table(
            ("xi", "alpha", "paper", "beta", "paper", "beta diff"), t2),
        f"eq. 5.3: a1/a7 = {ld['ratio']}, k = {ld['k']}: xi = {ld['xi']:.5f} exact "
        f"(small-xi form {ld['xi_small_damping']:.5f}; paper {ld['paper_xi']})",
        f"eq. 5.4: xi = {m['xi']}, w1* = {m['omega1']:.0f}, w2* = {m['omega2']:.0f} rad/s: "
        f"alpha = {m['alpha']:.2f} (paper {m['paper_alpha']}, {_pct(m['rel_diff_alpha'])}), "
        f"beta = {m['beta']:.4g} (paper {m['paper_beta']}, {_pct(m['rel_diff_beta'])})",
        "Table 4: damped frequencies with eq. 5.4\n" + format_table(
            ("mode", "xi_i", "ours [Hz]", "paper T1 + eq5.4 [Hz]", "paper T4 [Hz]",
             "xi implied by paper"), t4),
        "Discrepancies:\n" + "\n".join(f"- {d}" for d in data["discrepancies"]),
        f"Fig. 6 written to {data['fig6_png']}",
    ])


def run_calibrate(args: argparse.Namespace, params: ChiselParams) -> int:
    """Fit and report residuals and the Jacobian's rank and condition."""
    result = calibrate(parametric_source(params).params, targets_hz=args.targets_hz, fit=args.fit,
                       elements_per_section=args.elements)
    data = result.to_dict()
    if args.json:
        print_json(args, data)
        return 0
    print(format_table(("parameter", "initial", "fitted"),
                       [(p["name"], f"{p['initial']:.4g}", f"{p['fitted']:.4f}")
                        for p in data["fit"]]))
    print()
    print(format_table(("mode", "target [Hz]", "model [Hz]", "residual"),
                       [(m["mode"], f"{m['target_hz']:.0f}", f"{m['f_hz']:.1f}",
                         _pct(m["rel_residual"])) for m in data["modes"]]))
    verdict = "well posed" if result.well_posed else "NOT well posed"
    print(f"\nJacobian rank {result.rank} of {len(result.names)}, condition "
          f"{result.condition:.3g}, at bounds: {list(result.at_bounds) or 'none'}: {verdict}")
    return 0
