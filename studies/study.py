"""The default end-to-end study (``chisel study``): every model on the default chisel.

Steps, each cached by :class:`chisel.studies.steps.StepCache` (keyed on the inputs it uses and its
code), so an interrupted study resumes where it stopped:

1. ``paper``: the paper's Tables 1, 2, 4, eq. 5.3/5.4 and Fig. 6 (:mod:`chisel.studies.paper`);
2. ``converge-1d``: the rod from 4/4/4/3 elements doubled upward (:mod:`.convergence`);
3. ``compare``: the 3D solid (P2) against the rod: frequencies, MAC, area assumptions,
   damping (:mod:`chisel.studies.compare`), keeping the vertex shapes of the modes to render;
4. ``converge-3d``: the chisel's base mesh refined (P1, P2; discretisation error) and, in the
   full study, meshes of several base sizes (faceting error) (:mod:`chisel.studies.convergence.nested`);
   with ``--quick`` the order check on a clamped square prism instead;
5. renders of the axial and the first bending modes, a GIF and a VTU (:mod:`chisel.studies.report.render`).

:func:`run_study` returns a :class:`StudyResult`; its ``to_dict()`` is ``results.json`` and the
report (:mod:`chisel.studies.report`) is rendered from the same typed result.
"""

from __future__ import annotations

import logging
import time
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from chisel.geometry import ChiselParams
from chisel.geometry.mesh import DEFAULT_H_MM
from chisel.geometry.refine import mesh_digest
from chisel.geometry.solids import DEFAULT_KIND
from chisel.studies.comparison import Comparison
from chisel.studies.convergence.nested import Convergence3DResult, LevelModes, Sweep3DOptions
from chisel.studies.convergence.richardson import ConvergenceResult
from chisel.studies.damping_law import DampingLawOptions
from chisel.studies.paper import PaperResult
from chisel.studies.report.figures import Figures, RenderedModes
from chisel.studies.report.output import context
from chisel.studies.report.render import RenderSet, pick_modes
from chisel.studies.steps import ROD_EXCLUDED, StepCache, param_subset

if TYPE_CHECKING:
    from chisel.studies.measurement import Measurement3D

log = logging.getLogger(__name__)

STUDY_RTOL = 5e-4  #: the certified step's request: every axial error bar ≤ 0.05 %
CODE_1D = ("chisel.geometry.params", "chisel.geometry.sections", "chisel.fem1d",
           "chisel.damping", "chisel.studies.paper", "chisel.studies.convergence.richardson")
CODE_3D = ("chisel.geometry", "chisel.fem1d", "chisel.fem3d", "chisel.damping",
           "chisel.studies.compare", "chisel.studies.comparison", "chisel.studies.budget",
           "chisel.studies.numerics", "chisel.studies.paper", "chisel.studies.report.render",
           "chisel.studies.report.modeset",
           "chisel.studies.study")
CODE_GAUGE = ("chisel.geometry", "chisel.fem1d", "chisel.fem3d", "chisel.damping",
              "chisel.studies.measurement", "chisel.studies.damping_law", "chisel.studies.paper")


