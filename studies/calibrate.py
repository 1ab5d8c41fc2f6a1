"""Fit chisel parameters to target natural frequencies (how the default geometry was found).

Least squares on the relative frequency errors r_i = f_i(x)/f_i,target − 1 with
``scipy.optimize.least_squares`` (trust-region reflective, bounded by each parameter's allowed
range). Whether the fit is well posed is read off the Jacobian in log-parameters,
J_ij = ∂r_i/∂ln x_j: its numerical rank and condition number. A rank below the number of fitted
parameters, or a condition number above 1e4, means some combination of parameters is not
determined by the targets.

The default chisel came from::

    chisel calibrate --fit lower_shank_length_mm ram_length_mm tip_end_area_mm2

with the upper shank held at 20 mm (an SDS-plus-like grooved length): freeing it as well
drives it to its lower bound (the four Table 1 frequencies cannot place it).

The model is one of :class:`CalibrationRod`: the paper's rod (the default), the converged rod
with the nominal areas, or the informed rod of the solid ``kind``
(:mod:`chisel.studies.informed`). An informed rod costs a solid built and sliced and its new
regions solved (seconds to a minute), too much for every trial of a least-squares fit, so it
is fitted by defect correction: at the current chisel x_j the informed rod's frequencies
f_I(x_j) give per-mode corrections c_j = f_I(x_j) / f_C(x_j) of the converged rod f_C
(milliseconds); the fit of c_j f_C(x) to the targets gives x_{j+1}, and the loop stops when
no fitted parameter moves by more than ``xtol`` (relative). At the fixed point the corrected
model equals the informed rod, so the residuals reported are the informed rod's own, computed
on the fitted chisel; where the targets are met exactly it is the informed rod's fit, else its
gradient differs from the informed rod's by (∂c/∂x)·r, second order in the residual r. The
rank, condition and bounds are those of the last corrected fit.
"""

from __future__ import annotations

import logging
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, fields, replace
from enum import StrEnum
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from chisel.fem1d import PAPER_ELEMENTS, chisel_rod, converged_rod, rod_modes
from chisel.geometry import ChiselParams
from chisel.geometry.solids import CHISEL_KINDS, DEFAULT_KIND
from chisel.studies.informed import InformedOptions
from chisel.studies.paper import PAPER
from numpy.typing import NDArray
from scipy.optimize import least_squares

if TYPE_CHECKING:
    from chisel.studies.convergence.certified import CertifiedFrequencies, CertifyOptions

log = logging.getLogger(__name__)

TABLE1_HZ = PAPER["table1_hz"]  #: the paper's Table 1 [Hz] (the default targets)
DEFAULT_FIT = ("lower_shank_length_mm", "ram_length_mm", "tip_end_area_mm2")
RANK_TOL = 1e-8  #: singular values below this × the largest count as zero
WELL_POSED_CONDITION = 1e4  #: above this condition number the fit is called ill-posed


class CalibrationRod(StrEnum):
    """The rod whose frequencies are fitted (``chisel calibrate --rod``)."""

    PAPER = "paper"  #: the paper's rod, nominal areas, ``elements_per_section``
    CONVERGED = "converged"  #: the converged rod (1 mm elements), nominal areas
    INFORMED = "informed"  #: the informed rod of the solid ``kind`` (defect correction)


@dataclass(frozen=True, kw_only=True)
class CalibrationOptions:
    """How :func:`calibrate` fits (validated on construction)."""

    rod: CalibrationRod = CalibrationRod.PAPER  #: the model fitted
    elements_per_section: tuple[int, ...] = PAPER_ELEMENTS  #: the paper rod's elements
    kind: str = DEFAULT_KIND  #: the informed rod's solid (one of the chisel's own)
    informed: InformedOptions = field(default_factory=InformedOptions)  #: its region solves
    xtol: float = 1e-4  #: informed: the fixed point's largest relative move of a parameter [-]
    max_iterations: int = 8  #: informed: the most corrections (solids built and sliced)

    def __post_init__(self) -> None:
        try:
            object.__setattr__(self, "rod", CalibrationRod(self.rod))
        except ValueError:
            raise ValueError(f"rod must be one of {', '.join(CalibrationRod)}, got "
                             f"{self.rod!r}") from None
        if len(self.elements_per_section) != len(PAPER_ELEMENTS) \
                or min(self.elements_per_section) < 1:
            raise ValueError(f"elements must be {len(PAPER_ELEMENTS)} counts >= 1, got "
                             f"{list(self.elements_per_section)}")
        if self.kind not in CHISEL_KINDS:
            raise ValueError(f"kind must be one of {', '.join(CHISEL_KINDS)} (a chisel with "
                             f"dimensions to fit), got {self.kind!r}")
        if not 0.0 < self.xtol < 0.1:
            raise ValueError(f"xtol must be in (0, 0.1), got {self.xtol!r}")
        if not 1 <= self.max_iterations <= 50:
            raise ValueError(f"max_iterations must be in [1, 50], got {self.max_iterations!r}")


