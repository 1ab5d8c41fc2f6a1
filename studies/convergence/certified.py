r"""Certified 3D axial frequencies: graded curved meshes refined until the error bar is met.

A level is a gmsh mesh of the solid (the parametric chisel, or a STEP solid through
:func:`chisel.geometry.graded_mesh.step_source`) at target size h_k = h_0 / r^k (r =
:data:`H_RATIO`), graded toward the singular edges and with curved (isoparametric P2)
boundaries (:func:`chisel.geometry.graded_mesh.graded_mesh`), solved with P2. The meshes are
not nested, but they are deterministic and every size in their field scales with h (the bulk,
the curved faces, the grading), so the error behaves as e_k ≈ C h_k^p. The levels' DOFs do not
grow as h^{-3} (the drawing's fillets and thin blade keep a fixed share), so h, not N, is the
variable. From three levels the order p solves

.. math::

    \frac{f_{k-2} - f_{k-1}}{f_{k-1} - f_k}
      = \frac{h_{k-2}^{p} - h_{k-1}^{p}}{h_{k-1}^{p} - h_k^{p}},

(bisection on [3 :data:`Q_MIN`, 3 :data:`Q_MAX`], computed as q = p/3 on n_k = h_k^{-3}).
The error of the finest level is the Richardson estimate with p capped at 3 :data:`Q_CAP`,
times a safety factor S (:data:`SAFETY`):

.. math::

    |f_k - f| \le \varepsilon_k = S\,|f_{k-1} - f_k|\,
        \frac{h_k^{p}}{h_{k-1}^{p} - h_k^{p}} .

If the two differences disagree in sign, or q falls outside its bracket, the sequence is not
yet asymptotic: q is set to Q_MIN (the most pessimistic rate) and the level is flagged.
Refinement stops when every one of the ``n_axial`` modes has ε_k / f_k ≤ ``rtol``, when
``max_levels`` are done, or before a level whose predicted peak memory
(:func:`chisel.studies.convergence.nested.memory_estimate_gb`, DOFs extrapolated from the last
two levels) exceeds ``max_memory_gb``.
"""

from __future__ import annotations

import gc
import logging
import math
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from chisel.geometry import ChiselParams
from chisel.geometry.graded_mesh import Grading, SolidSource
from chisel.geometry.solids import DEFAULT_KIND
from numpy.typing import NDArray

log = logging.getLogger(__name__)

H_RATIO = math.sqrt(2.0)  #: h_{k-1} / h_k: about 2.8× the DOFs per level
#: ε is the Richardson estimate times this. On the clamped cylinder and the ν = 0 prism the
#: estimate was within a factor 1.3 of the true error (tests); 2 covers non-nested noise.
SAFETY = 2.0
Q_MIN, Q_MAX = 1.0 / 3.0, 8.0 / 3.0  #: bracket of the DOF exponent q (order in h 1 .. 8)
#: Largest q used in the estimate (order 2 in h). The graded meshes are not nested and their
#: DOFs grow unevenly, so three levels can overstate the order: on the clamped Ø10 × 25 mm
#: cylinder (ν = 0.3, axisymmetric P4 reference) the observed order was 4.2 then 3.4 while the
#: true error fell at order 3.0 then 2.1; the chisel's levels give 1.8–2.2.
Q_CAP = 2.0 / 3.0


@dataclass(frozen=True, kw_only=True)
class CertifyOptions:
    """How the certified sequence is built."""

    h0_mm: float = 6.0  #: target size of the coarsest level [mm]
    rtol: float = 2e-4  #: wanted relative error of every axial frequency [-]
    n_axial: int = 4  #: axial modes certified
    max_levels: int = 5  #: most levels computed
    min_levels: int = 3  #: fewest levels (an order needs three)
    max_memory_gb: float = 6.0  #: a level predicted above this is not started [GB]
    grading: Grading = field(default_factory=Grading)  #: size field toward singular edges

    def __post_init__(self) -> None:
        if not self.h0_mm > 0:
            raise ValueError(f"h0_mm must be > 0 mm, got {self.h0_mm}")
        if not 0 < self.rtol < 0.1:
            raise ValueError(f"rtol must be in (0, 0.1), got {self.rtol}")
        if self.n_axial < 1:
            raise ValueError(f"n_axial must be >= 1, got {self.n_axial}")
        if not 3 <= self.min_levels <= self.max_levels:
            raise ValueError(f"need 3 <= min_levels <= max_levels, got {self.min_levels}, "
                             f"{self.max_levels}")
        if not self.max_memory_gb > 0:
            raise ValueError(f"max_memory_gb must be > 0 GB, got {self.max_memory_gb}")


