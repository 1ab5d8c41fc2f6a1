"""``chisel simulate --model 1d|3d``: the gauge strain after an impact (CSV + PNG, ``--json``).

``--impulse-ns`` (a misnomer: the value is N·s, not ns) is a deprecated spelling of
``--impulse-n-s``: accepted, with a message on stderr.
"""

from __future__ import annotations

import argparse
import sys
from dataclasses import replace
from pathlib import Path
from typing import Any

from chisel.fem1d import PAPER_ELEMENTS
from chisel.geometry import ChiselParams
from chisel.geometry.source import Capability, SolidSource
from chisel.studies.cli import options as opts
from chisel.studies.cli.commands import summary
from chisel.studies.measurement import Simulate3DOptions
from chisel.studies.memory import memory_bound
from chisel.studies.report.output import (
    atomic_path,
    check_writable,
    print_json,
    save_figure,
    write_csv,
)

_D = Simulate3DOptions()


class _DeprecatedImpulse(argparse.Action):
    """``--impulse-ns``: store into ``impulse_n_s`` and warn on stderr."""

    def __call__(self, parser, namespace, values, option_string=None) -> None:
        print("chisel simulate: --impulse-ns is deprecated (the unit is N s, not ns); "
              "use --impulse-n-s", file=sys.stderr)
        namespace.impulse_n_s = values


def register(sub: argparse._SubParsersAction, common: argparse.ArgumentParser) -> None:
    """Add ``simulate``."""
    s = sub.add_parser("simulate", parents=[common], help=summary("simulate"))
    s.add_argument("--model", choices=("1d", "3d"), default="1d",
                   help="1d: the paper's rod (default); 3d: the solid's modes, a blow, a foil")
    opts.add_damping_options(s)
    s.add_argument("--duration-ms", type=float, default=_D.duration * 1e3,
                   help=f"record length [ms] (default {_D.duration * 1e3:g})")
    s.add_argument("--sample-rate-hz", type=float, default=_D.sample_rate,
                   help=f"sample rate [Hz] (default {_D.sample_rate:g})")
    s.add_argument("--impulse-n-s", type=float, default=_D.impulse, metavar="J",
                   help="impulse of the blow [N s]")
    s.add_argument("--impulse-ns", type=float, action=_DeprecatedImpulse,
                   help=argparse.SUPPRESS)
    s.add_argument("--csv", type=Path, default=Path("out/strain.csv"),
                   help="the record: time [s], strain [m/m] (default out/strain.csv)")
    s.add_argument("--plot", type=Path, default=Path("out/strain.png"),
                   help="its plot (default out/strain.png)")
    s.add_argument("--uff", type=Path, default=None, metavar="FILE.uff",
                   help="also write the strain as UFF dataset 58")
    s.add_argument("--elements", type=int, nargs=4, default=None, metavar="N",
                   help="1D: the paper rod's elements per section, top to bottom (default: the "
                        f"paper's {' '.join(map(str, PAPER_ELEMENTS))}; a STEP solid: its sliced "
                        "rod)")
    g = s.add_argument_group("3D (--model 3d)")
    g.add_argument("--h-mm", type=float, default=_D.h_mm,
                   help=f"size of the graded curved P2 level [mm] (default {_D.h_mm:g})")
    g.add_argument("--cutoff-hz", type=float, default=_D.cutoff_hz,
                   help="every 3D mode below this is kept; 2x is solved for the check")
    g.add_argument("--pulse-us", type=float, default=None,
                   help="half-sine duration [us] (default 0.8 / cutoff)")
    g.add_argument("--eccentric-mm", type=float, default=_D.eccentric_mm,
                   help="striker offset from the axis, toward the gauge's flat [mm]")
    g.add_argument("--tilt-deg", type=float, default=_D.tilt_deg,
                   help="striker tilt from the axis, toward the gauge's flat [deg]")
    g.add_argument("--gauge-mm", type=float, nargs=2, default=list(_D.gauge_mm),
                   metavar=("L", "W"), help="foil grid length and width [mm]")
    g.add_argument("--bridge", choices=("quarter", "half"), default=str(_D.bridge),
                   help="quarter: one gauge; half: two on opposite flats (cancels bending)")
    g.add_argument("--no-cutoff-check", action="store_true",
                   help="skip the solve up to 2 x cutoff")
    opts.add_solid_command_options(s)
    s.set_defaults(func=run_simulate)


def _write(args: argparse.Namespace, responses: list, labels: list[str], title: str) -> None:
    """The first response to the CSV (and UFF); every response, one panel each, to the PNG."""
    from chisel.studies.report.plots import strain_figure

    first = responses[0]
    write_csv(args.csv, ("time [s]", "strain [m/m]"),
              [(f"{t:.9e}", f"{e:.9e}") for t, e in zip(first.time, first.strain, strict=True)])
    if args.uff is not None:
        from chisel.damping.uff import write_record_58

        with atomic_path(args.uff) as tmp:
            write_record_58(tmp, first.strain, sample_rate=args.sample_rate_hz,
                            start_time=float(first.time[0]),
                            description=f"gauge strain, {labels[0]}")
    save_figure(strain_figure(responses, labels, title=title), args.plot, dpi=120)