@dataclass(frozen=True, kw_only=True)
class CalibrationStep:
    """One correction of an informed fit: the chisel it was taken at and its informed rod."""

    fitted: NDArray[np.float64]  #: the fitted parameters at this step, (n_fit,)
    frequencies_hz: NDArray[np.float64]  #: the informed rod there [Hz], (n_targets,)
    corrections: NDArray[np.float64]  #: f_informed / f_converged there [-], (n_targets,)

    def to_dict(self) -> dict[str, Any]:
        """JSON form."""
        return {"fitted": self.fitted.tolist(), "f_hz": self.frequencies_hz.tolist(),
                "corrections": self.corrections.tolist()}


@dataclass(frozen=True)
class CalibrationResult:
    """A fitted chisel and how well the targets determine it."""

    params: ChiselParams  #: the fitted chisel
    names: tuple[str, ...]  #: fitted parameter names
    initial: NDArray[np.float64]  #: starting values, (n_fit,)
    fitted: NDArray[np.float64]  #: fitted values, (n_fit,)
    targets_hz: NDArray[np.float64]  #: (n_targets,)
    frequencies_hz: NDArray[np.float64]  #: fitted model, (n_targets,)
    singular_values: NDArray[np.float64]  #: of the log-parameter Jacobian, (n_fit,)
    rank: int  #: numerical rank of that Jacobian
    at_bounds: tuple[str, ...]  #: fitted parameters that ended on a bound
    rod: CalibrationRod = CalibrationRod.PAPER  #: the model fitted
    kind: str = DEFAULT_KIND  #: the solid of an informed fit
    #: an informed fit's corrections, in order (empty for the other rods)
    steps: tuple[CalibrationStep, ...] = ()
    converged: bool = True  #: an informed fit reached its fixed point (``xtol``)

    @property
    def residuals(self) -> NDArray[np.float64]:
        """Relative errors f/f_target − 1, (n_targets,)."""
        return self.frequencies_hz / self.targets_hz - 1.0

    @property
    def condition(self) -> float:
        """Condition number of the log-parameter Jacobian (inf if rank-deficient)."""
        s = self.singular_values
        return float(s[0] / s[-1]) if s[-1] > 0 else float("inf")

    @property
    def well_posed(self) -> bool:
        """Full rank, condition below the bound, no parameter stuck on a bound."""
        return (
            self.rank == len(self.names)
            and self.condition < WELL_POSED_CONDITION
            and not self.at_bounds
            and self.converged
        )

    def to_dict(self) -> dict:
        """JSON-ready summary."""
        return {
            "fit": [
                {"name": n, "initial": a, "fitted": b}
                for n, a, b in zip(self.names, self.initial, self.fitted, strict=True)
            ],
            "modes": [
                {"mode": i + 1, "target_hz": t, "f_hz": f, "rel_residual": r}
                for i, (t, f, r) in enumerate(
                    zip(self.targets_hz, self.frequencies_hz, self.residuals, strict=True)
                )
            ],
            "max_abs_residual": float(np.max(np.abs(self.residuals))),
            "jacobian_singular_values": self.singular_values,
            "rank": self.rank,
            "condition": self.condition,
            "at_bounds": list(self.at_bounds),
            "well_posed": self.well_posed,
            "rod": str(self.rod),
            "kind": self.kind,
            "steps": [x.to_dict() for x in self.steps],
            "converged": self.converged,
        }


