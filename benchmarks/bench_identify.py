"""Damping identification on records nobody tuned it to, against a peer.

Records come from ``benchmarks/labrecords.py`` (its own bridge, amplifier, ADC, noise model and
pulse-shaped impacts; no code shared with ``chisel.damping.synthetic``), written to files as a
lab would (CSV with units in the header, semicolon/decimal-comma CSV, two-channel TDMS) and
read back by ``chisel.damping.records.load_record``. Two estimators run on each:

* **ours**: ``chisel.damping.identify.identify`` with default options (no ``--modes``: every
  stable mode it can resolve);
* **LSCF** (sdypy-EMA's least-squares complex-frequency estimator) on the record's spectrum
  taken as a pseudo-FRF (the FFT from the impact's end on, 500 Hz to 0.98 × Nyquist, orders up
  to ``LSCF_ORDER``), its poles picked automatically: poles that sdypy marks stable in f and ξ,
  clustered within 1 % in f, kept if a cluster holds ``LSCF_MIN_STABLE`` orders; f and ξ are
  the cluster's medians. LSCF gives no uncertainty.

Scoring: a true mode is *found* if an identified mode lies within max(1 %, 0.5 ξ) of its damped
frequency (the nearest one; each identified mode matches one true mode); other identified
modes are *spurious*. |Δξ| is relative, |ξ̂ − ξ|/ξ, pooled over found modes. Coverage: the
fraction of found modes with |ξ̂ − ξ| ≤ 2 ξ_std (the Monte-Carlo check of ξ_std over cases and
seeds), and the count beyond 5 ξ_std. "0.674 sigma" is 0.674 × the median ξ_std/ξ reported: the
median |error| a Gaussian estimator at that standard deviation has, i.e. what the records' noise
allows (the fit's ξ_std is the Cramér–Rao bound, checked by the coverage). Times are wall
seconds per record (one thread).

Yardstick: the Cramér–Rao bound of ξ of every true mode (:func:`crlb_xi`) on the samples the
fit uses, with the recipe's own noise covariance; printed per stratum (SNR, record length, close
pair, weak, heavy, clipped, strongest mode) and per case beside our |Δξ|/ξ: the quantiles an
efficient unbiased estimator would reach (mixtures of the per-mode Gaussians), rms Δξ/CRLB
(1 if efficient) and ξ_std/CRLB (1 if ξ_std is the bound).

Speed: 20 ms and 1 s records (250 kS/s) of the heavy case and of a light one whose modes ring
for the whole second, identified in-process, the median of five runs (the machine is shared).

Run: ``.venv/bin/python benchmarks/bench_identify.py [--seeds N] [--only NAME]`` (sdypy-ema from
the ``dev`` extras; ``--only``: the cases whose name contains NAME).
"""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import argparse
import contextlib
import io
import math
import tempfile
import time
import warnings
from dataclasses import replace
from pathlib import Path

import numpy as np
import scipy.linalg
from chisel.damping.identify import IdentifyOptions, fit_window, identify
from chisel.damping.records import Record, load_record
from chisel.damping.timefit import nuisance_columns
from chisel.studies.report.output import format_table
from labrecords import (  # the script's own folder
    FS,
    LabCase,
    LabMode,
    cases,
    file_name,
    simulate,
    truth,
    write,
)
from scipy.special import erf

LSCF_ORDER = 40  #: highest LSCF polynomial order
LSCF_MIN_STABLE = 6  #: stable orders an LSCF pole cluster needs
TARGETS = {"median": 0.002, "p90": 0.02, "coverage": 0.90}


