r"""Certified 3D axial frequencies: graded curved meshes refined until the error bar is met.

A level is a gmsh mesh of a solid source (:class:`~chisel.geometry.source.SolidSource`,
parametric or STEP) at target size h_k = h_0 / r^k (r =
:data:`H_RATIO`), graded toward the singular edges and with curved (isoparametric P2)
boundaries (:func:`chisel.geometry.graded_mesh.graded_mesh`), solved with P2. The meshes are
not nested, but they are deterministic and every size in their field scales with h (the bulk,
the curved faces, the grading), so the error behaves as e_k ≈ C h_k^p. The levels' DOFs do not
grow as h^{-3} (the drawing's fillets and thin blade keep a fixed share), so h, not N, is the
variable. From three levels the order p (:func:`chisel.studies.convergence.richardson.
observed_order`, on the bracket :data:`ORDER_BRACKET`) gives the error of the finest level:
the Richardson estimate with p capped at :data:`ORDER_CAP`, times a safety factor S
(:data:`SAFETY`):

.. math::

    |f_k - f| \le \varepsilon_k = S\,|f_{k-1} - f_k|\,
        \frac{h_k^{p}}{h_{k-1}^{p} - h_k^{p}} .

If the two differences disagree in sign, or p falls outside its bracket, the sequence is not
yet asymptotic: p is set to the bracket's low end (the most pessimistic rate) and the modes are
flagged.
Refinement stops when every one of the ``n_axial`` modes has ε_k / f_k ≤ ``rtol``, when
``max_levels`` are done, or before a level whose predicted peak memory
(:func:`chisel.studies.memory.solve_gb`, DOFs extrapolated from the last two levels) exceeds
``max_memory_gb``. The finest level's solution (its mesh and modes) is kept for what is
computed on it (:class:`CertifiedRun`).
"""

from __future__ import annotations

import gc
import logging
import math
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from chisel.fem3d.axial import AxialModes
from chisel.fem3d.forms import Material
from chisel.geometry.graded_mesh import Grading
from chisel.geometry.source import SolidSource
from chisel.geometry.tetmesh import TetMesh
from chisel.studies.convergence.richardson import extrapolated, observed_order
from chisel.studies.memory import (
    DEFAULT_MAX_MEMORY_GB,
    MemoryBoundError,
    check_graded_mesh,
    solve_gb,
)
from numpy.typing import NDArray

log = logging.getLogger(__name__)

H_RATIO = math.sqrt(2.0)  #: h_{k-1} / h_k: about 2.8× the DOFs per level
#: ε is the Richardson estimate times this. On the clamped cylinder and the ν = 0 prism the
#: estimate was within a factor 1.3 of the true error (tests); 2 covers non-nested noise.
SAFETY = 2.0
ORDER_BRACKET = (1.0, 8.0)  #: orders in h an asymptotic sequence may show [-]
#: Largest order in h used in the estimate: the graded meshes are not nested and their DOFs
#: grow unevenly, so three levels can overstate it (the clamped Ø10 × 25 mm cylinder against
#: its axisymmetric P4 reference: observed 4.2 and 3.4, true 3.0 and 2.1).
ORDER_CAP = 2.0
#: The whole mesh's axial frequencies match its reduced part's to this [-]: the same discrete
#: problem, solved to residuals ~1e-7 (eigenvalue errors ~1e-14); 1e-9 seen on the drawing.
MIRROR_MATCH_REL = 1e-7


