r"""3D convergence: nested refinement of one base mesh, and a sweep over base-mesh sizes.

pytetwild meshes are neither nested nor reproducible, so the 3D study has two parts, reported
separately:

* **discretisation error** (:func:`refinement_sweep`): one cached base mesh refined
  uniformly (:func:`chisel.geometry.refine.refine_tetmesh`, each tet into 8 at its edge
  midpoints), so the levels are nested, h halves exactly and the faceted surface stays
  fixed; Richardson extrapolation (:func:`.richardson.analyse`) gives the converged
  frequencies *of that faceted solid*. P1 and P2.
* **geometry (faceting) error** (:func:`geometry_sweep`): independent meshes at several base
  sizes, P2 on each; the discretisation part, scaled from the refinement sweep as
  (h/h₀)^p, is removed, leaving the effect of faceting the curved faces (shown next to each
  mesh's volume error against the exact solid).

Theory: for a smooth eigenfunction the eigenvalue error of degree-p tetrahedra is O(h^{2p})
(P1: 2, P2: 4), verified on a clamped square prism with ν = 0, whose axial modes are exactly
u = (0, 0, sin((2n−1)πz/2L)). With ν > 0 the clamp is singular where the fixed end face
meets the free lateral face (u ~ r^λ, λ < 1, Williams 1952): both orders then fall towards 2λ
(about 1 measured), which is what the chisel's sweep shows.

Memory. Before each level the DOFs are predicted exactly from the mesh counts
(:func:`chisel.geometry.refine.predicted_counts`) and the peak memory estimated by
:func:`chisel.studies.memory.solve_gb`; a level above the bound is not started and the sweep
reports why.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass

import numpy as np
from chisel.fem3d.forms import Material
from chisel.geometry.refine import mean_edge_mm, mesh_digest, predicted_dofs, refined
from chisel.geometry.source import SolidSource
from chisel.geometry.tetmesh import TetMesh
from chisel.studies.convergence.richardson import ConvergenceResult, analyse
from chisel.studies.memory import BASE_GB, DEFAULT_MAX_MEMORY_GB, solve_gb
from chisel.studies.steps import StepCache, source_inputs
from numpy.typing import NDArray

log = logging.getLogger(__name__)

CODE = ("chisel.geometry", "chisel.fem3d", "chisel.studies.convergence.richardson",
        "chisel.studies.convergence.nested", "chisel.geometry.refine")  #: step code


@dataclass(frozen=True)
class LevelModes:
    """What one level of a sweep keeps: its DOFs and the axial frequencies."""

    dofs: int  #: free DOFs
    axial_hz: NDArray[np.float64]  #: first n axial frequencies [Hz], (n_axial,)


def solve_axial(mesh: TetMesh, material: Material, *, order: int, n_axial: int,
                estimates_hz: Sequence[float] | None = None) -> LevelModes:
    """The first ``n_axial`` axial frequencies of the clamped ``mesh`` (fem3d, verified count)."""
    from chisel.fem3d.axial import find_axial_modes

    found = find_axial_modes(mesh, material, n_axial=n_axial, order=order,
                             estimates_hz=estimates_hz)
    return LevelModes(dofs=found.modes.n_dofs, axial_hz=found.axial_frequencies_hz)


def check_memory(base: TetMesh, *, order: int, levels: int, max_memory_gb: float) -> int:
    """How many of ``levels`` fit under ``max_memory_gb``; raises if fewer than two would."""
    fits = 0
    for k in range(levels):
        if solve_gb(predicted_dofs(base, k, order), order) > max_memory_gb:
            break
        fits += 1
    if fits < 2:
        need = solve_gb(predicted_dofs(base, 1, order), order)
        raise ValueError(
            f"max_memory_gb = {max_memory_gb:g} GB allows {fits} level(s) of the P{order} "
            f"sweep; two are needed (level 1 is estimated at {need:.2f} GB): raise the bound "
            "or use a coarser base mesh (--h-mm)"
        )
    return fits


def _stopped(base: TetMesh, *, order: int, fits: int, levels: int, bound: float) -> str:
    """Why a sweep ran ``fits`` of ``levels`` levels ("" if it ran them all)."""
    if fits == levels:
        return ""
    dofs = predicted_dofs(base, fits, order)
    return (f"level {fits} (P{order}, {dofs} DOFs) would need "
            f"~{solve_gb(dofs, order):.1f} GB > max_memory_gb = {bound:g} GB; "
            "not started")


def refinement_sweep(
    base: TetMesh,
    material: Material,
    *,
    order: int,
    levels: int = 3,
    n_axial: int = 4,
    max_memory_gb: float = DEFAULT_MAX_MEMORY_GB,
    cache: StepCache | None = None,
    inputs: dict | None = None,
    estimates_hz: Sequence[float] | None = None,
    assumed_rate: NDArray[np.float64] | None = None,
) -> ConvergenceResult:
    """Axial frequencies on ``base`` refined 0 … levels−1 times with P``order`` tets.

    Levels whose estimated memory exceeds ``max_memory_gb`` are not run (``result.stopped``
    says why); with ``cache`` each level is a step keyed on ``inputs`` (the base mesh's
    identity) and the level, so an interrupted sweep resumes. ``assumed_rate`` (a convergence
    rate per mode) extrapolates a two-level sweep (``assumed_order`` of
    :func:`.richardson.analyse`).
    """
    fits = check_memory(base, order=order, levels=levels, max_memory_gb=max_memory_gb)
    task = f"3D P{order} refinement"
    runs: list[LevelModes] = []
    for k in range(fits):
        log.info("level %d/%d: %d DOFs", k + 1, fits, predicted_dofs(base, k, order),
                 extra={"progress": (task, k, fits)})

        def compute(k: int = k) -> LevelModes:
            return solve_axial(refined(base, k), material, order=order, n_axial=n_axial,
                               estimates_hz=estimates_hz)

        step = {**(inputs or {}), "order": order, "level": k, "n_axial": n_axial,
                "material": asdict(material)}
        runs.append(compute() if cache is None else
                    cache.run(f"conv3d-p{order}-level{k}", compute, inputs=step, code=CODE)[0])
    log.info("done", extra={"progress": (task, fits, fits)})
    h0 = mean_edge_mm(base) * 1e-3
    return analyse(
        model=f"3d-p{order}", level_labels=[f"h/{2**k}" for k in range(fits)],
        dofs=[r.dofs for r in runs], h=[h0 / 2**k for k in range(fits)],
        frequencies_hz=np.array([r.axial_hz for r in runs]), theory_order=2.0 * order,
        stopped=_stopped(base, order=order, fits=fits, levels=levels, bound=max_memory_gb),
        assumed_order=assumed_rate,
        notes=(f"nested uniform refinement of one base mesh (mean edge {h0 * 1e3:.2f} mm): "
               "the faceted surface is fixed, so this is the discretisation error alone",))


@dataclass(frozen=True, kw_only=True)
class GeometrySweepResult:
    """P2 axial frequencies on independent meshes of several base sizes (faceting error)."""

    h_mm: NDArray[np.float64]  #: target base sizes [mm], coarse to fine, (n_meshes,)
    dofs: NDArray[np.int64]  #: free DOFs per mesh, (n_meshes,)
    volume_rel_error: NDArray[np.float64]  #: mesh volume / exact solid − 1 [-], (n_meshes,)
    frequencies_hz: NDArray[np.float64]  #: P2 axial frequencies [Hz], (n_meshes, n_axial)
    discretisation_rel: NDArray[np.float64]  #: P2 error scaled from the refinement sweep
    geometry_rel: NDArray[np.float64]  #: corrected f vs the finest mesh's corrected f [-]

    def to_dict(self) -> dict:
        """JSON-ready form."""
        return {"h_mm": self.h_mm, "dofs": self.dofs, "volume_rel_error": self.volume_rel_error,
                "frequencies_hz": self.frequencies_hz,
                "discretisation_rel": self.discretisation_rel,
                "geometry_rel": self.geometry_rel}


def scaled_discretisation(sweep: ConvergenceResult, h_mm: NDArray[np.float64], *,
                          base_h_mm: float, rate: NDArray[np.float64]) -> NDArray:
    """Level-0 relative error of ``sweep`` (base size ``base_h_mm``) scaled to ``h_mm``.

    e(h) = e(h₀)·(h/h₀)^p, with p the sweep's observed rate per mode, else ``rate``.
    """
    p = np.where(np.isfinite(sweep.observed_order), sweep.observed_order, rate)
    ratio = np.asarray(h_mm, float)[:, None] / base_h_mm
    return sweep.relative_errors[0][None, :] * ratio ** p[None, :]


def geometry_sweep(
    source: SolidSource,
    *,
    mesher: str,
    base_h_mm: Sequence[float],
    p2_sweep: ConvergenceResult,
    base_h_mm_of_sweep: float,
    rate: NDArray[np.float64],
    n_axial: int,
    cache: StepCache,
    mesh_cache: str | None = None,
    solved: Mapping[str, LevelModes] | None = None,
) -> GeometrySweepResult:
    """P2 on an independent mesh at each of ``base_h_mm``; the faceting part of the error.

    ``solved`` maps :func:`~chisel.geometry.refine.mesh_digest` of meshes already solved with
    P2 and the same ``n_axial`` (the refinement sweep's base) to their result, which is reused
    instead of solving the same mesh again. ``rate``: the convergence rate per mode scaling the
    P2 discretisation error where the P2 sweep observed none.
    """
    from chisel.fem3d.forms import Material
    from chisel.geometry.mesh import mesh_solid

    sizes = np.sort(np.asarray(base_h_mm, float))[::-1]
    material = Material.from_params(source.params)
    runs, volumes = [], []
    for i, h in enumerate(sizes):
        log.info("geometry sweep %d/%d: h = %g mm", i + 1, len(sizes), h,
                 extra={"progress": ("3D geometry sweep", i, len(sizes))})
        mesh = mesh_solid(source, h_mm=float(h), mesher=mesher, cache_dir=mesh_cache)
        volumes.append(mesh.volume_mm3() / mesh.info["cad_volume_mm3"] - 1.0)
        known = (solved or {}).get(mesh_digest(mesh))
        if known is not None:
            runs.append(known)
            continue
        inputs = {**source_inputs(source), "mesher": mesher, "h_mm": h, "n_axial": n_axial}
        runs.append(cache.run(
            "geometry-p2", lambda mesh=mesh: solve_axial(mesh, material, order=2,
                                                          n_axial=n_axial),
            inputs=inputs, code=CODE)[0])
    f = np.array([r.axial_hz for r in runs])
    disc = scaled_discretisation(p2_sweep, sizes, base_h_mm=base_h_mm_of_sweep, rate=rate)
    corrected = f / (1.0 + disc)
    return GeometrySweepResult(
        h_mm=sizes, dofs=np.array([r.dofs for r in runs]), volume_rel_error=np.array(volumes),
        frequencies_hz=f, discretisation_rel=disc, geometry_rel=corrected / corrected[-1] - 1.0)


@dataclass(frozen=True, kw_only=True)
class Sweep3DOptions:
    """Settings of ``chisel converge --model 3d`` (and the study's method checks)."""

    mesher: str = "pytetwild"  #: "pytetwild" or "gmsh"
    h_mm: float = 16.0  #: base mesh size of the refinement sweep [mm] (pytetwild: ~1800 nodes)
    orders: tuple[int, ...] = (1, 2)  #: element orders
    levels: int = 3  #: P1 refinement levels (0 … levels−1); P2 runs one fewer (8× the DOFs)
    n_axial: int = 4  #: axial modes followed
    base_h_mm: tuple[float, ...] = ()  #: base sizes of the geometry sweep [mm] (P2)
    max_memory_gb: float = DEFAULT_MAX_MEMORY_GB  #: per-solve memory bound [GB]
    mesh_cache: str | None = None  #: mesh cache directory (None: the mesher's default)

    def __post_init__(self) -> None:
        from chisel.geometry.mesh import check_request

        check_request(h_mm=self.h_mm, mesher=self.mesher)
        if not self.orders or any(o not in (1, 2) for o in self.orders):
            raise ValueError(f"orders must be a non-empty subset of (1, 2), got {self.orders}")
        if self.levels < 3 - (1 not in self.orders):
            raise ValueError(f"levels must be >= 3 (P2 runs levels − 1, and needs 2), got "
                             f"{self.levels}")
        if self.n_axial < 1:
            raise ValueError(f"n_axial must be >= 1, got {self.n_axial}")
        if any(not (h > 0 and math.isfinite(h)) for h in self.base_h_mm):
            raise ValueError(f"base_h_mm must hold sizes > 0 mm, got {self.base_h_mm}")
        if self.base_h_mm and 2 not in self.orders:
            raise ValueError("the geometry sweep (base_h_mm) needs order 2 in orders")
        if not self.max_memory_gb > BASE_GB:
            raise ValueError(f"max_memory_gb must be > {BASE_GB} GB, got "
                             f"{self.max_memory_gb}")

    def levels_of(self, order: int) -> int:
        """Refinement levels run for ``order``: ``levels`` for P1, one fewer for P2."""
        return self.levels - (order - 1)


@dataclass(frozen=True, kw_only=True)
class Convergence3DResult:
    """The refinement sweeps (one per order) of one solid and the optional geometry sweep."""

    solid: str  #: the solid refined (a variant kind, "clamped square prism")
    sweeps: tuple[ConvergenceResult, ...]  #: discretisation error, per order
    geometry: GeometrySweepResult | None = None  #: faceting error (P2), if run
    options: Sweep3DOptions | None = None  #: the settings used

    def to_dict(self) -> dict:
        """JSON-ready form (``options`` when set)."""
        out: dict = {"solid": self.solid}
        if self.options is not None:
            out["options"] = asdict(self.options)
        return out | {"sweeps": [s.to_dict() for s in self.sweeps],
                      "geometry": None if self.geometry is None else self.geometry.to_dict()}


def convergence_3d(source: SolidSource, options: Sweep3DOptions, *,
                   cache: StepCache) -> Convergence3DResult:
    """Refinement sweeps of ``source``'s base mesh, then the geometry sweep.

    Returns
    -------
    Convergence3DResult
    """
    from chisel.fem3d.forms import Material
    from chisel.geometry.mesh import mesh_solid

    material = Material.from_params(source.params)
    base = mesh_solid(source, h_mm=options.h_mm, mesher=options.mesher,
                      cache_dir=options.mesh_cache)
    for order in options.orders:  # fail before any solve if the bound is too tight
        check_memory(base, order=order, levels=options.levels_of(order),
                     max_memory_gb=options.max_memory_gb)
    inputs = {**source_inputs(source), "mesher": options.mesher, "h_mm": options.h_mm,
              "base_mesh": mesh_digest(base)}
    sweeps: list[ConvergenceResult] = []
    for order in sorted(options.orders):  # P1 first: its observed order extrapolates P2's
        assumed = sweeps[0].observed_order if sweeps else None
        sweeps.append(refinement_sweep(
            base, material, order=order, levels=options.levels_of(order),
            n_axial=options.n_axial, max_memory_gb=options.max_memory_gb, cache=cache,
            inputs=inputs, assumed_rate=assumed))
    geometry = None
    if options.base_h_mm:
        p2 = sweeps[-1]
        rate = sweeps[0].observed_order if len(sweeps) > 1 else np.full(p2.n_modes, 4.0)
        solved = {}
        if max(options.orders) == 2:
            solved[mesh_digest(base)] = LevelModes(dofs=int(p2.dofs[0]),
                                                   axial_hz=p2.frequencies_hz[0])
        geometry = geometry_sweep(source, mesher=options.mesher,
                                  base_h_mm=options.base_h_mm, p2_sweep=p2,
                                  base_h_mm_of_sweep=options.h_mm, rate=rate,
                                  n_axial=options.n_axial, cache=cache,
                                  mesh_cache=options.mesh_cache, solved=solved)
    return Convergence3DResult(solid=source.label, sweeps=tuple(sweeps), geometry=geometry,
                               options=options)