def crlb_xi(case: LabCase, seed: int, rec: Record, win: slice) -> np.ndarray:
    """Cramér–Rao σ of ξ of each true mode of ``case`` from the samples the fit uses.

    Model: the noise-free record (:func:`labrecords.truth`: the pulse-shaped impact through
    the amplifier filter) on the fit's kept samples, Σ_k e^{−σ_k t}(a_k cos ω_k t + b_k sin
    ω_k t) with the true σ_k, ω_k and (a_k, b_k) fitted to it, plus the offset and hum
    columns the estimator carries (nuisance). Noise: the recipe's autocovariance (filtered,
    decimated, quantised), a banded Toeplitz C restricted to the kept samples (clipped ones
    dropped). F = Jᵀ C⁻¹ J over all (σ, ω, a, b, nuisance); σ_ξ by the delta method.
    """
    tr = truth(case, seed)
    idx = np.arange(win.start, win.stop)[rec.keep[win]]
    adc = rec.pretrigger_samples + idx
    t, y0 = tr.time[adc], tr.strain[adc]
    wn = np.array([2 * math.pi * m.fn_hz for m in case.modes])
    xi = np.array([m.xi for m in case.modes])
    sigma, omega = xi * wn, wn * np.sqrt(1 - xi**2)
    env = np.exp(-np.outer(t, sigma))
    ec, es = env * np.cos(np.outer(t, omega)), env * np.sin(np.outer(t, omega))
    a, b = np.split(np.linalg.lstsq(np.hstack([ec, es]), y0, rcond=None)[0], 2)
    jac = np.hstack([-t[:, None] * (a * ec + b * es), t[:, None] * (b * ec - a * es), ec, es,
                     nuisance_columns(t, IdentifyOptions().hum_hz)])
    acov = tr.noise_acov
    band = np.zeros((len(acov), len(t)))
    band[-1] = acov[0]
    for m in range(1, len(acov)):  # a kept pair's covariance is that of its true lag
        lag = adc[m:] - adc[:-m]
        band[-1 - m, m:] = np.where(lag < len(acov), acov[np.minimum(lag, len(acov) - 1)], 0.0)
    scale = 1.0 / np.linalg.norm(jac, axis=0)
    fisher = (jac * scale).T @ scipy.linalg.solveh_banded(band, jac * scale)
    cov = scale[:, None] * np.linalg.inv(fisher) * scale
    out = []
    for k in range(len(wn)):
        g = np.zeros(len(scale))
        g[k], g[len(wn) + k] = omega[k] ** 2 / wn[k] ** 3, -sigma[k] * omega[k] / wn[k] ** 3
        out.append(math.sqrt(g @ cov @ g))
    return np.array(out)


def lscf(signal: np.ndarray, fs: float) -> list[tuple[float, float]]:
    """(f* [Hz], ξ) of the modes sdypy-EMA's LSCF finds on the spectrum of ``signal``."""
    from sdypy import EMA
    from sdypy.EMA import stabilization

    spec = np.fft.rfft(signal)
    freq = np.fft.rfftfreq(len(signal), 1 / fs)
    with warnings.catch_warnings(), contextlib.redirect_stderr(io.StringIO()):  # its tqdm bars
        warnings.simplefilter("ignore")
        model = EMA.Model(frf=spec[None, :], freq=freq, lower=500.0, upper=0.98 * fs / 2,
                          pol_order_high=LSCF_ORDER, frf_form="receptance")
        model.get_poles(method="lscf", show_progress=False)
        fn, xi, tf, tx = stabilization._stabilization(model.all_poles, LSCF_ORDER,
                                                      err_fn=0.01, err_xi=0.05)
    ok = (tf > 0) & (tx > 0) & (xi > 0) & (fn > 500.0)
    pts = sorted(zip(fn[ok], xi[ok], strict=True))
    out, cluster = [], []
    for f, x in [*pts, (math.inf, 0.0)]:
        if cluster and f > 1.01 * cluster[-1][0]:
            if len(cluster) >= LSCF_MIN_STABLE:
                fc, xc = np.median(np.array(cluster), axis=0)
                out.append((float(fc * math.sqrt(1 - xc**2)), float(xc)))
            cluster = []
        cluster.append((f, x))
    return out


def _match(truth, found):
    """[(true mode, identified index or None)], and the spurious count."""
    used, pairs = set(), []
    for m in truth:
        tol = max(0.01, 0.5 * m.xi) * m.damped_hz
        near = [i for i, f in enumerate(found) if i not in used and abs(f[0] - m.damped_hz) < tol]
        best = min(near, key=lambda i: abs(found[i][0] - m.damped_hz)) if near else None
        if best is not None:
            used.add(best)
        pairs.append((m, best))
    return pairs, len(found) - len(used)


class Tally:
    """Found/missed/spurious, |Δξ|/ξ, z-scores and times of one estimator."""

    def __init__(self) -> None:
        self.found = self.missed = self.spurious = 0
        self.err: list[float] = []
        self.z: list[float] = []
        self.bound: list[float] = []
        self.time: list[float] = []

    def add(self, truth, found, dt: float) -> None:
        pairs, spurious = _match(truth, found)
        self.spurious += spurious
        self.time.append(dt)
        for m, i in pairs:
            if i is None:
                self.missed += 1
                continue
            self.found += 1
            self.err.append(abs(found[i][1] - m.xi) / m.xi)
            if len(found[i]) > 2 and found[i][2] > 0:
                self.z.append(abs(found[i][1] - m.xi) / found[i][2])
                self.bound.append(found[i][2] / m.xi)

    def row(self, name: str) -> tuple:
        z = np.array(self.z)
        err = np.array(self.err) if self.err else np.array([math.nan])
        cov = f"{np.mean(z <= 2):.1%}" if z.size else "-"
        bound = f"{0.674 * np.median(self.bound):.3%}" if self.bound else "-"
        return (name, self.found, self.missed, self.spurious, f"{np.median(err):.3%}", bound,
                f"{np.percentile(err, 90):.2%}", cov, int(np.sum(z > 5)) if z.size else "-",
                f"{np.median(self.time):.2f}")