@dataclass(frozen=True, kw_only=True)
class CertifyOptions:
    """How the certified sequence is built."""

    h0_mm: float = 6.0  #: target size of the coarsest level [mm]
    rtol: float = 2e-4  #: wanted relative error of every axial frequency [-]
    n_axial: int = 4  #: axial modes certified
    max_levels: int = 5  #: most levels computed
    min_levels: int = 3  #: fewest levels (an order needs three)
    #: a level predicted above this is not started [GB]
    max_memory_gb: float = DEFAULT_MAX_MEMORY_GB
    grading: Grading = field(default_factory=Grading)  #: size field toward singular edges
    #: every level also solves every mode below this [Hz] (what is computed on the finest
    #: level needs them, e.g. a modal sum); 0: only up to past the n-th axial mode
    modes_below_hz: float = 0.0
    #: solve the levels on the solid's reduced part when it has mirror planes (its symmetric
    #: modes, the axial ones among them), the finest level again whole for its other modes
    symmetry: bool = False

    def __post_init__(self) -> None:
        if not self.modes_below_hz >= 0:
            raise ValueError(f"modes_below_hz must be >= 0 Hz, got {self.modes_below_hz}")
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
    orders: NDArray[np.float64]  #: observed order in h (before the cap) per mode [-]
    asymptotic: NDArray[np.bool_]  #: whether the last three levels gave a consistent order
    rtol: float  #: the request [-]
    converged: bool  #: every relative error ≤ rtol
    stop_reason: str  #: why refinement stopped
    #: the mirror planes the levels were reduced by (none: the whole solid)
    mirror_planes: tuple[str, ...] = ()

    @property
    def relative_errors(self) -> NDArray[np.float64]:
        """ε / f [-], (n_axial,)."""
        return self.errors_hz / self.frequencies_hz

    @property
    def solved_on(self) -> str:
        """What the levels were solved on, in words ("" for the whole solid)."""
        if not self.mirror_planes:
            return ""
        part = "quarter" if len(self.mirror_planes) == 2 else "half"
        return f"the {part} beyond {' and '.join(f'{p} = 0' for p in self.mirror_planes)}"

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
            "seconds": self.seconds, "mirror_planes": list(self.mirror_planes),
            "levels": [{"h_mm": lv.h_mm, "dofs": lv.dofs, "axial_hz": lv.axial_hz.tolist(),
                        "mesh_seconds": lv.mesh_seconds, "solve_seconds": lv.solve_seconds,
                        "volume_rel_error": lv.volume_rel_error} for lv in self.levels]}


def richardson_bound(h_mm: NDArray[np.float64], values: NDArray[np.float64]) -> tuple:
    """(ε of the last value [its unit], observed order in h, asymptotic) from the last three
    levels: S·|f∞ − f_n| with the order capped at :data:`ORDER_CAP` (module docstring)."""
    observed = float(observed_order(h_mm, values, bracket=ORDER_BRACKET)[0])
    asymptotic = math.isfinite(observed)
    observed = observed if asymptotic else ORDER_BRACKET[0]
    used = min(observed, ORDER_CAP)
    error = SAFETY * abs(float(extrapolated(h_mm, values, used)[0]) - float(values[-1]))
    return error, observed, asymptotic


def estimate(levels: tuple[CertifiedLevel, ...], rtol: float, reason: str,
             mirror_planes: tuple[str, ...] = ()) -> CertifiedFrequencies:
    """The certified result of ``levels`` (at least three, reduced by ``mirror_planes``)."""
    h = np.array([lv.h_mm for lv in levels], float)
    f = np.array([lv.axial_hz for lv in levels])
    out = [richardson_bound(h, f[:, k]) for k in range(f.shape[1])]
    errors = np.array([o[0] for o in out])
    converged = bool(np.all(errors <= rtol * f[-1]))
    return CertifiedFrequencies(
        levels=levels, frequencies_hz=f[-1], errors_hz=errors,
        orders=np.array([o[1] for o in out]), asymptotic=np.array([o[2] for o in out]),
        rtol=rtol, converged=converged, stop_reason="rtol reached" if converged else reason,
        mirror_planes=mirror_planes)


@dataclass(frozen=True)
class FinestLevel:
    """The finest level's solution: what the modes are taken from (not stored by steps)."""

    mesh: TetMesh  #: the graded quadratic mesh [mm], its gauge set
    axial: AxialModes  #: every mode below its cutoff, classified, the axial ones picked


@dataclass(frozen=True)
class CertifiedRun:
    """A certified sequence and its finest level's solution."""

    frequencies: CertifiedFrequencies  #: the levels, values and error bars
    finest: FinestLevel  #: the finest level's mesh and modes


def _planes(source: SolidSource, options: CertifyOptions) -> tuple[str, ...]:
    """The mirror planes the levels of ``source`` are reduced by (none: solved whole)."""
    return source.mirror_planes if options.symmetry else ()


def _level(source: SolidSource, material: Material, h_mm: float, options: CertifyOptions,
           estimates: NDArray | None, cache_dir: str | Path | None,
           planes: tuple[str, ...]) -> tuple[CertifiedLevel, FinestLevel]:
    """One level at ``h_mm``: meshed (reduced by ``planes``), checked against the memory bound
    and solved; its axial values and its solution (on the mesh it was solved on)."""
    from chisel.geometry.graded_mesh import graded_mesh

    start = time.perf_counter()
    mesh = graded_mesh(source, h_mm=h_mm, grading=options.grading, cache_dir=cache_dir,
                       mirror_planes=planes)
    meshed = time.perf_counter()
    solution, volume = _solve(source, material, mesh, options, estimates)
    level = CertifiedLevel(h_mm=h_mm, dofs=solution.axial.modes.n_dofs,
                           axial_hz=solution.axial.axial_frequencies_hz,
                           mesh_seconds=meshed - start,
                           solve_seconds=time.perf_counter() - meshed, volume_rel_error=volume)
    return level, solution


