r"""Several records of one chisel: one joint fit with shared f and ξ per mode.

A lab strikes the same chisel three times or more. Each record is first identified on its own
(:func:`chisel.damping.identify.identify`); its modes are then grouped across records (the same
mode lies within ``MATCH_F`` of the group's median frequency, or half a half-power
bandwidth), and one variable-projection fit over every record's samples
(:func:`chisel.damping.timefit.fit_segments`) estimates f and ξ shared by all records with an
amplitude and phase per record, each record weighted by 1/σ of its own noise. A mode is kept
if it is ``SIGNIFICANCE`` standard deviations above zero in at least one record. α, β follow
from the joint modes with their covariance and χ² test (:mod:`chisel.damping.rayleighfit`; ξ's
systematic error from a later window start, :mod:`chisel.damping.systematic`); the per-record
values stay beside the joint ones.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from chisel.damping.blas import one_blas_thread
from chisel.damping.identify import (
    SIGNIFICANCE,
    Identification,
    IdentifyOptions,
    ModeEstimate,
    fit_window,
)
from chisel.damping.rayleighfit import RayleighFit, fit_rayleigh
from chisel.damping.systematic import window_segment, xi_systematic
from chisel.damping.timefit import TimeFit, fit_segments

MATCH_F = 0.01  #: relative frequency tolerance for one mode in two records
RATE_MATCH = 1e-6  #: sample rates within this (relative) are one rate (CSV time rounding)


@dataclass(frozen=True)
class JointIdentification:
    """The joint fit of several records and the per-record results beside it."""

    modes: tuple[ModeEstimate, ...]  #: shared f, ξ (ascending f), method "joint fit"
    fit: TimeFit  #: the joint fit (amplitudes per record and mode)
    records: tuple[Identification, ...]  #: each record's own identification
    per_record: tuple[tuple[ModeEstimate | None, ...], ...]  #: (mode, record): own estimate
    rayleigh: RayleighFit | None  #: from the joint modes (None with one mode)

    def to_dict(self) -> dict:
        """The ``joint`` object of ``chisel identify --json`` with several files."""
        modes = []
        for i, m in enumerate(self.modes):
            own = [{"file": r.record.source, **(e.to_dict() if e else {"xi": None})}
                   for r, e in zip(self.records, self.per_record[i], strict=True)]
            modes.append({"mode": i + 1, **m.to_dict(),
                          "amplitudes": self.fit.amplitudes[:, i], "per_record": own})
        return {"records": len(self.records), "modes": modes,
                "chi2_per_dof": self.fit.chi2_per_dof,
                "rayleigh": self.rayleigh.to_dict() if self.rayleigh else None}


def _groups(results: list[Identification]) -> list[list[ModeEstimate]]:
    """Every fitted mode of all records (not only the reported ones) grouped by frequency;
    each record adds to a group once."""
    groups: list[list[ModeEstimate]] = []
    for r in results:
        taken: set[int] = set()
        for fm in r.fit.modes:
            m = ModeEstimate(fm.damped_hz, fm.damped_hz_std, fm.natural_hz, fm.xi, fm.xi_std,
                             "fit")
            tol = max(MATCH_F, m.xi) * m.f_hz
            near = [k for k, g in enumerate(groups)
                    if k not in taken and abs(np.median([e.f_hz for e in g]) - m.f_hz) < tol]
            if near:
                k = min(near, key=lambda k: abs(np.median([e.f_hz for e in groups[k]]) - m.f_hz))
                groups[k].append(m)
                taken.add(k)
            else:
                groups.append([m])
                taken.add(len(groups) - 1)
    return sorted(groups, key=lambda g: np.median([e.f_hz for e in g]))


def _start(group: list[ModeEstimate]) -> complex:
    f = float(np.median([m.f_hz for m in group]))
    xi = float(np.median([m.xi for m in group]))
    return complex(-xi * 2 * math.pi * f / math.sqrt(1 - xi**2), 2 * math.pi * f)


def _own(results, joint: list[ModeEstimate]) -> tuple[tuple[ModeEstimate | None, ...], ...]:
    out = []
    for j in joint:
        row = []
        for r in results:
            near = [m for m in r.modes if abs(m.f_hz - j.f_hz) < max(MATCH_F, j.xi) * j.f_hz]
            row.append(min(near, key=lambda m: abs(m.f_hz - j.f_hz)) if near else None)
        out.append(tuple(row))
    return tuple(out)


@one_blas_thread
def identify_joint(results: list[Identification],
                   options: IdentifyOptions | None = None) -> JointIdentification:
    """The joint fit of the records behind ``results`` (module docstring).

    Returns
    -------
    JointIdentification
        Raises ``ValueError`` with fewer than two records or records of different sample
        rates.
    """
    options = options or IdentifyOptions()
    if len(results) < 2:
        raise ValueError(f"a joint fit needs 2 records or more, got {len(results)}")
    rates = [r.record.sample_rate for r in results]
    if max(rates) / min(rates) - 1.0 > RATE_MATCH:
        raise ValueError(f"a joint fit needs one sample rate, got "
                         f"{', '.join(f'{f:.6g}' for f in rates)} Hz")
    records = [r.record for r in results]
    windows = [fit_window(r.record, r.stabilisation)[0] for r in results]
    segs = [window_segment(r, w, hum_hz=options.hum_hz)
            for r, w in zip(records, windows, strict=True)]
    poles = np.array([_start(g) for g in _groups(results)])
    fit = fit_segments(segs, poles)
    strong = np.max(fit.amplitudes / np.maximum(fit.amplitude_stds, 1e-300), axis=0)
    if np.any(strong < SIGNIFICANCE):
        keep = strong >= SIGNIFICANCE
        fit = fit_segments(segs, np.array([complex(-m.xi * 2 * math.pi * m.natural_hz,
                                                   2 * math.pi * m.damped_hz)
                                           for m, k in zip(fit.modes, keep, strict=True) if k]))
    n = min(len(fit.modes), options.n_modes or len(fit.modes))
    sys = xi_systematic(records, windows, fit, hum_hz=options.hum_hz)
    modes = tuple(ModeEstimate(m.damped_hz, m.damped_hz_std, m.natural_hz, m.xi, m.xi_std,
                               "joint fit", float(sys[i])) for i, m in enumerate(fit.modes[:n]))
    return JointIdentification(modes=modes, fit=fit, records=tuple(results),
                               per_record=_own(results, list(modes)),
                               rayleigh=fit_rayleigh(modes) if n >= 2 else None)