@dataclass(frozen=True, kw_only=True)
class CertifiedLevel:
    """One mesh of the sequence."""

    h_mm: float  #: target size [mm]
    dofs: int  #: free DOFs
    axial_hz: NDArray[np.float64]  #: axial frequencies [Hz], (n_axial,)
    mesh_seconds: float  #: meshing (or cache load) wall time [s]
    solve_seconds: float  #: assembly + eigen solution wall time [s]
    volume_rel_error: float  #: curved mesh volume / CAD volume − 1 [-]


@dataclass(frozen=True, kw_only=True)
class CertifiedFrequencies:
    """Axial frequencies of the finest level with their estimated discretisation errors."""

    levels: tuple[CertifiedLevel, ...]  #: coarse to fine
    frequencies_hz: NDArray[np.float64]  #: finest level's axial frequencies [Hz], (n_axial,)
    errors_hz: NDArray[np.float64]  #: ε, bound on |f − f_exact| [Hz], (n_axial,)
    orders: NDArray[np.float64]  #: observed order in h (3q, before the cap) per mode [-]
    asymptotic: NDArray[np.bool_]  #: whether the last three levels gave a consistent order
    rtol: float  #: the request [-]
    converged: bool  #: every relative error ≤ rtol
    stop_reason: str  #: why refinement stopped

    @property
    def relative_errors(self) -> NDArray[np.float64]:
        """ε / f [-], (n_axial,)."""
        return self.errors_hz / self.frequencies_hz

    @property
    def seconds(self) -> float:
        """Total wall time of all levels [s]."""
        return float(sum(lv.mesh_seconds + lv.solve_seconds for lv in self.levels))

    def to_dict(self) -> dict[str, Any]:
        """JSON form (field names documented in README, "Certified 3D frequencies")."""
        return {
            "frequencies_hz": self.frequencies_hz.tolist(), "errors_hz": self.errors_hz.tolist(),
            "relative_errors": self.relative_errors.tolist(), "orders": self.orders.tolist(),
            "asymptotic": self.asymptotic.tolist(), "rtol": self.rtol,
            "converged": self.converged, "stop_reason": self.stop_reason,
            "seconds": self.seconds,
            "levels": [{"h_mm": lv.h_mm, "dofs": lv.dofs, "axial_hz": lv.axial_hz.tolist(),
                        "mesh_seconds": lv.mesh_seconds, "solve_seconds": lv.solve_seconds,
                        "volume_rel_error": lv.volume_rel_error} for lv in self.levels]}


def _difference_ratio(q: float, n: NDArray[np.float64]) -> float:
    a, b, c = n ** (-q)
    return (a - b) / (b - c)


def dof_exponent(dofs: NDArray[np.float64], values: NDArray[np.float64]) -> float | None:
    """q with e ≈ C N^{−q} through three levels (bisection), or None if not asymptotic."""
    d1, d2 = values[0] - values[1], values[1] - values[2]
    if d1 == 0.0 or d2 == 0.0 or np.sign(d1) != np.sign(d2):
        return None
    target = d1 / d2
    lo, hi = Q_MIN, Q_MAX
    g_lo, g_hi = _difference_ratio(lo, dofs) - target, _difference_ratio(hi, dofs) - target
    if g_lo * g_hi > 0:
        return None
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        g = _difference_ratio(mid, dofs) - target
        lo, hi, g_lo = (mid, hi, g) if g * g_lo > 0 else (lo, mid, g_lo)
    return 0.5 * (lo + hi)


def richardson_error(dofs: NDArray[np.float64], values: NDArray[np.float64]) -> tuple:
    """(ε of the last value [same unit], observed order in h, asymptotic) from the last three."""
    q = dof_exponent(dofs[-3:], values[-3:])
    asymptotic = q is not None
    observed = Q_MIN if q is None else q
    used = min(observed, Q_CAP)
    n1, n2 = dofs[-2] ** (-used), dofs[-1] ** (-used)
    error = SAFETY * abs(values[-2] - values[-1]) * n2 / (n1 - n2)
    return float(error), 3.0 * observed, asymptotic


