"""``chisel compare``: the rods of a solid beside its certified 3D solid."""

from __future__ import annotations

import argparse

from chisel.geometry import ChiselParams
from chisel.geometry.mesh import DEFAULT_H_MM
from chisel.studies.cli import options as opts
from chisel.studies.cli.commands import summary
from chisel.studies.compare import STUDY_RTOL, CompareOptions
from chisel.studies.comparison import AxialRow, Comparison, RodName
from chisel.studies.informed import InformedOptions
from chisel.studies.report.output import format_table, print_json


def register(sub: argparse._SubParsersAction, common: argparse.ArgumentParser) -> None:
    """Add ``compare``."""
    c = sub.add_parser("compare", parents=[common], help=summary("compare"))
    c.add_argument("--n-axial", type=int, default=None,
                   help=f"axial modes compared (default {CompareOptions().n_axial})")
    c.add_argument("--no-budget", action="store_true",
                   help="skip the error budget (3D runs on the simpler solids)")
    c.add_argument("--no-certify", action="store_true",
                   help="one graded level of --h-mm instead of the certified sequence (no "
                        f"error bar; by default every axial error bar is refined below --rtol, "
                        f"default {STUDY_RTOL:g})")
    c.add_argument("--h-mm", type=float, default=None,
                   help="--no-certify: size of the one graded level [mm] (default "
                        f"{DEFAULT_H_MM:g})")
    opts.add_solid_command_options(c, certify=True, damping=True)
    opts.add_informed_options(c, optional=True)
    c.set_defaults(func=run)


def _informed(args: argparse.Namespace) -> InformedOptions | None:
    return opts.optional_informed_options(args, InformedOptions())


def compare_options(args: argparse.Namespace, bound_gb: float) -> CompareOptions:
    """The :class:`CompareOptions` of the command line (``ValueError`` on bad input)."""

    n_axial = args.n_axial if args.n_axial is not None else CompareOptions().n_axial
    if args.no_certify:
        opts.refuse_certify_options(args, "they cannot be combined with --no-certify")
        h_mm = DEFAULT_H_MM if args.h_mm is None else args.h_mm
        return CompareOptions(n_axial=n_axial, h_mm=h_mm, budget=not args.no_budget,
                              damping=opts.damping_options(args), informed=_informed(args),
                              mesh_cache=opts.mesh_cache(args))
    if args.h_mm is not None:
        raise ValueError("--h-mm sizes the one level of --no-certify; the certified sequence "
                         "starts at --h0-mm")
    certify = opts.certify_options(args, rtol=args.rtol or STUDY_RTOL, n_axial=n_axial,
                              max_memory_gb=bound_gb)
    return CompareOptions(n_axial=n_axial, certify=certify, budget=not args.no_budget,
                          damping=opts.damping_options(args), informed=_informed(args),
                          mesh_cache=opts.mesh_cache(args))


def run(args: argparse.Namespace, params: ChiselParams) -> int:
    """Run the comparison and print it (``--json``: :meth:`Comparison.to_dict`)."""
    from chisel.studies.compare import compare
    from chisel.studies.memory import check_certified, check_source, memory_bound

    bound = memory_bound(args.max_memory_gb)
    options = compare_options(args, bound)
    source = opts.source_from(args, params)
    if options.h_mm is None:
        check_certified(source, h0_mm=options.certify.h0_mm, bound_gb=bound)
    else:
        check_source(source, h_mm=options.h_mm, order=2, bound_gb=bound)
    result = compare(source, options)
    if args.json:
        print_json(args, result.to_dict())
        return 0
    print(compare_text(result))
    return 0


def _pct(x: float | None, digits: int = 2) -> str:
    return "n/a" if x is None else f"{100 * x:+.{digits}f} %"


def _gap(row: AxialRow, rod: RodName) -> str:
    gap, error = row.gap(rod), row.gap_error(rod)
    if gap is None:
        return "n/a"
    return _pct(gap, 3) + ("" if error is None else f" ± {100 * error:.3f} %")


