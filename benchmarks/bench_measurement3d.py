"""The measurement simulated in 3D: speed, the cutoff's convergence, and the paper's procedure.

1. Speed: a 20 ms gauge record at 1 MHz from the solved modes (the modal sum only), against
   the issue's 5 s target, side by side with the 1D rod's record of the same length.
2. Cutoff convergence: the RMS change of the quarter-bridge record when the cutoff doubles,
   pulse held fixed (0.8 / the smallest cutoff).
3. The paper's procedure on a 3D measurement: the default chisel, the paper's α, β (eq. 5.4),
   a quarter bridge, centred and 1 mm eccentric. The record is sampled as the paper's DAQ did
   (250 kS/s, 16 bit, 2 ms pre-trigger, seeded noise at 60 dB below the peak) and fed to
   :func:`chisel.damping.identify.identify`; per mode, the recovered ξ is compared with the
   input ξ_i = α/(2ω_i) + βω_i/2 of the nearest 3D axial mode, and the recovered α, β with the
   paper's. Then the paper's own reading, a1/a7 (eq. 5.3), is applied to the same record.

Run: ``.venv/bin/python benchmarks/bench_measurement3d.py [--h-mm 6] [--cutoff-hz 60000]``
(gmsh mesh, cached; a few minutes, most of it the eigen solution up to 2 × cutoff).
"""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # a shared 2-core machine: see bench_identify

import argparse
import itertools
import tempfile
import time
from dataclasses import replace

import numpy as np
from chisel.damping import xi_from_log_decrement
from chisel.damping.decay import extrema
from chisel.damping.identify import IdentifyOptions, identify
from chisel.damping.records import RawRecord, prepare
from chisel.fem3d.gauge import bridge_vector
from chisel.fem3d.response import modal_response, relative_change, sample_times
from chisel.geometry import ChiselParams
from chisel.geometry.source import parametric_source
from chisel.studies.damping_law import DampingLawOptions, paper_law
from chisel.studies.measurement import Simulate3DOptions, measure, solve_solid

TARGET_S = 5.0  #: the issue's bound for a 20 ms record at 1 MHz after the modal solve
DAQ_HZ, DAQ_BITS, PRETRIGGER_S, SNR_DB = 250e3, 16, 2e-3, 60.0  #: the paper's NI USB-6211


def table(header, rows) -> str:
    """Plain fixed-width table."""
    cells = [list(map(str, header))] + [[str(c) for c in r] for r in rows]
    width = [max(len(r[i]) for r in cells) for i in range(len(header))]
    return "\n".join("  ".join(c.rjust(w) for c, w in zip(r, width, strict=True)) for r in cells)


def speed(p, solid, options) -> None:
    """Time the 20 ms / 1 MHz record: the 3D modal sum alone, the whole ``measure``, the 1D."""
    from chisel.fem1d import chisel_rod, gauge_strain_response

    o = replace(options, duration=20e-3, sample_rate=1e6, check_cutoff=False)
    law = paper_law().coefficients
    row = bridge_vector(solid.assembly.basis, o.gauge(p), "quarter")
    start = time.perf_counter()
    r = modal_response(solid.modes, law, o.impact(), cutoff_hz=o.cutoff_hz)
    y = r.output(row, sample_times(o.duration, o.sample_rate))
    modal_s = time.perf_counter() - start
    start = time.perf_counter()
    measure(parametric_source(p), solid, o, DampingLawOptions())
    whole_s = time.perf_counter() - start
    start = time.perf_counter()
    gauge_strain_response(chisel_rod(p), law, duration=20e-3)
    rod_s = time.perf_counter() - start
    n = int((solid.modes.frequencies_hz < o.cutoff_hz).sum())
    print(f"speed, 20 ms at 1 MHz ({len(y)} samples), {n} 3D modes: modal sum {modal_s:.2f} s "
          f"= {modal_s / TARGET_S:.2f} of the {TARGET_S} s target; with the gauge, the 1D rod "
          f"beside and the JSON rows {whole_s:.2f} s; the 1D rod alone (15 elements) "
          f"{rod_s:.3f} s (3D/1D {modal_s / rod_s:.1f})")


def convergence(p, solid, options) -> None:
    """Quarter-bridge record change when the cutoff doubles, the pulse held fixed."""
    law = paper_law().coefficients
    impact = options.impact()
    row = bridge_vector(solid.assembly.basis, options.gauge(p), "quarter")
    r = modal_response(solid.modes, law, impact, cutoff_hz=solid.top_hz)
    t = sample_times(options.duration, options.sample_rate)
    cutoffs = [options.cutoff_hz / 2 * 2**k for k in range(3)]
    records = {c: r.output(row, t, below_hz=c) for c in cutoffs if c <= solid.top_hz}
    f = solid.modes.frequencies_hz
    rows = [(f"{a:.0f}", f"{b:.0f}", int((f < a).sum()), int((f < b).sum()),
             f"{100 * relative_change(records[a], records[b]):.2f} %")
            for a, b in itertools.pairwise(cutoffs) if b in records]
    print(f"\ncutoff convergence (pulse {impact.duration * 1e6:.1f} us half-sine, "
          f"{options.duration * 1e3:.0f} ms record, RMS change of the quarter bridge)")
    print(table(("cutoff [Hz]", "doubled [Hz]", "modes", "modes doubled", "change"), rows))