def _ours(path: Path, repeat: int = 1):
    rec = load_record(path)
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        res = identify(rec)
        times.append(time.perf_counter() - t0)
    return [(m.f_hz, m.xi, m.xi_std) for m in res.modes], float(np.median(times)), rec, res


def strata(case: LabCase, mode: LabMode) -> list[str]:
    """The strata a true mode belongs to (besides "all")."""
    snr = "<= 30" if case.snr_db <= 30 else "35-45" if case.snr_db <= 45 else ">= 50"
    ms = "<= 5" if case.duration_s <= 5e-3 else "10-20" if case.duration_s <= 20e-3 else ">= 30"
    out = [f"SNR {snr} dB", f"record {ms} ms"]
    others = [m for m in case.modes if m is not mode]
    if any(abs(m.fn_hz - mode.fn_hz) < 0.05 * mode.fn_hz for m in others):
        out.append("close pair")
    if mode.gain <= 0.05 * max(m.gain for m in case.modes):
        out.append("weak (<= -26 dB)")
    if mode.xi >= 0.05:
        out.append("heavy (xi >= 0.05)")
    if case.clip_fraction is not None:
        out.append("clipped + hum")
    if mode.gain == max(m.gain for m in case.modes):
        out.append("strongest mode")
    return out


def run_cases(seeds: int, out: Path, only: str = "") -> tuple[dict, list, list[dict]]:
    """Both estimators on every case and seed: tallies overall and per case, and one row per
    true mode found by ours (error, ξ_std, Cramér–Rao σ, strata); ``only``: the cases whose
    name contains it."""
    tallies = {"ours": Tally(), "LSCF": Tally()}
    per_case, modes = [], []
    for c in (c for c in cases() if only in c.name):
        case_t = {"ours": Tally(), "LSCF": Tally()}
        for seed in range(seeds):
            t, y = simulate(c, seed)
            fmt = c.formats[seed % len(c.formats)]
            path = write(out / file_name(c, seed, fmt), t, y, fmt)
            found, dt, rec, res = _ours(path)
            t0 = time.perf_counter()
            peer = lscf(rec.signal[rec.fit_start:], rec.sample_rate)
            dt_peer = time.perf_counter() - t0
            for tal in (tallies, case_t):
                tal["ours"].add(c.modes, found, dt)
                tal["LSCF"].add(c.modes, peer, dt_peer)
            bound = crlb_xi(c, seed, rec, fit_window(rec, res.stabilisation)[0])
            for (m, i), b in zip(_match(c.modes, found)[0], bound, strict=True):
                if i is not None:
                    modes.append({"case": c.name, "strata": ["all", *strata(c, m)],
                                  "xi": m.xi, "err": found[i][1] - m.xi, "std": found[i][2],
                                  "crlb": b})
        per_case.append((c, case_t))
    return tallies, per_case, modes


def mixture_quantile(sigmas: np.ndarray, q: float) -> float:
    """The q-quantile of |e| pooled over Gaussian errors e_i ~ N(0, σ_i²) (bisection)."""
    lo, hi = 0.0, 10.0 * float(np.max(sigmas))
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if np.mean(erf(mid / (math.sqrt(2) * sigmas))) < q else (lo, mid)
    return 0.5 * (lo + hi)


def efficiency_rows(modes: list[dict], key: str) -> list[tuple]:
    """Per stratum (``key`` = "strata") or case: our |Δξ|/ξ against the Cramér–Rao bound."""
    groups: dict[str, list[dict]] = {}
    for m in modes:
        for g in (m[key] if key == "strata" else [m[key]]):
            groups.setdefault(g, []).append(m)
    rows = []
    for g, ms in groups.items():
        xi = np.array([m["xi"] for m in ms])
        err, std, crlb = (np.array([m[k] for m in ms]) for k in ("err", "std", "crlb"))
        z = err / crlb
        rows.append((g, len(ms), f"{np.median(np.abs(err) / xi):.3%}",
                     f"{mixture_quantile(crlb / xi, 0.5):.3%}",
                     f"{np.percentile(np.abs(err) / xi, 90):.2%}",
                     f"{mixture_quantile(crlb / xi, 0.9):.2%}",
                     f"{np.sqrt(np.mean(z**2)):.2f}", f"{np.median(std / crlb):.2f}",
                     f"{np.mean(np.abs(err) <= 2 * std):.0%}"))
    return rows