def _solve(source: SolidSource, material: Material, mesh: TetMesh, options: CertifyOptions,
           estimates: NDArray | None) -> tuple[FinestLevel, float]:
    """(the solution on ``mesh``, its curved volume / CAD volume − 1), the memory bound
    checked on the mesh's real size first."""
    from chisel.fem3d.axial import find_axial_modes
    from chisel.fem3d.mesh import mesh_volume_m3, skfem_mesh
    from chisel.geometry.params import MM

    check_graded_mesh(mesh, bound_gb=options.max_memory_gb,
                      what=f"{source.label} at h = {mesh.info['h_mm']:.3g} mm",
                      advice="raise --h0-mm or --max-memory-gb")
    m = skfem_mesh(mesh)
    found = find_axial_modes(m, material, n_axial=options.n_axial, order=2,
                             estimates_hz=estimates, min_cutoff_hz=options.modes_below_hz)
    # the CAD volume recorded at meshing: building the solid here would load OpenCascade
    volume = mesh_volume_m3(m) / (mesh.info["cad_volume_mm3"] * MM**3) - 1.0
    return FinestLevel(mesh=mesh, axial=found), volume


def _whole(source: SolidSource, material: Material, level: FinestLevel,
           options: CertifyOptions, estimates: NDArray | None) -> FinestLevel:
    """The solution of ``level``'s mesh unfolded to the whole solid
    (:func:`chisel.geometry.symmetry.mirrored_mesh`): every mode below its cutoff, of every
    symmetry; ``level`` itself if it is whole.

    Raises
    ------
    ModalSolveError
        If the whole mesh's axial frequencies are not the reduced mesh's (the same discrete
        problem: they agree to the eigen solution's round-off).
    """
    from chisel.fem3d.modal import ModalSolveError
    from chisel.geometry.symmetry import mirrored_mesh, planes_of

    if not planes_of(level.mesh):
        return level
    whole, _ = _solve(source, material, mirrored_mesh(level.mesh), options, estimates)
    reduced, unfolded = level.axial.axial_frequencies_hz, whole.axial.axial_frequencies_hz
    mismatch = float(np.max(np.abs(unfolded / reduced - 1.0)))
    if not mismatch <= MIRROR_MATCH_REL:
        raise ModalSolveError(f"{source.label}: the whole mesh's axial frequencies "
                              f"{np.round(unfolded, 3).tolist()} Hz are not its reduced part's "
                              f"{np.round(reduced, 3).tolist()} Hz (off by {mismatch:.2g})")
    return whole


def _memory_stop(levels: list[CertifiedLevel], options: CertifyOptions,
                 unfolded: int) -> str | None:
    """Why the next level must not start (predicted memory of its solve, ``unfolded`` times
    its DOFs if it is the finest and solved whole), or None."""
    if len(levels) < 2:
        return None
    predicted = unfolded * levels[-1].dofs ** 2 / levels[-2].dofs
    need = solve_gb(int(predicted), 2)
    if need <= options.max_memory_gb:
        return None
    return (f"next level (h = {levels[-1].h_mm / H_RATIO:.3g} mm, ~{predicted:.0f} DOFs) would "
            f"need ~{need:.1f} GB > max_memory_gb = {options.max_memory_gb:g} GB")