@dataclass(frozen=True, kw_only=True)
class StudyOptions:
    """Settings of one study run (``--quick`` picks the coarse preset)."""

    quick: bool = False  #: coarse settings (test suite, < 2 min)
    h_mm: float = DEFAULT_H_MM  #: chisel mesh size of the 1D-vs-3D comparison [mm]
    mesher: str = "pytetwild"  #: mesher of the chisel meshes
    n_axial: int = 4  #: axial modes compared and rendered
    n_bending: int = 4  #: bending modes rendered
    levels_1d: int = 7  #: 1D convergence levels (4/4/4/3 × 2^k)
    conv_h_mm: float = 6.0  #: base mesh of the 3D refinement sweep [mm]
    conv_levels: int = 2  #: 3D refinement levels (P2; P1 gets one more)
    base_h_mm: tuple[float, ...] = (6.0, 4.5, 3.0)  #: geometry sweep base sizes [mm]
    budget: bool = True  #: error budget on the simpler solids
    #: per-solve memory bound of the 3D sweeps [GB]: the drawing's P2 sweep needs ~7 GB at its
    #: second level (base h = 6 mm, ~600k DOFs), and a study needs two levels
    max_memory_gb: float = 8.0
    gif: bool = True  #: animate the first axial mode
    mesh_cache: str | None = None  #: mesh cache directory (None: the mesher's default)
    damping: DampingLawOptions = field(default_factory=DampingLawOptions)  #: the damping law
    gauge_cutoff_hz: float = 60e3  #: Fig. 6 3D panel: 3D modes kept in the gauge record [Hz]

    def __post_init__(self) -> None:
        from chisel.geometry.mesh import check_request

        check_request(h_mm=self.h_mm, kind=DEFAULT_KIND, mesher=self.mesher)
        for name in ("n_axial", "levels_1d", "conv_levels"):
            if getattr(self, name) < (3 if name == "levels_1d" else 1):
                raise ValueError(f"{name} must be >= {3 if name == 'levels_1d' else 1}, "
                                 f"got {getattr(self, name)}")
        if self.n_bending < 0:
            raise ValueError(f"n_bending must be >= 0, got {self.n_bending}")

    @classmethod
    def preset(cls, *, quick: bool, **values: Any) -> StudyOptions:
        """The full study, or the quick one (coarse mesh, short sweeps, prism order check)."""
        if quick:
            values = {"h_mm": 6.0, "n_bending": 2, "levels_1d": 5, "conv_levels": 3,
                      "gauge_cutoff_hz": 30e3,
                      "base_h_mm": (), "budget": False, "gif": False, **values}
        return cls(quick=quick, **values)


@dataclass(frozen=True, kw_only=True)
class StudyMeta:
    """How the study ran."""

    options: StudyOptions  #: its settings
    params: ChiselParams  #: the chisel
    seconds: float  #: wall time [s]
    steps_computed: tuple[str, ...]  #: steps run now
    steps_loaded: tuple[str, ...]  #: steps loaded from the cache

    def to_dict(self) -> dict[str, Any]:
        """JSON form (the parameters and options are in the context block)."""
        return {"quick": self.options.quick, "seconds": self.seconds,
                "steps_computed": list(self.steps_computed),
                "steps_loaded": list(self.steps_loaded)}


@dataclass(frozen=True, kw_only=True)
class StudyResult:
    """Everything the study computed and wrote: the one source of results.json and the report."""

    meta: StudyMeta  #: settings, timing, cache use
    paper: PaperResult  #: the paper reproduced
    convergence_1d: ConvergenceResult  #: the rod from the paper's counts doubled upward
    compare: Comparison  #: the 1D-vs-3D comparison
    convergence_3d: Convergence3DResult  #: 3D refinement (the prism check with ``--quick``)
    renders: RenderedModes  #: the mode pictures written
    figures: Figures  #: the matplotlib figures written
    gauge_3d: tuple[Measurement3D, ...] = ()  #: Fig. 6 3D panel: centred, eccentric records
    certified: Any = None  #: :class:`.certify3d.CertifiedComparison` (None with ``--quick``)

    def to_dict(self) -> dict[str, Any]:
        """The ``results.json`` object, after the context block (tool, parameters, options)."""
        return context(self.meta.params, self.meta.options) | {
                "meta": self.meta.to_dict(), "paper": self.paper.to_dict(),
                "convergence_1d": self.convergence_1d.to_dict(),
                "compare": self.compare.to_dict(),
                "convergence_3d": self.convergence_3d.to_dict(),
                "renders": self.renders.to_dict(), "figures": self.figures.to_dict(),
                "gauge_3d": [m.to_dict() for m in self.gauge_3d],
                "certified": None if self.certified is None else self.certified.to_dict()}