EFFICIENCY_HEAD = ("stratum", "modes", "median |dxi|/xi", "CRLB median", "p90", "CRLB p90",
                   "rms dxi/CRLB", "xi_std/CRLB", "2 xi_std")


#: the speed test's long-lived record: four light modes (a close pair) ringing for the whole
#: second, so that the fit has every sample to use (the heavy case's decay ends in 2 ms)
LIGHT = LabCase(name="light, 1 s ringing", snr_db=40.0, modes=(
    LabMode(fn_hz=5690, xi=0.0005, gain=1e-4), LabMode(fn_hz=5861, xi=0.0008, gain=6e-5),
    LabMode(fn_hz=15900, xi=0.001, gain=5e-5), LabMode(fn_hz=26800, xi=0.003, gain=3e-5)))


def speed(out: Path) -> list[tuple]:
    """Wall time of identify (median of 5 runs) on 20 ms and 1 s records."""
    heavy = next(c for c in cases() if c.name.startswith("heavy"))
    rows = []
    for base, dur, target in ((heavy, 20e-3, 1.0), (heavy, 1.0, 5.0), (LIGHT, 20e-3, 1.0),
                              (LIGHT, 1.0, 5.0)):
        c: LabCase = replace(base, duration_s=dur)
        t, y = simulate(c, 0)
        path = write(out / f"speed-{dur:g}.csv", t, y, "csv")
        found, dt, rec, res = _ours(path, repeat=5)
        fit = fit_window(rec, res.stabilisation)[0]
        rows.append((base.name.split(",")[0], f"{dur * 1e3:g} ms", len(rec.signal),
                     fit.stop - fit.start, f"{len(found)}/{len(c.modes)}", f"{dt:.2f}",
                     f"{target:g}", "met" if dt < target else "NOT met"))
    return rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=4, help="records per case (4)")
    ap.add_argument("--only", default="", help="only the cases whose name contains this")
    args = ap.parse_args()
    if not any(args.only in c.name for c in cases()):
        ap.error(f"--only {args.only!r}: no case's name contains it "
                 f"({', '.join(c.name for c in cases())})")
    with tempfile.TemporaryDirectory() as tmp:
        tallies, per_case, modes = run_cases(args.seeds, Path(tmp), args.only)
        speeds = speed(Path(tmp))
    head = ("estimator", "found", "missed", "spurious", "median |dxi|/xi", "0.674 sigma",
            "p90", "2 sigma", "> 5 sigma", "s/record")
    rows = [t.row(f"{c.name}: {n}") for c, ct in per_case for n, t in ct.items()]
    print(f"Per case ({args.seeds} records each, FS = {FS:g} Hz)")
    print(format_table(head, rows))
    print("\nAll cases")
    print(format_table(head, [t.row(n) for n, t in tallies.items()]))
    print("\nOurs against the Cramér–Rao bound of each true mode (CRLB median/p90: the "
          "quantiles of |dxi|/xi an unbiased efficient estimator would reach; rms dxi/CRLB: "
          "1 if efficient)")
    print(format_table(EFFICIENCY_HEAD, efficiency_rows(modes, "strata")))
    print()
    print(format_table(EFFICIENCY_HEAD, efficiency_rows(modes, "case")))
    print("\nSpeed (in-process identify, one BLAS thread; the machine is shared, so medians)")
    print(format_table(("case", "record", "samples", "fitted", "modes", "s (median of 5)",
                        "target s", ""), speeds))
    ours, peer = tallies["ours"], tallies["LSCF"]
    z = np.array(ours.z)
    checks = [("ours finds more modes than LSCF", ours.found > peer.found),
              (f"median |dxi|/xi <= {TARGETS['median']:.1%}",
               np.median(ours.err) <= TARGETS["median"]),
              (f"p90 |dxi|/xi <= {TARGETS['p90']:.0%}",
               np.percentile(ours.err, 90) <= TARGETS["p90"]),
              (f"2-sigma coverage >= {TARGETS['coverage']:.0%}",
               np.mean(z <= 2) >= TARGETS["coverage"]),
              ("none beyond 5 sigma", int(np.sum(z > 5)) == 0)]
    print("\nTargets")
    print(format_table(("target", ""), [(n, "met" if ok else "NOT met") for n, ok in checks]))


if __name__ == "__main__":
    main()