def _bounds(names: Sequence[str]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    meta = {f.name: f.metadata for f in fields(ChiselParams)}
    unknown = [n for n in names if n not in meta]
    if unknown:
        raise ValueError(f"--fit: unknown parameter(s) {unknown}; see `chisel params`")
    lo = np.array([meta[n]["min"] for n in names], float)
    hi = np.array([meta[n]["max"] for n in names], float)
    return np.maximum(lo, 1e-9 * np.maximum(hi, 1.0)), hi


def _fit(params: ChiselParams, names: tuple[str, ...], targets: NDArray[np.float64],
         model: Callable[[ChiselParams], NDArray[np.float64]]) -> tuple[Any, NDArray]:
    """Least squares of model(x)/targets − 1 in log-parameters from ``params``: (the scipy
    result, the residual function)."""
    lo, hi = _bounds(names)
    x0 = np.array([getattr(params, n) for n in names], float)

    def residual(logx: NDArray[np.float64]) -> NDArray[np.float64]:
        try:
            trial = replace(params, **dict(zip(names, map(float, np.exp(logx)), strict=True)))
        except ValueError:
            return np.full(targets.size, 10.0)
        return model(trial) / targets - 1.0

    lx0 = np.clip(np.log(x0), np.log(lo), np.log(hi))
    return least_squares(residual, lx0, bounds=(np.log(lo), np.log(hi)), x_scale=1.0), residual


def _result(params: ChiselParams, names: tuple[str, ...], x0: NDArray, targets: NDArray,
            sol: Any, frequencies: NDArray, **extra: Any) -> CalibrationResult:
    """The :class:`CalibrationResult` of the fit ``sol`` (its Jacobian's rank, the bounds)."""
    lo, hi = _bounds(names)
    fitted = np.exp(sol.x)
    s = np.linalg.svd(sol.jac, compute_uv=False)
    rank = int(np.sum(s > RANK_TOL * s[0])) if s[0] > 0 else 0
    stuck = tuple(n for n, v, a, b in zip(names, fitted, lo, hi, strict=True)
                  if np.isclose(v, a, rtol=1e-6) or np.isclose(v, b, rtol=1e-6))
    return CalibrationResult(
        params=replace(params, **dict(zip(names, map(float, fitted), strict=True))),
        names=names, initial=x0, fitted=fitted, targets_hz=targets, frequencies_hz=frequencies,
        singular_values=s, rank=rank, at_bounds=stuck, **extra)


def calibrate(
    params: ChiselParams | None = None,
    *,
    targets_hz: Sequence[float] = TABLE1_HZ,
    fit: Sequence[str] = DEFAULT_FIT,
    elements_per_section: Sequence[int] = PAPER_ELEMENTS,
    options: CalibrationOptions | None = None,
    cache_dir: str | Path | None = None,
) -> CalibrationResult:
    """Fit the parameters ``fit`` of ``params`` so the rod's lowest modes match ``targets_hz``.

    ``options`` picks the rod (default: the paper's with ``elements_per_section``); an
    informed fit's compliances are cached in ``cache_dir`` (None: ``$CHISEL_CACHE``).

    Returns
    -------
    CalibrationResult
        Raises ``ValueError`` for unknown names or an empty target list; trial chisels that
        violate a constraint (e.g. a tip end larger than the ram) are penalised, not fatal.
    """
    params = params or ChiselParams()
    options = options or CalibrationOptions(elements_per_section=tuple(elements_per_section))
    names = tuple(fit)
    targets = np.asarray(targets_hz, float)
    if not names or targets.size == 0 or np.any(targets <= 0.0):
        raise ValueError("calibrate needs at least one --fit name and positive --targets-hz")
    _bounds(names)
    x0 = np.array([getattr(params, n) for n in names], float)
    n = targets.size
    if options.rod is CalibrationRod.INFORMED:
        return _calibrate_informed(params, names, targets, options, cache_dir)
    if options.rod is CalibrationRod.PAPER:
        def model(p: ChiselParams) -> NDArray[np.float64]:
            rod = chisel_rod(p, elements_per_section=options.elements_per_section)
            return rod_modes(rod, n).frequencies_hz
    else:
        def model(p: ChiselParams) -> NDArray[np.float64]:
            return rod_modes(converged_rod(p), n).frequencies_hz
    sol, residual = _fit(params, names, targets, model)
    return _result(params, names, x0, targets, sol, targets * (1.0 + residual(sol.x)),
                   rod=options.rod)


def informed_frequencies(p: ChiselParams, kind: str, n: int, options: InformedOptions,
                         cache_dir: str | Path | None = None) -> NDArray[np.float64]:
    """The informed rod's first ``n`` frequencies of solid ``kind`` of ``p`` [Hz] (built,
    sliced and its regions solved or read from the cache)."""
    from chisel.geometry.source import parametric_source
    from chisel.studies.informed import informed_hz

    return informed_hz(parametric_source(p, kind, cache_dir=cache_dir), n_modes=n,
                       options=options, cache_dir=cache_dir)


def _calibrate_informed(params: ChiselParams, names: tuple[str, ...], targets: NDArray,
                        options: CalibrationOptions,
                        cache_dir: str | Path | None) -> CalibrationResult:
    """The defect-correction fit of the informed rod (module docstring)."""
    from chisel.geometry.source import parametric_source
    from chisel.studies.informed import check_informed

    check_informed(parametric_source(params, options.kind))
    n, current = targets.size, params
    x0 = np.array([getattr(params, k) for k in names], float)
    steps: list[CalibrationStep] = []
    sol, converged = None, False
    for j in range(options.max_iterations):
        f_informed = informed_frequencies(current, options.kind, n, options.informed, cache_dir)
        correction = f_informed / rod_modes(converged_rod(current), n).frequencies_hz
        steps.append(CalibrationStep(fitted=np.array([getattr(current, k) for k in names]),
                                     frequencies_hz=f_informed, corrections=correction))
        log.info("informed fit, step %d: %s, residuals %s", j + 1,
                 dict(zip(names, np.round(steps[-1].fitted, 4).tolist(), strict=True)),
                 np.round(f_informed / targets - 1, 6).tolist())
        if len(steps) > 1 and np.max(np.abs(steps[-1].fitted / steps[-2].fitted - 1)) \
                <= options.xtol:
            converged = True
            break

        def model(p: ChiselParams, c: NDArray = correction) -> NDArray[np.float64]:
            return c * rod_modes(converged_rod(p), n).frequencies_hz

        sol, _ = _fit(current, names, targets, model)
        current = replace(current, **dict(zip(names, map(float, np.exp(sol.x)), strict=True)))
    if not converged:  # the last fit's chisel, its informed rod solved
        f_informed = informed_frequencies(current, options.kind, n, options.informed, cache_dir)
        steps.append(CalibrationStep(
            fitted=np.array([getattr(current, k) for k in names]), frequencies_hz=f_informed,
            corrections=f_informed / rod_modes(converged_rod(current), n).frequencies_hz))
    result = _result(params, names, x0, targets, sol, steps[-1].frequencies_hz,
                     rod=CalibrationRod.INFORMED, kind=options.kind, steps=tuple(steps),
                     converged=converged)
    return replace(result, params=current, fitted=steps[-1].fitted)


@dataclass(frozen=True, kw_only=True)
class Verification3D:
    """A fitted chisel certified in 3D: each target, the fitted rod's value, the 3D value."""

    kind: str  #: the solid certified
    rod: CalibrationRod  #: the rod that was fitted
    targets_hz: NDArray[np.float64]  #: the targets [Hz], (n,)
    rod_hz: NDArray[np.float64]  #: the fitted rod on the fitted chisel [Hz], (n,)
    certified: CertifiedFrequencies  #: the certified 3D values and their levels

    @property
    def f3d_hz(self) -> NDArray[np.float64]:
        """The certified 3D axial frequencies [Hz], (n,)."""
        return self.certified.frequencies_hz[: len(self.targets_hz)]

    @property
    def f3d_error_hz(self) -> NDArray[np.float64]:
        """Their error bars ε [Hz], (n,)."""
        return self.certified.errors_hz[: len(self.targets_hz)]

    def to_dict(self) -> dict[str, Any]:
        """JSON form: one row per target, and the certified sequence."""
        rows = [{"mode": k + 1, "target_hz": float(t), "rod_hz": float(f), "f3d_hz": float(g),
                 "f3d_error_hz": float(e), "gap_rod": float(g / f - 1),
                 "gap_target": float(g / t - 1)}
                for k, (t, f, g, e) in enumerate(zip(self.targets_hz, self.rod_hz, self.f3d_hz,
                                                     self.f3d_error_hz, strict=True))]
        return {"kind": self.kind, "rod": str(self.rod), "modes": rows,
                "certified": self.certified.to_dict()}


def verify_3d(result: CalibrationResult, *, certify: CertifyOptions,
              cache_dir: str | Path | None = None) -> Verification3D:
    """Certify ``result``'s fitted chisel (solid ``result.kind``) in 3D with ``certify``
    (its ``n_axial`` raised to the targets' if below); the mesh cache in ``cache_dir``."""
    from chisel.geometry.source import parametric_source
    from chisel.studies.convergence.certified import certify_frequencies

    n = len(result.targets_hz)
    if certify.n_axial < n:
        certify = replace(certify, n_axial=n)
    certified = certify_frequencies(parametric_source(result.params, result.kind),
                                    options=certify, cache_dir=cache_dir,
                                    estimates_hz=result.frequencies_hz)
    return Verification3D(kind=result.kind, rod=result.rod, targets_hz=result.targets_hz,
                          rod_hz=result.frequencies_hz, certified=certified)