def daq_record(time_s, strain, seed: int):
    """The record as the paper's DAQ saw it: resampled, pre-trigger, noise, 16-bit ADC."""
    t = np.arange(int(time_s[-1] * DAQ_HZ) + 1) / DAQ_HZ
    y = np.interp(t, time_s, strain)
    peak = np.abs(y).max()
    rng = np.random.default_rng(seed)
    pre = np.zeros(int(PRETRIGGER_S * DAQ_HZ))
    x = np.concatenate([pre, y]) + rng.normal(0, peak * 10 ** (-SNR_DB / 20), len(pre) + len(y))
    lsb = 2 * 1.25 * peak / 2**DAQ_BITS
    return RawRecord(source=f"3d-seed{seed}", samples=np.round(x / lsb) * lsb,
                     sample_rate=DAQ_HZ)


def _pct(ours: float, truth: float) -> str:
    return f"{100 * (ours / truth - 1):+.1f} %"


def procedure(p, solid, options, *, eccentric_mm: float, bridge: str, rod: bool = False,
              ) -> None:
    """Identify one simulated record (3D bridge, or the 1D rod's beside it); compare."""
    o = replace(options, eccentric_mm=eccentric_mm, bridge=bridge, duration=20e-3,
                check_cutoff=False)
    m = measure(parametric_source(p), solid, o, DampingLawOptions())
    record = prepare(daq_record(m.time, m.strain_1d if rod else m.strain, seed=1))
    result = identify(  # the paper identified two modes (eq. 5.4 uses ω1*, ω2*)
        record, IdentifyOptions(n_modes=2, f_max_hz=options.cutoff_hz))
    axial = [c for c in m.modes if c.kind == "axial"]
    rows = []
    for i, est in enumerate(result.modes):
        near = min(m.modes, key=lambda c: abs(c.frequency_hz - est.fn_hz))
        rows.append((i + 1, f"{est.fn_hz:.0f}", f"{near.frequency_hz:.0f} {near.kind}",
                     f"{est.xi:.5f}", f"{near.xi:.5f}", _pct(est.xi, near.xi)))
    what = "the 1D rod's record (same pulse, same alpha, beta)" if rod else (
        f"3D {bridge} bridge, eccentricity {eccentric_mm} mm")
    print(f"\nthe paper's procedure on {what}")
    print(table(("mode", "fn found [Hz]", "nearest 3D mode [Hz]", "xi found",
                 "xi input (that mode)", "xi error"), rows))
    every = identify(record, IdentifyOptions(n_modes=None, f_max_hz=options.cutoff_hz))
    picked = [min(every.modes, key=lambda e, a=a: abs(e.fn_hz - a.frequency_hz)) for a in axial[:2]]
    print("the two found modes nearest the 3D axial modes 1, 2 (a model-guided pick): "
          + "; ".join(f"{e.fn_hz:.0f} Hz xi = {e.xi:.5f} ({_pct(e.xi, a.xi)})"
                      for e, a in zip(picked, axial, strict=False)))
    paper = paper_law().coefficients
    if result.rayleigh is not None:
        c, eq = result.rayleigh.coefficients, result.rayleigh.paper
        print(f"Rayleigh least squares: alpha = {c.alpha:.1f} ({_pct(c.alpha, paper.alpha)}), "
              f"beta = {c.beta:.3g} ({_pct(c.beta, paper.beta)}); eq. 1.2 from modes 1, 2: "
              f"alpha = {eq.alpha:.1f} ({_pct(eq.alpha, paper.alpha)}), beta = {eq.beta:.3g} "
              f"({_pct(eq.beta, paper.beta)}); paper: {paper.alpha}, {paper.beta:.3g}")
    xi1 = axial[0].xi
    for name, y in (("raw record", record.signal),
                    ("record low-passed at 1.5 f1",
                     low_pass(record.signal, 1.5 * axial[0].frequency_hz))):
        try:
            a17 = a1_a7(y)
            text = f"xi = {a17:.4f} vs mode 1's input {xi1:.4f} ({_pct(a17, xi1)})"
        except ValueError as err:
            text = f"fails: {err}"
        print(f"a1/a7 reading (eq. 5.3) on the {name}: {text}")


def low_pass(y, f_hz: float):
    """Zero-phase 4th-order Butterworth low-pass at ``f_hz`` (what a scope's filter shows)."""
    from scipy.signal import butter, sosfiltfilt

    return sosfiltfilt(butter(4, f_hz, fs=DAQ_HZ, output="sos"), y)


def a1_a7(y) -> float:
    """ξ from a1/a7 (eq. 5.3, k = 3) of the alternating extrema, a1 the largest one."""
    _, amp = extrema(y)
    start = int(np.argmax(amp)) if amp.size else 0
    if amp.size < start + 7:
        raise ValueError(f"only {amp.size - start} extrema from the largest one")
    return xi_from_log_decrement(amp[start] / amp[start + 6], 3)


def main() -> None:
    """Run the three parts on the default chisel."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--h-mm", type=float, default=6.0)
    parser.add_argument("--cutoff-hz", type=float, default=60e3)
    args = parser.parse_args()
    p = ChiselParams()
    options = Simulate3DOptions(h_mm=args.h_mm, cutoff_hz=args.cutoff_hz,
                                cache_dir=tempfile.gettempdir() + "/chisel-bench-cache")
    start = time.perf_counter()
    solid = solve_solid(parametric_source(p), options)  # every mode up to 2 x cutoff
    print(f"chisel, gmsh h = {args.h_mm} mm, P2: {solid.assembly.n_dofs} dofs, "
          f"{int((solid.modes.frequencies_hz < solid.top_hz).sum())} modes below "
          f"{solid.top_hz:.0f} Hz solved in {time.perf_counter() - start:.1f} s")
    speed(p, solid, options)
    convergence(p, solid, options)
    procedure(p, solid, options, eccentric_mm=0.0, bridge="quarter", rod=True)
    for e, bridge in ((0.0, "quarter"), (1.0, "quarter"), (1.0, "half")):
        procedure(p, solid, options, eccentric_mm=e, bridge=bridge)


if __name__ == "__main__":
    main()