def _run_1d(args: argparse.Namespace, source: SolidSource) -> dict[str, Any]:
    from chisel.fem1d import gauge_strain_response, rod_modes
    from chisel.fem1d.rods import source_sliced_rod, variant_rod
    from chisel.studies.damping_law import resolve_damping

    if not args.impulse_n_s > 0:
        raise ValueError(f"--impulse-n-s must be > 0 N s, got {args.impulse_n_s}")
    if source.supports(Capability.NOMINAL_AREAS):
        rod, name = variant_rod(source.params, source.kind,
                                tuple(args.elements or PAPER_ELEMENTS)), "paper rod"
    elif args.elements is not None:
        raise ValueError("--elements sets the paper rod; this solid has none "
                         f"({source.label}: its rod is the sliced one)")
    else:
        rod, name = source_sliced_rod(source), "sliced rod"
    options = opts.damping_options(args)
    law = resolve_damping(options, lambda: tuple(rod_modes(rod, 2).omega))
    r = gauge_strain_response(rod, law.coefficients, duration=args.duration_ms * 1e-3,
                              sample_rate=args.sample_rate_hz, impulse=args.impulse_n_s,
                              max_memory_gb=memory_bound(args.max_memory_gb))
    c = law.coefficients
    _write(args, [r], [f"1D {name}: alpha = {c.alpha:.5g} 1/s, beta = {c.beta:.4g} s"],
           "Gauge strain after an impact")
    return {"model": "1d", "rod": name, "damping": law.to_dict(),
            "impulse_n_s": args.impulse_n_s, "samples": len(r.time)}


def _options_3d(args: argparse.Namespace) -> Simulate3DOptions:
    return Simulate3DOptions(
        h_mm=args.h_mm, cutoff_hz=args.cutoff_hz, cache_dir=opts.mesh_cache(args),
        check_cutoff=not args.no_cutoff_check, duration=args.duration_ms * 1e-3,
        sample_rate=args.sample_rate_hz, impulse=args.impulse_n_s,
        pulse=None if args.pulse_us is None else args.pulse_us * 1e-6,
        eccentric_mm=args.eccentric_mm, tilt_deg=args.tilt_deg,
        gauge_mm=tuple(args.gauge_mm), bridge=args.bridge)


def _run_3d(args: argparse.Namespace, source: SolidSource) -> dict[str, Any]:
    from chisel.fem1d import StrainResponse
    from chisel.studies.measurement import simulate_3d
    from chisel.studies.memory import check_source

    if args.elements is not None:
        raise ValueError("--elements sets the 1D rod: it needs --model 1d")
    bound = memory_bound(args.max_memory_gb)
    options = replace(_options_3d(args), max_memory_gb=bound)
    damping = opts.damping_options(args)
    options.check_against(source)
    check_source(source, h_mm=options.h_mm, order=2, bound_gb=bound)
    m = simulate_3d(source, options, damping)
    c, J = m.damping.coefficients, m.impact.impulse
    law = f"alpha = {c.alpha:.5g} 1/s, beta = {c.beta:.4g} s"
    _write(args, [StrainResponse(m.time, m.strain, J, c),
                  StrainResponse(m.time, m.strain_1d, J, c)],
           [f"3D {source.label}, {options.bridge} bridge, {law}",
            "1D sliced rod, the same half-sine pulse and damping"],
           "Gauge strain after an impact")
    return m.to_dict() | {"source": source.describe().to_dict()}


def run_simulate(args: argparse.Namespace, params: ChiselParams) -> int:
    """Simulate the gauge strain; write CSV (time [s], strain [m/m]) and a PNG plot."""
    check_writable(args.csv, option="--csv")
    check_writable(args.plot, option="--plot")
    if args.uff is not None:
        if args.uff.suffix.lower() not in (".uff", ".unv"):
            raise ValueError(f"--uff {args.uff}: the file name must end in .uff or .unv")
        check_writable(args.uff, option="--uff")
    source = opts.source_from(args, params)
    data = (_run_3d if args.model == "3d" else _run_1d)(args, source)
    data.update(csv=str(args.csv), plot=str(args.plot),
                uff=None if args.uff is None else str(args.uff))
    if args.json:
        print_json(args, data)
        return 0
    d = data["damping"]
    text = (f"{d['law']} damping ({d['source']}): alpha = {d['alpha_per_s']:.5g} 1/s, "
            f"beta = {d['beta_s']:.4g} s")
    if args.model == "3d":
        check = data["cutoff_check"]["rms_change"]
        text += (f"\n{len(data['modes'])} modes below {data['cutoff_hz']:.0f} Hz; "
                 f"peak strain {data['peak_strain']:.4g} (1D rod: {data['peak_strain_1d']:.4g})"
                 + ("" if check is None else
                    f"; doubling the cutoff changes the record by {100 * check:.2f} % RMS"))
    print(f"{text}\nwrote {args.csv} and {args.plot}")
    return 0