def estimate(levels: tuple[CertifiedLevel, ...], rtol: float, reason: str) -> CertifiedFrequencies:
    """The certified result of ``levels`` (at least three)."""
    sizes = np.array([lv.h_mm for lv in levels], float) ** -3.0  # N ∝ h^-3, self-similar
    f = np.array([lv.axial_hz for lv in levels])
    out = [richardson_error(sizes, f[:, k]) for k in range(f.shape[1])]
    errors = np.array([o[0] for o in out])
    converged = bool(np.all(errors <= rtol * f[-1]))
    return CertifiedFrequencies(
        levels=levels, frequencies_hz=f[-1], errors_hz=errors,
        orders=np.array([o[1] for o in out]), asymptotic=np.array([o[2] for o in out]),
        rtol=rtol, converged=converged, stop_reason="rtol reached" if converged else reason)


def _level(source: SolidSource, material: Any, h_mm: float, options: CertifyOptions,
           estimates: NDArray | None, cache_dir: Any) -> CertifiedLevel:
    from chisel.fem3d.axial import find_axial_modes
    from chisel.fem3d.mesh import mesh_volume_m3, skfem_mesh
    from chisel.geometry.graded_mesh import graded_mesh
    from chisel.geometry.params import MM

    start = time.perf_counter()
    mesh = graded_mesh(source, h_mm=h_mm, grading=options.grading, cache_dir=cache_dir)
    m = skfem_mesh(mesh)
    meshed = time.perf_counter()
    found = find_axial_modes(m, material, n_axial=options.n_axial, order=2,
                             estimates_hz=estimates)
    # the CAD volume recorded at meshing: building the solid here would load OpenCascade
    # (~460 MB resident), more than the finest level's solve needs
    volume = mesh_volume_m3(m) / (mesh.info["cad_volume_mm3"] * MM**3) - 1.0
    return CertifiedLevel(h_mm=h_mm, dofs=found.n_dofs, axial_hz=found.axial_frequencies_hz,
                          mesh_seconds=meshed - start,
                          solve_seconds=time.perf_counter() - meshed, volume_rel_error=volume)


def _memory_stop(levels: list[CertifiedLevel], options: CertifyOptions) -> str | None:
    """Why the next level must not start (predicted memory), or None."""
    from chisel.studies.convergence.nested import memory_estimate_gb

    if len(levels) < 2:
        return None
    predicted = levels[-1].dofs ** 2 / levels[-2].dofs
    need = memory_estimate_gb(int(predicted), 2)
    if need <= options.max_memory_gb:
        return None
    return (f"next level (h = {levels[-1].h_mm / H_RATIO:.3g} mm, ~{predicted:.0f} DOFs) would "
            f"need ~{need:.1f} GB > max_memory_gb = {options.max_memory_gb:g} GB")


def certify_axial(p: ChiselParams, *, kind: str = DEFAULT_KIND,
                  options: CertifyOptions = CertifyOptions(), cache_dir: Any = None,
                  source: SolidSource | None = None,
                  estimates_hz: NDArray[np.float64] | None = None) -> CertifiedFrequencies:
    """Refine graded curved P2 levels until each axial frequency's error is ≤ ``rtol``.

    Parameters
    ----------
    p : the chisel's parameters (the material, and the solid unless ``source``)
    kind : the parametric solid meshed when ``source`` is None
    options : the sequence and its stop rules
    cache_dir : mesh cache directory (default ``$CHISEL_CACHE``)
    source : the solid to mesh (:func:`chisel.geometry.graded_mesh.step_source` for a STEP
        chisel); default the parametric solid ``kind`` of ``p``
    estimates_hz : rough axial frequencies for the first level's cutoff [Hz] (e.g. the 1D
        rod's); the later levels use the level before

    Returns
    -------
    CertifiedFrequencies
        ``converged`` False with ``stop_reason`` when the memory bound or ``max_levels``
        stopped it first.
    """
    from chisel.fem3d.forms import Material
    from chisel.geometry.graded_mesh import parametric_source

    source = source or parametric_source(p, kind)
    material = Material.from_params(p)
    levels: list[CertifiedLevel] = []
    reason = f"max_levels = {options.max_levels} reached"
    while len(levels) < options.max_levels:
        stop = _memory_stop(levels, options)
        if stop:
            reason = stop
            break
        h = options.h0_mm / H_RATIO ** len(levels)
        estimates = levels[-1].axial_hz if levels else estimates_hz
        levels.append(_level(source, material, h, options, estimates, cache_dir))
        # a level's modes, bases and mesh sit in reference cycles that Python's collector
        # (triggered by object counts, not bytes) had not freed when the next level peaked:
        # collecting here lowered the finest level's peak from 729 to 695 MB at 97k DOFs
        gc.collect()
        log.info("level %d: h = %.3g mm, %d DOFs, axial %s Hz", len(levels), h,
                 levels[-1].dofs, np.round(levels[-1].axial_hz, 2).tolist())
        if len(levels) >= options.min_levels:
            result = estimate(tuple(levels), options.rtol, reason)
            if result.converged:
                return result
    if len(levels) < 3:
        raise RuntimeError(f"only {len(levels)} levels fit ({reason}): an error bar needs 3")
    return estimate(tuple(levels), options.rtol, reason)


