r"""Systematic error of the fitted ξ: how far they move when the fit starts later.

The time-domain fit's ξ_std is the Cramér–Rao bound of the noise (:mod:`chisel.damping.timefit`).
Content its model lacks, such as a transient at the window's start dying faster than any fitted
mode (the end of an impact pulse, an amplifier's ring-down, the heavily damped high modes of a
simulated rod), biases ξ without entering ξ_std; on a noise-free record ξ_std is that of the
round-off, so the bias is many ξ_std. :func:`xi_systematic` therefore refits with the window
starting later (one Gauss–Newton step from the fit's poles,
:func:`chisel.damping.timefit.one_step`), by one time constant 1/σ_max of the fastest-decaying
fitted mode (a transient the model order missed dies at least as fast), at least ``MIN_SHIFT``
samples and at most ``MAX_SHIFT_FRACTION`` of the window.

With a complete model both fits are unbiased and the earlier one is efficient, so their
difference has variance ξ_std,late² − ξ_std,early² (Hausman's test). A mode is biased where

.. math::

    |\xi_{late} - \xi_{early}| > z\,\sqrt{\max(\xi_{std,late}^2 - \xi_{std,early}^2,\ 0)},
    \qquad z = \texttt{HAUSMAN\_Z},

which includes every move where the later window's ξ_std is the smaller (its residual shrank:
it was no noise). Such a mode's systematic standard error is |ξ_late − ξ_early|; the others'
is 0, so records whose model is complete keep the plain ξ_std.
"""

from __future__ import annotations

import math

import numpy as np
from chisel.damping.records import Record
from chisel.damping.timefit import Segment, TimeFit, one_step, segment
from numpy.typing import NDArray

MIN_SHIFT = 4  #: fewest samples the window start moves
MAX_SHIFT_FRACTION = 0.125  #: most of the (shortest) window it moves
HAUSMAN_Z = 3.0  #: a move beyond this many σ of the difference is a bias (0.3 % by noise)


def window_segment(record: Record, window: slice, *, hum_hz: float | None,
                   skip: int = 0) -> Segment:
    """The fit's :class:`Segment` of ``record`` over ``window``, its first ``skip`` dropped."""
    w = slice(window.start + skip, window.stop)
    return segment(record.signal[w], record.sample_rate, t0=w.start / record.sample_rate,
                   keep=record.keep[w], hum_hz=hum_hz, noise=record.noise_rms)


def start_shift(fit: TimeFit, sample_rate: float, samples: int) -> int:
    """Samples the window start moves: 1/σ_max, within [MIN_SHIFT, MAX_SHIFT_FRACTION·samples]."""
    sigma = max(m.xi * 2 * math.pi * m.natural_hz for m in fit.modes)
    tau = round(sample_rate / sigma) if sigma > 0 else samples
    return int(max(MIN_SHIFT, min(tau, MAX_SHIFT_FRACTION * samples)))


def xi_systematic(records: list[Record], windows: list[slice], fit: TimeFit, *,
                  hum_hz: float | None) -> NDArray[np.float64]:
    """Systematic standard error of each fitted mode's ξ [-], (n_modes,) (module docstring).

    Parameters
    ----------
    records, windows
        The records of ``fit`` and the samples each contributed.
    fit
        The time-domain fit over those windows.
    hum_hz
        Mains frequency projected out, as in the fit [Hz].

    Returns
    -------
    numpy.ndarray
        |ξ_late − ξ_early| for the modes the later start moved beyond noise, else 0.
    """
    shift = start_shift(fit, records[0].sample_rate, min(w.stop - w.start for w in windows))
    segs = [window_segment(r, w, hum_hz=hum_hz, skip=shift)
            for r, w in zip(records, windows, strict=True)]
    xi, xi_std = one_step(segs, fit)
    move = xi - np.array([m.xi for m in fit.modes])
    noise = np.maximum(xi_std**2 - np.array([m.xi_std for m in fit.modes]) ** 2, 0.0)
    return np.where(move**2 > HAUSMAN_Z**2 * noise, np.abs(move), 0.0)