def _compare(params: ChiselParams, options: StudyOptions) -> tuple[Comparison, RenderSet]:
    from chisel.geometry.mesh import mesh_solid
    from chisel.studies.compare import compare_with_modes

    log.info("meshing the chisel at h = %g mm", options.h_mm,
             extra={"progress": ("1D vs 3D", 0, 2)})
    mesh = mesh_solid(params, h_mm=options.h_mm, mesher=options.mesher,
                      cache_dir=options.mesh_cache)
    log.info("3D modes and the comparison", extra={"progress": ("1D vs 3D", 1, 2)})
    comparison, axial = compare_with_modes(params, mesh=mesh, h_mm=options.h_mm,
                                           n_axial=options.n_axial, budget=options.budget,
                                           cache_dir=options.mesh_cache,
                                           damping=options.damping)
    log.info("comparison done", extra={"progress": ("1D vs 3D", 2, 2)})
    renders = pick_modes(mesh, axial, n_axial=options.n_axial, n_bending=options.n_bending)
    comparison = replace(comparison, mesh=replace(comparison.mesh, digest=mesh_digest(mesh)))
    return comparison, renders


def _gauge_3d(params: ChiselParams, options: StudyOptions) -> tuple[Measurement3D, ...]:
    """The Fig. 6 3D panel's records: quarter bridge, centred and 1 mm eccentric."""
    from chisel.studies.measurement import Simulate3DOptions, panel_records

    log.info("3D gauge records (Fig. 6 3D panel)")
    o = Simulate3DOptions(h_mm=options.h_mm, mesher=options.mesher,
                          cutoff_hz=options.gauge_cutoff_hz, check_cutoff=False,
                          duration=4e-3, cache_dir=options.mesh_cache)
    return panel_records(params, o, options.damping)


def _solved_p2(comparison: Comparison) -> dict[str, LevelModes]:
    """The comparison's P2 solve as a result the 3D geometry sweep can reuse, by mesh digest."""
    return {comparison.mesh.digest: LevelModes(dofs=comparison.mesh.dofs,
                                               axial_hz=comparison.f3d_hz, kinds=())}


def prism_check(*, side_mm: float, length_mm: float, material: Any, options: StudyOptions,
                cache: StepCache) -> Convergence3DResult:
    """P1/P2 refinement of a clamped square prism of ``side_mm`` and ``length_mm`` [mm]."""
    from chisel.fem3d.mesh import box_tet_mesh
    from chisel.studies.convergence.nested import refinement_sweep

    prism = box_tet_mesh(width_mm=side_mm, depth_mm=side_mm, length_mm=length_mm,
                         cells=(1, 1, 8))
    inputs = {"prism_side_mm": side_mm, "length_mm": length_mm, "cells": 8}
    sweeps = [refinement_sweep(prism, material, order=o, levels=options.conv_levels + 2 - o,
                               n_axial=2, max_memory_gb=options.max_memory_gb, cache=cache,
                               inputs=inputs) for o in (1, 2)]
    return Convergence3DResult(solid="clamped square prism", sweeps=tuple(sweeps),
                               side_mm=side_mm, length_mm=length_mm)


def _prism_check(params: ChiselParams, options: StudyOptions,
                 cache: StepCache) -> Convergence3DResult:
    """The prism check with the chisel's length and shank area."""
    from chisel.fem3d.forms import Material
    from chisel.geometry.sections import chisel_sections

    side = float(np.sqrt(chisel_sections(params)[1].area_bottom)) * 1e3
    return prism_check(side_mm=side, length_mm=params.total_length_mm,
                       material=Material.from_params(params), options=options, cache=cache)


def _certified(params: ChiselParams, options: StudyOptions, cache: StepCache,
               comparison: Comparison) -> Any:
    """The certified 3D frequencies and gaps (:mod:`.certify3d`), cached as a step."""
    from chisel.studies.convergence.certified import CertifyOptions, certified_comparison

    o = CertifyOptions(rtol=STUDY_RTOL, n_axial=options.n_axial,
                       max_memory_gb=options.max_memory_gb or CertifyOptions().max_memory_gb)
    f1d = comparison.f1d_hz
    fine = np.array([a.f1d_fine_hz for a in comparison.axial])
    result, _ = cache.run(
        "certify-3d", lambda: certified_comparison(params, f1d_paper_hz=f1d,
                                                   f1d_converged_hz=fine, options=o,
                                                   cache_dir=options.mesh_cache),
        inputs={"params": param_subset(params), "rtol": o.rtol, "n_axial": o.n_axial,
                "max_memory_gb": o.max_memory_gb, "f1d": f1d.tolist(), "fine": fine.tolist()},
        code=(*CODE_3D, "chisel.studies.convergence.certified"))
    return result