def _sequence(source: SolidSource, material: Material, options: CertifyOptions,
              cache_dir: str | Path | None, estimates_hz: NDArray | None, *, whole: bool
              ) -> tuple[CertifiedFrequencies, FinestLevel, NDArray | None]:
    """The levels until the bars are met or a stop rule holds: (their values and bars, the
    finest level's solution on its (reduced) mesh, the estimates that level was given);
    ``whole``: the finest level will be solved whole again (the memory stop counts it)."""
    planes = _planes(source, options)
    unfolded = 2 ** len(planes) if whole else 1
    if options.symmetry and not planes:
        log.info("%s: no mirror plane x = 0 or y = 0 found on its B-rep; its levels are "
                 "solved whole", source.label)
    levels: list[CertifiedLevel] = []
    reason = f"max_levels = {options.max_levels} reached"
    finest, given = None, None
    while len(levels) < options.max_levels:
        stop = _memory_stop(levels, options, unfolded)
        if stop:
            reason = stop
            break
        h = options.h0_mm / H_RATIO ** len(levels)
        estimates = levels[-1].axial_hz if levels else estimates_hz
        finest = None  # the previous level's solution is not kept through the next one
        # a level's modes, bases and mesh sit in reference cycles that Python's collector
        # (triggered by object counts, not bytes) has not freed when the next level peaks
        gc.collect()
        try:
            level, finest = _level(source, material, h, options, estimates, cache_dir, planes)
        except MemoryBoundError as err:  # the mesh came out larger than predicted
            if len(levels) < 3:
                raise
            reason, given = str(err), levels[-2].axial_hz
            finest = _level(source, material, levels[-1].h_mm, options, given, cache_dir,
                            planes)[1]  # the last level, solved again
            break
        given = estimates
        levels.append(level)
        log.info("level %d: h = %.3g mm, %d DOFs, axial %s Hz", len(levels), h,
                 level.dofs, np.round(level.axial_hz, 2).tolist())
        if len(levels) >= options.min_levels:
            result = estimate(tuple(levels), options.rtol, reason, planes)
            if result.converged:
                return result, finest, given
    if len(levels) < 3 or finest is None:
        raise ValueError(f"{source.label}: only {len(levels)} certified levels fit ({reason}); "
                         "an error bar needs 3: raise --max-memory-gb or --h0-mm")
    return estimate(tuple(levels), options.rtol, reason, planes), finest, given


def certify_frequencies(source: SolidSource, *, options: CertifyOptions = CertifyOptions(),
                        cache_dir: str | Path | None = None,
                        estimates_hz: NDArray[np.float64] | None = None
                        ) -> CertifiedFrequencies:
    """The certified axial frequencies of ``source`` and their error bars, as
    :func:`certify_axial` gives them, without the finest level's whole solution."""
    return _sequence(source, Material.from_params(source.params), options, cache_dir,
                     estimates_hz, whole=False)[0]


def certify_axial(source: SolidSource, *, options: CertifyOptions = CertifyOptions(),
                  cache_dir: str | Path | None = None,
                  estimates_hz: NDArray[np.float64] | None = None) -> CertifiedRun:
    """Refine graded curved P2 levels of ``source`` until each axial frequency's error is
    ≤ ``rtol``.

    Parameters
    ----------
    source : the solid (its parameters give the material)
    options : the sequence and its stop rules
    cache_dir : mesh cache directory (default ``$CHISEL_CACHE``)
    estimates_hz : rough axial frequencies for the first level's cutoff [Hz] (e.g. the 1D
        rod's); the later levels use the level before

    Returns
    -------
    CertifiedRun
        ``frequencies.converged`` False with ``stop_reason`` when the memory bound or
        ``max_levels`` stopped it first; ``finest``: the last level's whole mesh and modes
        (a reduced sequence's finest mesh unfolded and solved again, with the estimates
        that level was given).
    """
    material = Material.from_params(source.params)
    frequencies, finest, given = _sequence(source, material, options, cache_dir, estimates_hz,
                                           whole=True)
    gc.collect()
    return CertifiedRun(frequencies=frequencies,
                        finest=_whole(source, material, finest, options, given))


def single_level(source: SolidSource, *, h_mm: float,
                 options: CertifyOptions = CertifyOptions(),
                 estimates_hz: NDArray[np.float64] | None = None,
                 cache_dir: str | Path | None = None) -> FinestLevel:
    """One graded curved P2 level of ``source`` at ``h_mm`` [mm] (no error bar), meshed and
    solved as the finest level of ``options``' sequence (its grading, ``n_axial``,
    ``modes_below_hz``, its reduced mesh unfolded): the whole solid's modes."""
    from chisel.geometry.graded_mesh import graded_mesh
    from chisel.geometry.symmetry import mirrored_mesh

    material = Material.from_params(source.params)
    mesh = graded_mesh(source, h_mm=h_mm, grading=options.grading, cache_dir=cache_dir,
                       mirror_planes=_planes(source, options))
    return _solve(source, material, mirrored_mesh(mesh), options, estimates_hz)[0]


def solve_axial(source: SolidSource, *, options: CertifyOptions, h_mm: float | None = None,
                estimates_hz: NDArray[np.float64] | None = None,
                cache_dir: str | Path | None = None
                ) -> tuple[FinestLevel, CertifiedFrequencies | None]:
    """The certified sequence of ``options`` (its finest level, its values and bars) or, with
    ``h_mm`` [mm], one level of it with no error bar (None)."""
    if h_mm is not None:
        return single_level(source, h_mm=h_mm, options=options, estimates_hz=estimates_hz,
                            cache_dir=cache_dir), None
    run = certify_axial(source, options=options, cache_dir=cache_dir, estimates_hz=estimates_hz)
    return run.finest, run.frequencies
