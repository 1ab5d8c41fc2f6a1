"""``chisel paper`` and ``chisel calibrate``: the paper's 1D workflow."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import TYPE_CHECKING

from chisel.fem1d import PAPER_ELEMENTS
from chisel.geometry import ChiselParams
from chisel.geometry.solids import CHISEL_KINDS, DEFAULT_KIND
from chisel.geometry.source import parametric_source
from chisel.studies.calibrate import (
    DEFAULT_FIT,
    TABLE1_HZ,
    CalibrationOptions,
    CalibrationResult,
    CalibrationRod,
    Verification3D,
    calibrate,
)
from chisel.studies.cli import options as opts
from chisel.studies.cli.commands import summary
from chisel.studies.paper import PAPER, reproduce_paper
from chisel.studies.report.output import (
    check_writable,
    format_table,
    print_json,
    save_figure,
)

if TYPE_CHECKING:
    from chisel.studies.convergence.certified import CertifyOptions


def _elements(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--elements", type=int, nargs=4, default=None, metavar="N",
                        help="--rod paper: elements per section, top to bottom (default "
                             f"{' '.join(map(str, PAPER_ELEMENTS))})")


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
                        "Table 1, its 15-element rod's)")
    c.add_argument("--rod", choices=[str(r) for r in CalibrationRod], default=None,
                   help="the rod fitted: paper (its 15 elements, nominal areas; the default), "
                        "converged (1 mm elements, nominal areas), informed (the solid "
                        "--kind's sliced areas, lateral inertia and regions' compliances)")
    c.add_argument("--kind", choices=list(CHISEL_KINDS), default=None,
                   help=f"--rod informed and --verify-3d: the solid (default {DEFAULT_KIND})")
    c.add_argument("--verify-3d", action="store_true",
                   help="certify the fitted chisel in 3D and print each target, the fitted "
                        "rod's value and the certified 3D value with its bar")
    _elements(c)
    opts.add_certify_options(c)
    opts.add_memory_option(c)
    opts.add_mesh_cache_option(c)
    opts.add_informed_options(c)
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


def calibration_options(args: argparse.Namespace) -> CalibrationOptions:
    """The :class:`CalibrationOptions` of the command line (``ValueError`` on bad input)."""
    rod = CalibrationRod(args.rod or CalibrationRod.PAPER)
    if args.elements is not None and rod is not CalibrationRod.PAPER:
        raise ValueError(f"--elements sizes the paper's rod: it cannot be combined with "
                         f"--rod {rod}")
    if args.kind is not None and rod is not CalibrationRod.INFORMED and not args.verify_3d:
        raise ValueError("--kind picks the solid of --rod informed and of --verify-3d")
    if args.region_h_mm is not None and rod is not CalibrationRod.INFORMED:
        raise ValueError("--region-h-mm sizes the informed rod's regions: it needs "
                         "--rod informed")
    if not args.verify_3d:
        opts.refuse_certify_options(args, "they need --verify-3d")
    return CalibrationOptions(rod=rod, kind=args.kind or DEFAULT_KIND,
                              elements_per_section=tuple(args.elements or PAPER_ELEMENTS),
                              informed=opts.informed_options(args))


def run_calibrate(args: argparse.Namespace, params: ChiselParams) -> int:
    """Fit and report residuals and the Jacobian's rank and condition; ``--verify-3d``: the
    fitted chisel certified in 3D."""
    options = calibration_options(args)
    certify = _verify_options(args, params, options) if args.verify_3d else None
    result = calibrate(parametric_source(params, options.kind).params,
                       targets_hz=args.targets_hz, fit=args.fit, options=options,
                       cache_dir=opts.mesh_cache(args))
    verified = None
    if certify is not None:
        from chisel.studies.calibrate import verify_3d

        verified = verify_3d(result, certify=certify, cache_dir=opts.mesh_cache(args))
    data = result.to_dict() | {"verify_3d": None if verified is None else verified.to_dict()}
    if args.json:
        print_json(args, data)
        return 0
    print(calibration_text(result))
    if verified is not None:
        print("\n" + verification_text(verified))
    return 0


def _verify_options(args: argparse.Namespace, params: ChiselParams,
                    options: CalibrationOptions) -> CertifyOptions:
    """The certified sequence of ``--verify-3d``, its memory checked on the starting chisel
    (before the fit; the fitted one differs by a few mm)."""
    from chisel.studies.compare import STUDY_RTOL
    from chisel.studies.memory import check_certified, memory_bound

    bound = memory_bound(args.max_memory_gb)
    certify = opts.certify_options(args, rtol=args.rtol or STUDY_RTOL,
                                   n_axial=len(args.targets_hz), max_memory_gb=bound)
    check_certified(parametric_source(params, options.kind), h0_mm=certify.h0_mm,
                    bound_gb=bound)
    return certify


def calibration_text(result: CalibrationResult) -> str:
    """The fit as text: the parameters, each target against the fitted rod, the verdict."""
    data = result.to_dict()
    lines = [format_table(("parameter", "initial", "fitted"),
                          [(p["name"], f"{p['initial']:.4g}", f"{p['fitted']:.4f}")
                           for p in data["fit"]]), "",
             format_table(("mode", "target [Hz]", f"{result.rod} rod [Hz]", "residual"),
                          [(m["mode"], f"{m['target_hz']:.0f}", f"{m['f_hz']:.1f}",
                            _pct(m["rel_residual"])) for m in data["modes"]])]
    if result.steps:
        lines.append(f"\ninformed rod of the {result.kind} solid, fitted by defect correction: "
                     f"{len(result.steps)} informed rods solved, "
                     + ("fixed point reached" if result.converged else "NOT converged"))
    verdict = "well posed" if result.well_posed else "NOT well posed"
    lines.append(f"\nJacobian rank {result.rank} of {len(result.names)}, condition "
                 f"{result.condition:.3g}, at bounds: {list(result.at_bounds) or 'none'}: "
                 f"{verdict}")
    return "\n".join(lines)


def verification_text(v: Verification3D) -> str:
    """``--verify-3d`` as text: target, the fitted rod, certified 3D ± bar, the gaps."""
    c = v.certified
    rows = [(k + 1, f"{t:.0f}", f"{f:.1f}", f"{g:.1f} ± {e:.1f}", _pct(g / f - 1),
             _pct(g / t - 1))
            for k, (t, f, g, e) in enumerate(zip(v.targets_hz, v.rod_hz, v.f3d_hz,
                                                 v.f3d_error_hz, strict=True))]
    return (f"The fitted {v.kind} chisel certified in 3D ({len(c.levels)} levels, "
            f"{c.stop_reason}, rtol {c.rtol:g}, {c.seconds:.0f} s)\n"
            + format_table(("mode", "target [Hz]", f"{v.rod} rod [Hz]", "3D [Hz]",
                            "3D / rod - 1", "3D / target - 1"), rows))