def sweep_options(options: StudyOptions) -> Sweep3DOptions:
    """The full study's 3D sweep settings (validated when the study starts)."""
    return Sweep3DOptions(kind=DEFAULT_KIND, mesher=options.mesher, h_mm=options.conv_h_mm,
                          orders=(1, 2), levels=options.conv_levels + 1,
                          n_axial=options.n_axial, base_h_mm=options.base_h_mm,
                          max_memory_gb=options.max_memory_gb, mesh_cache=options.mesh_cache)


def _converge_3d(params: ChiselParams, options: StudyOptions, cache: StepCache,
                 comparison: Comparison) -> Convergence3DResult:
    from chisel.studies.convergence.nested import convergence_3d

    if options.quick:
        return _prism_check(params, options, cache)
    return convergence_3d(params, sweep_options(options), cache=cache,
                          solved=_solved_p2(comparison))


def step_inputs(params: ChiselParams, options: StudyOptions) -> dict[str, dict]:
    """What each top-level step depends on (its cache key's inputs), by step name.

    The 1D steps do not see the Poisson ratio or any 3D option; the comparison sees every
    parameter and its own options only.
    """
    rod = {"params": param_subset(params, exclude=ROD_EXCLUDED)}
    damping = asdict(options.damping)
    return {
        "paper": rod,
        "converge-1d": {**rod, "levels": options.levels_1d},
        "compare": {"params": param_subset(params), "h_mm": options.h_mm,
                    "mesher": options.mesher, "n_axial": options.n_axial,
                    "n_bending": options.n_bending, "budget": options.budget,
                    "damping": damping},
        "gauge-3d": {"params": param_subset(params), "h_mm": options.h_mm,
                     "mesher": options.mesher, "cutoff_hz": options.gauge_cutoff_hz,
                     "damping": damping},
    }


def run_study(params: ChiselParams, options: StudyOptions, *, cache: StepCache,
              out: Path) -> StudyResult:
    """Run every step (cached) and write the renders and figures into ``out``."""
    from chisel.studies.convergence.richardson import convergence_1d
    from chisel.studies.paper import reproduce_paper
    from chisel.studies.report.figures import write_figures, write_gauge_figure, write_renders

    start = time.perf_counter()
    if not options.quick:
        sweep_options(options)  # bad 3D settings fail here, before any step
    inputs = step_inputs(params, options)
    paper, _ = cache.run("paper", lambda: reproduce_paper(params), inputs=inputs["paper"],
                         code=CODE_1D)
    conv1d, _ = cache.run("converge-1d",
                          lambda: convergence_1d(params, levels=options.levels_1d),
                          inputs=inputs["converge-1d"], code=CODE_1D)
    (comparison, renders), _ = cache.run("compare", lambda: _compare(params, options),
                                         inputs=inputs["compare"], code=CODE_3D)
    conv3d = _converge_3d(params, options, cache, comparison)
    certified = None if options.quick else _certified(params, options, cache, comparison)
    gauge, _ = cache.run("gauge-3d", lambda: _gauge_3d(params, options),
                         inputs=inputs["gauge-3d"], code=CODE_GAUGE)
    pictures = write_renders(renders, out, gif=options.gif)
    figures = replace(write_figures(paper, conv1d, conv3d, out),
                      fig6_3d=write_gauge_figure(gauge, out))
    meta = StudyMeta(options=options, params=params,
                     seconds=time.perf_counter() - start,
                     steps_computed=tuple(cache.computed), steps_loaded=tuple(cache.loaded))
    return StudyResult(meta=meta, paper=paper, convergence_1d=conv1d, compare=comparison,
                       convergence_3d=conv3d, renders=pictures, figures=figures,
                       gauge_3d=gauge, certified=certified)