def compare_text(c: Comparison) -> str:
    """The human-readable form of ``chisel compare``."""
    rods = [r for r in RodName if c.rods[r] is not None]
    cert = c.certified
    f3 = [f"{a.f3d_hz:.1f}" + ("" if a.f3d_error_hz is None else f" ± {a.f3d_error_hz:.1f}")
          for a in c.axial]
    axial = format_table(
        ("mode", "3D [Hz]", *[f"{r} rod [Hz]" for r in rods], *[f"3D/{r} - 1" for r in rods],
         "MAC"),
        [(a.mode, f, *[f"{a.rods_hz[r]:.1f}" for r in rods], *[_gap(a, r) for r in rods],
          f"{a.mac:.4f}") for a, f in zip(c.axial, f3, strict=True)])
    how = ("one graded level, no error bar" if cert is None else
           f"certified, {len(cert.levels)} levels"
           + (f" on {cert.solved_on}" if cert.solved_on else "") + f", {cert.stop_reason}")
    parts = [f"{c.source.label}: rods vs 3D P{c.mesh.order} ({how}; finest {c.mesh.dofs} dofs)"
             f"\n{axial}"]
    worst = c.worst(RodName.INFORMED)
    if worst is not None:
        error = worst.gap_error(RodName.INFORMED)
        parts[0] += (f"\nthe informed rod is within {100 * abs(worst.gap(RodName.INFORMED)):.3f} "
                     f"% of 3D (mode {worst.mode}"
                     + ("" if error is None else f"; its 3D bar {100 * error:.3f} %") + ")")
    if cert is not None and not cert.converged:
        parts.append(f"--rtol {cert.rtol:g} not reached: {cert.stop_reason}")
    split = c.gap_split()
    if split is not None:
        parts.append(f"The {c.split_start} rod's gap to 3D, term by term (1 + gap = the "
                     "product of 1 + each)\n" + format_table(
                         ("term", *[f"mode {a.mode}" for a in c.axial], "what"),
                         [(t.name, *[_pct(x, 3) for x in t.rel], t.what) for t in split]))
    if c.informed is not None:
        parts.append(regions_text(c))
    if c.areas is not None:
        a = c.areas
        parts.append("Area assumptions (converged rod, each section sliced on the solid)\n"
                     + format_table(("sliced", "paper's assumption", "change of f1..fn",
                                     "share of the gap"),
                                    [(e.section, e.assumption,
                                      " ".join(_pct(x, 3) for x in e.rel_change),
                                      " ".join(f"{x:+.3f}" for x in e.share_of_gap or ()))
                                     for e in (*a.effects, a.together)])
                     + f"\ngrooves remove {100 * a.shank.real_mean_reduction:.1f} % of the upper "
                       f"shank (assumed {100 * a.shank.assumed_reduction:.0f} %)")
    if c.error_budget is not None:
        parts.append("Error budget (3D vs the exact rod of each solid)\n" + format_table(
            ("solid", "3D/1D - 1 (modes 1..n)", "increment over the simpler solid"),
            [(b.solid, " ".join(_pct(x) for x in b.rel_diff),
              " ".join(_pct(x) for x in b.increment)) for b in c.error_budget]))
    d = c.damping
    parts.append(f"Rayleigh damping, alpha = {d.law.coefficients.alpha:.6g} 1/s, beta = "
                 f"{d.law.coefficients.beta:.4g} s ({d.law.source})\n" + format_table(
                     ("mode", "xi sliced rod", "xi 3D", "f* 3D [Hz]"),
                     [(r.mode, f"{r.xi_1d:.4f}", f"{r.xi_3d:.4f}", f"{r.damped_f3d_hz:.0f}")
                      for r in d.rows]))
    if c.source.limits:
        parts.append("Not for this solid:\n" + "\n".join(
            f"- {x.capability}: {x.why}" for x in c.source.limits))
    return "\n\n".join(parts)


def regions_text(c: Comparison) -> str:
    """The informed rod's regions (static solves) and the cost of one design."""
    d = c.informed
    rows = [(x.region.name, f"{1e3 * x.region.z_lo:.1f}-{1e3 * x.region.z_hi:.1f}", x.method,
             f"{x.sliding.total:+.4f}", "" if x.clamped is None else f"{x.clamped.total:+.4f}",
             "solved now" if x.computed else "read")
            for x in d.regions]
    return (f"The informed rod's regions ({len(d.rod.lengths)} elements; one design with its "
            f"regions cached {1e3 * d.seconds_per_design:.1f} ms)\n"
            + format_table(("region", "z [mm]", "solve", "E·C sliding [1/m]",
                            "E·C clamped [1/m]", "cache"), rows))