@dataclass(frozen=True, kw_only=True)
class CertifiedGap:
    """One 1D–3D gap g = f_3D / f_1D − 1 (compare's ``rel_diff``) with the 3D error bar."""

    mode: int  #: axial mode number (1-based)
    f1d_hz: float  #: the 1D frequency [Hz] (exact for its model: no error bar)
    f3d_hz: float  #: certified 3D frequency [Hz]
    f3d_error_hz: float  #: its error bound ε [Hz]
    gap: float  #: f_3D / f_1D − 1 [-]
    gap_error: float  #: bound on the gap's error, ε / f_1D [-]

    @property
    def sign_resolved(self) -> bool:
        """Whether the whole interval gap ± gap_error lies on one side of zero."""
        return abs(self.gap) > self.gap_error

    def to_dict(self) -> dict[str, Any]:
        """JSON form (field names in README, "Certified 3D frequencies")."""
        return {"mode": self.mode, "f1d_hz": self.f1d_hz, "f3d_hz": self.f3d_hz,
                "f3d_error_hz": self.f3d_error_hz, "gap": self.gap, "gap_error": self.gap_error,
                "sign_resolved": self.sign_resolved}


def certified_gaps(f1d_hz: NDArray[np.float64],
                   certified: CertifiedFrequencies) -> tuple[CertifiedGap, ...]:
    """The gaps f_3D / f_1D − 1 of the first len(certified) modes, with their error bars."""
    n = len(certified.frequencies_hz)
    if len(f1d_hz) < n:
        raise ValueError(f"need {n} 1D frequencies, got {len(f1d_hz)}")
    out = []
    for k, (f1, f3, e) in enumerate(zip(f1d_hz[:n], certified.frequencies_hz,
                                        certified.errors_hz, strict=True)):
        out.append(CertifiedGap(mode=k + 1, f1d_hz=float(f1), f3d_hz=float(f3),
                                f3d_error_hz=float(e), gap=float(f3 / f1 - 1.0),
                                gap_error=float(e / f1)))
    return tuple(out)


@dataclass(frozen=True, kw_only=True)
class CertifiedComparison:
    """Certified 3D axial frequencies and their gaps to the rods (compare's and the study's
    ``certified`` block)."""

    frequencies: CertifiedFrequencies  #: the certified 3D values
    #: against the converged rod (of a STEP chisel: its own sliced rod)
    gaps_converged_rod: tuple[CertifiedGap, ...]
    #: against the paper's 15-element rod; None for a STEP chisel (it has no paper rod)
    gaps_paper_rod: tuple[CertifiedGap, ...] | None = None

    def to_dict(self) -> dict[str, Any]:
        """JSON form (field names in README, "Certified 3D frequencies")."""
        paper = None if self.gaps_paper_rod is None else [g.to_dict() for g in
                                                           self.gaps_paper_rod]
        return {"frequencies": self.frequencies.to_dict(), "gaps_paper_rod": paper,
                "gaps_converged_rod": [g.to_dict() for g in self.gaps_converged_rod]}


def certified_comparison(p: ChiselParams, *, f1d_converged_hz: NDArray[np.float64],
                         f1d_paper_hz: NDArray[np.float64] | None = None,
                         options: CertifyOptions = CertifyOptions(),
                         cache_dir: Any = None, source: SolidSource | None = None,
                         estimates_hz: NDArray[np.float64] | None = None
                         ) -> CertifiedComparison:
    """:func:`certify_axial` (on ``source``, default the parametric solid of ``p``) and its
    gaps to the converged rod's frequencies and, if given, the paper rod's."""
    result = certify_axial(p, options=options, cache_dir=cache_dir, source=source,
                           estimates_hz=estimates_hz)
    paper = None if f1d_paper_hz is None else certified_gaps(f1d_paper_hz, result)
    return CertifiedComparison(frequencies=result, gaps_paper_rod=paper,
                               gaps_converged_rod=certified_gaps(f1d_converged_hz, result))
