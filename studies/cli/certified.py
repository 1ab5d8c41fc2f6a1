"""``chisel modes --model 3d --rtol R [--cad FILE.step]``: axial frequencies refined until
their error bar is met, and the certified block of ``chisel compare``.

The study is :func:`chisel.studies.convergence.certified.certify_axial` (graded, curved,
deterministic gmsh
meshes; Richardson error bars with the observed order), on the parametric chisel or on a STEP
solid (:func:`chisel.studies.cad_input.cad_certified`). The command prints each level (h, DOFs,
time) and the certified frequencies; it exits 1 with the reason when the memory bound or the
level limit stopped it before the request was met.
"""

from __future__ import annotations

import argparse
import sys
from typing import Any

from chisel.geometry import ChiselParams
from chisel.studies.report.output import format_table, print_json


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The ``--rtol`` options of ``modes`` and ``compare`` (``--max-memory-gb`` is the shared
    option of :mod:`chisel.studies.memory`; unset, --rtol uses its fixed default, so the levels
    do not depend on the machine's free memory)."""
    from chisel.studies.convergence.certified import CertifyOptions

    d = CertifyOptions()
    parser.add_argument("--rtol", type=float, default=None,
                        help="3D: refine graded curved meshes until every axial frequency's "
                             "estimated relative error is below RTOL (e.g. 1e-4)")
    parser.add_argument("--max-levels", type=int, default=None,
                        help=f"--rtol: most mesh levels (default {d.max_levels})")
    parser.add_argument("--h0-mm", type=float, default=None,
                        help=f"--rtol: target size of the coarsest graded mesh (default "
                             f"{d.h0_mm:g} mm; each level divides it by sqrt(2))")


def _levels(args: argparse.Namespace) -> dict[str, Any]:
    """``--max-levels`` and ``--h0-mm`` as given (unset ones keep CertifyOptions' defaults)."""
    given = {"max_levels": args.max_levels, "h0_mm": args.h0_mm}
    return {k: v for k, v in given.items() if v is not None}


def _certify_options(args: argparse.Namespace, rtol: float) -> Any:
    """The :class:`CertifyOptions` of the command line at ``rtol`` (unset options keep their
    defaults)."""
    from chisel.studies.convergence.certified import CertifyOptions

    d = CertifyOptions()
    return CertifyOptions(rtol=rtol, n_axial=args.n_axial or d.n_axial,
                          max_memory_gb=args.max_memory_gb or d.max_memory_gb, **_levels(args))


def refuse_level_options(args: argparse.Namespace, why: str) -> None:
    """Raise ``ValueError`` if ``--max-levels`` or ``--h0-mm`` was given where nothing is
    certified (``why``), instead of ignoring it."""
    if _levels(args):
        raise ValueError(f"--h0-mm and --max-levels shape the certified refinement: {why}")


def options(args: argparse.Namespace) -> Any:
    """The :class:`CertifyOptions` of the command line (raises ``ValueError`` on bad input)."""

    if args.model != "3d":
        raise ValueError("--rtol needs --model 3d (the 1D rod is solved exactly per mesh)")
    if args.mesh is not None or args.h_mm is not None or args.order not in (None, 2):
        raise ValueError("--rtol builds its own graded P2 meshes: drop --mesh, --h-mm, --order")
    return _certify_options(args, args.rtol)


def certified_text(data: dict[str, Any]) -> str:
    """Levels and certified frequencies as text."""
    levels = format_table(
        ("level", "h [mm]", "DOFs", "mesh [s]", "solve [s]", "volume error", "axial [Hz]"),
        [(i + 1, f"{lv['h_mm']:.3g}", lv["dofs"], f"{lv['mesh_seconds']:.1f}",
          f"{lv['solve_seconds']:.1f}", f"{lv['volume_rel_error']:+.1e}",
          " ".join(f"{f:.1f}" for f in lv["axial_hz"])) for i, lv in enumerate(data["levels"])])
    modes = format_table(
        ("axial #", "f [Hz]", "error [Hz]", "rel. error", "order (h)", "asymptotic"),
        [(k + 1, f"{f:.2f}", f"{e:.2f}", f"{r:.1e}", f"{q:.2f}", "yes" if a else "no")
         for k, (f, e, r, q, a) in enumerate(zip(
             data["frequencies_hz"], data["errors_hz"], data["relative_errors"], data["orders"],
             data["asymptotic"], strict=True))])
    return (f"{levels}\n\n{modes}\n\n{data['stop_reason']}: rtol {data['rtol']:g}, "
            f"{len(data['levels'])} levels, {data['seconds']:.0f} s")


def run_certified(args: argparse.Namespace, params: ChiselParams, cad: Any = None) -> int:
    """Run the certified refinement (on the STEP solid ``cad`` if given, its first level's
    cutoff from its sliced rod); exit 1 if it stopped before ``--rtol`` was met."""
    from chisel.studies.convergence.certified import certify_axial

    opts = options(args)  # bad input fails before any work
    if cad is None:
        result = certify_axial(params, options=opts)
    else:
        from chisel.studies.cad_input import cad_certified, cad_rod_hz, check_certify_memory

        check_certify_memory(cad, opts)
        result = cad_certified(cad, params, f1d_hz=cad_rod_hz(cad, params, opts.n_axial),
                               options=opts).frequencies
    data = result.to_dict()
    if args.json:
        print_json(args, {"model": "3d", "certified": data}
                   | ({} if cad is None else {"cad": cad.to_dict()}))
    else:
        print(certified_text(data))
    if not result.converged:
        print(f"chisel modes: --rtol {args.rtol:g} not reached: {result.stop_reason}",
              file=sys.stderr)
        return 1
    return 0


def compare_options(args: argparse.Namespace) -> Any:
    """The :class:`CertifyOptions` of ``chisel compare``, or None when it does not certify.

    ``compare`` certifies by default (the built-in solid or a ``--cad`` one), at ``--rtol`` or
    else the study's request (:data:`chisel.studies.study.STUDY_RTOL`); not with
    ``--no-certify``, where an explicit ``--rtol`` is an error. Raises ``ValueError`` on bad
    input, before any work.
    """
    from chisel.studies.study import STUDY_RTOL

    explicit = args.rtol is not None
    if args.no_certify:
        if explicit:
            raise ValueError("--rtol asks for certified 3D frequencies: it cannot be combined "
                             "with --no-certify")
        refuse_level_options(args, "they cannot be combined with --no-certify")
        return None
    return _certify_options(args, args.rtol if explicit else STUDY_RTOL)


def certified_block(params: ChiselParams, axial: list[dict[str, Any]], options: Any) -> dict:
    """``certified`` of ``chisel compare --json``: the 3D values and both 1D–3D gaps ± ε.

    ``frequencies`` is :meth:`CertifiedFrequencies.to_dict`; ``gaps_paper_rod`` and
    ``gaps_converged_rod`` are :meth:`CertifiedGap.to_dict` rows against ``axial``'s
    ``f1d_hz`` and ``f1d_fine_hz``.
    """
    import numpy as np
    from chisel.studies.convergence.certified import certified_comparison

    return certified_comparison(
        params, f1d_paper_hz=np.array([r["f1d_hz"] for r in axial]),
        f1d_converged_hz=np.array([r["f1d_fine_hz"] for r in axial]), options=options).to_dict()


def certified_compare_text(block: dict[str, Any]) -> str:
    """The certified part of ``chisel compare`` as text (a STEP chisel's block has no paper
    rod: its gaps are to its own sliced rod)."""
    paper = block["gaps_paper_rod"]
    head = ("mode", "3D [Hz]", *(() if paper is None else ("3D/paper - 1",)),
            *(("3D/sliced rod - 1", "sign resolved") if paper is None else
              ("3D/fine - 1", "sign resolved (fine)")))
    rows = [(g["mode"], f"{g['f3d_hz']:.1f} ± {g['f3d_error_hz']:.1f}",
             *(() if p is None else (_gap(p),)), _gap(g), "yes" if g["sign_resolved"] else "NO")
            for g, p in zip(block["gaps_converged_rod"],
                            paper or [None] * len(block["gaps_converged_rod"]), strict=True)]
    f = block["frequencies"]
    return (f"Certified 3D (graded curved P2, {len(f['levels'])} levels, "
            f"{f['stop_reason']})\n" + format_table(head, rows))


def _gap(g: dict[str, Any]) -> str:
    return f"{100 * g['gap']:+.3f} ± {100 * g['gap_error']:.3f} %"
