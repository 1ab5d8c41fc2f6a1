"""The end-to-end study (``chisel study``): every model on one solid source.

One study for every source (:class:`~chisel.geometry.source.SolidSource`, parametric or STEP);
the steps a source cannot answer are not run, and the source's ``limits`` say why. Each step
is cached by :class:`chisel.studies.steps.StepCache` (keyed on the inputs it uses and its code),
so an interrupted study resumes where it stopped:

1. ``paper`` (the chisel's solids): the paper's Tables 1, 2, 4, eq. 5.3/5.4 and Fig. 6
   (:mod:`chisel.studies.paper`);
2. ``converge-1d``: the paper's 4/4/4/3 rod with its element counts doubled (the chisel's
   solids) or the sliced rod's 16 mm elements halved (:mod:`chisel.studies.convergence.rod`);
3. ``compare``: the rods against the certified 3D solid: frequencies with error bars, MAC, the
   area assumptions, the damping law, the error budget (:mod:`chisel.studies.compare`), and the
   finest level's modes to render;
4. ``gauge-3d`` (the chisel's solids): the Fig. 6 3D panel, quarter-bridge records of a centred
   and an eccentric blow on the finest level's mesh (:mod:`chisel.studies.measurement`);
5. ``method-checks`` (``--method-checks``): the nested uniform P1/P2 refinement of one base mesh
   and the faceting sweep over base sizes (:mod:`chisel.studies.convergence.nested`);
6. renders of the axial and the first bending modes, a GIF and the ParaView collection, and
   the figures (:mod:`chisel.studies.report.figures`).

:func:`run_study` returns a :class:`StudyResult`; its ``to_dict()`` is ``results.json`` and the
report (:mod:`chisel.studies.report`) is rendered from the same typed result.
"""

from __future__ import annotations

import logging
import time
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import Any

from chisel.geometry import ChiselParams
from chisel.geometry.source import Capability, SolidSource, SourceDescription
from chisel.studies.compare import BUDGET_H0_MM, BUDGET_RTOL, STUDY_RTOL, CompareOptions
from chisel.studies.comparison import Comparison
from chisel.studies.convergence.certified import CertifyOptions, FinestLevel
from chisel.studies.convergence.nested import Convergence3DResult, Sweep3DOptions
from chisel.studies.convergence.richardson import ConvergenceResult
from chisel.studies.damping_law import DampingLawOptions
from chisel.studies.informed import InformedOptions
from chisel.studies.measurement import Measurement3D, Simulate3DOptions
from chisel.studies.paper import PaperResult
from chisel.studies.report.figures import Figures, RenderedModes
from chisel.studies.report.output import context
from chisel.studies.report.render import RenderSet
from chisel.studies.steps import StepCache, StepCost, source_inputs

log = logging.getLogger(__name__)

CODE_1D = ("chisel.geometry", "chisel.fem1d", "chisel.damping", "chisel.studies.paper",
           "chisel.studies.convergence")
CODE_3D = ("chisel.geometry", "chisel.fem1d", "chisel.fem3d", "chisel.damping",
           "chisel.studies.compare", "chisel.studies.comparison", "chisel.studies.areas",
           "chisel.studies.informed",
           "chisel.studies.budget", "chisel.studies.convergence", "chisel.studies.numerics",
           "chisel.studies.damping_law", "chisel.studies.report.render",
           "chisel.studies.report.modeset", "chisel.studies.study")
CODE_GAUGE = ("chisel.geometry", "chisel.fem1d", "chisel.fem3d", "chisel.damping",
              "chisel.studies.measurement", "chisel.studies.damping_law", "chisel.studies.paper")


#: The quick study's informed rod: slabs at 4 mm (the drawing's regions in ~13 s instead of
#: ~60 s at 2.12 mm; its frequencies 0.02 % higher)
QUICK_INFORMED = InformedOptions(solid_h_mm=4.0)


@dataclass(frozen=True, kw_only=True)
class StudyOptions:
    """Settings of one study run (``--quick`` picks the coarse preset)."""

    quick: bool = False  #: coarse settings (the test suite's)
    n_axial: int = 4  #: axial modes compared and rendered
    n_bending: int = 4  #: bending modes rendered
    levels_1d: int = 7  #: 1D convergence levels
    #: the certified 3D sequence (its ``n_axial`` is the study's)
    certify: CertifyOptions = field(default_factory=lambda: CertifyOptions(rtol=STUDY_RTOL))
    budget: bool = True  #: error budget on the simpler solids
    budget_rtol: float = BUDGET_RTOL  #: the budget solids' request [-]
    budget_h0_mm: float = BUDGET_H0_MM  #: the budget solids' coarsest level [mm]
    method_checks: bool = False  #: the nested refinement and the faceting sweep
    conv_h_mm: float = 6.0  #: method checks: base mesh of the nested refinement [mm]
    conv_levels: int = 2  #: method checks: refinement levels (P2; P1 gets one more)
    base_h_mm: tuple[float, ...] = (6.0, 4.5, 3.0)  #: method checks: faceting sweep sizes [mm]
    gif: bool = True  #: animate the first axial mode
    mesh_cache: str | None = None  #: mesh cache directory (None: the mesher's default)
    damping: DampingLawOptions = field(default_factory=DampingLawOptions)  #: the damping law
    #: Fig. 6 3D panel: 3D modes kept in the gauge record [Hz]
    gauge_cutoff_hz: float = Simulate3DOptions.cutoff_hz
    #: bound of the certified levels [GB] (None: half the memory the machine has available when
    #: the study runs; only a given bound is part of the steps' keys)
    max_memory_gb: float | None = None
    #: the informed rod's region solves (None: no informed rod)
    informed: InformedOptions | None = field(default_factory=InformedOptions)

    def __post_init__(self) -> None:
        for name, low in (("n_axial", 1), ("levels_1d", 3), ("conv_levels", 1), ("n_bending", 0)):
            if getattr(self, name) < low:
                raise ValueError(f"{name} must be >= {low}, got {getattr(self, name)}")
        self.compare_options(1.0)  # its own checks, before any step

    @classmethod
    def preset(cls, *, quick: bool, **values: Any) -> StudyOptions:
        """The full study, or the quick one (coarse certified levels, short sweeps)."""
        if quick:
            values = {"certify": CertifyOptions(rtol=1e-2, h0_mm=12.0), "n_bending": 2,
                      "levels_1d": 5, "gauge_cutoff_hz": 30e3, "budget": False, "gif": False,
                      "informed": QUICK_INFORMED, **values}
        return cls(quick=quick, **values)

    def memory_bound_gb(self) -> float:
        """The bound of the certified levels [GB]: the given one, or the machine's."""
        from chisel.studies.memory import memory_bound

        return memory_bound(self.max_memory_gb)

    def compare_options(self, bound_gb: float, *, gauge: bool = False) -> CompareOptions:
        """The comparison these options ask for, its levels bounded by ``bound_gb`` [GB]; with
        ``gauge``, its levels also solve the modes of the gauge record (its cutoff)."""
        certify = replace(self.certify, max_memory_gb=bound_gb,
                          modes_below_hz=self.gauge_cutoff_hz if gauge else 0.0)
        return CompareOptions(n_axial=self.n_axial, certify=certify,
                              budget=self.budget, budget_rtol=self.budget_rtol,
                              budget_h0_mm=self.budget_h0_mm,
                              damping=self.damping, mesh_cache=self.mesh_cache,
                              informed=self.informed)

    def sweep_options(self) -> Sweep3DOptions:
        """The method checks' settings."""
        return Sweep3DOptions(h_mm=self.conv_h_mm, levels=self.conv_levels + 1,
                              n_axial=self.n_axial, base_h_mm=self.base_h_mm,
                              max_memory_gb=self.memory_bound_gb(),
                              mesh_cache=self.mesh_cache)


@dataclass(frozen=True, kw_only=True)
class StudyMeta:
    """How the study ran."""

    options: StudyOptions  #: its settings
    params: ChiselParams  #: the parameters (the material; a parametric solid's dimensions)
    seconds: float  #: wall time [s]
    steps_computed: tuple[str, ...]  #: steps run now
    steps_loaded: tuple[str, ...]  #: steps loaded from the cache
    costs: tuple[StepCost, ...] = ()  #: what each step took, and writing the pictures

    def to_dict(self) -> dict[str, Any]:
        """JSON form (the parameters and options are in the context block)."""
        return {"quick": self.options.quick, "seconds": self.seconds,
                "steps_computed": list(self.steps_computed),
                "steps_loaded": list(self.steps_loaded),
                "costs": [c.to_dict() for c in self.costs]}


@dataclass(frozen=True, kw_only=True)
class BesidePaper:
    """One mode of a chisel's sliced rod beside the paper's Table 1 (a design change)."""

    mode: int  #: axial mode number
    f1d_hz: float  #: this chisel's sliced rod [Hz]
    paper_hz: float  #: the paper's Table 1 [Hz]

    @property
    def rel_diff(self) -> float:
        """f(this chisel) / f(paper) − 1 [-]."""
        return self.f1d_hz / self.paper_hz - 1.0

    def to_dict(self) -> dict[str, Any]:
        """JSON form."""
        return asdict(self) | {"rel_diff": self.rel_diff}


def beside_paper(comparison: Comparison) -> tuple[BesidePaper, ...]:
    """The sliced rod of ``comparison`` beside the paper's Table 1, mode by mode."""
    from chisel.studies.comparison import RodName
    from chisel.studies.paper import PAPER

    f = comparison.rod_hz(RodName.SLICED)
    return tuple(BesidePaper(mode=k + 1, f1d_hz=float(x), paper_hz=float(y))
                 for k, (x, y) in enumerate(zip(f, PAPER["table1_hz"], strict=False)))


@dataclass(frozen=True, kw_only=True)
class StudyResult:
    """Everything the study computed and wrote: the one source of results.json and the report."""

    meta: StudyMeta  #: settings, timing, cache use
    source: SourceDescription  #: the solid and what it cannot answer
    paper: PaperResult | None  #: the paper reproduced (None: not for this source)
    #: without the paper's rod, the sliced rod beside the paper's Table 1 (else empty)
    beside_paper: tuple[BesidePaper, ...]
    convergence_1d: ConvergenceResult  #: the rod refined
    compare: Comparison  #: the rods against the certified 3D solid
    gauge_3d: tuple[Measurement3D, ...] | None  #: Fig. 6 3D panel (None: not for this source)
    method_checks: Convergence3DResult | None  #: nested refinement, faceting (None: not run)
    renders: RenderedModes  #: the mode pictures written
    figures: Figures  #: the matplotlib figures written

    def to_dict(self) -> dict[str, Any]:
        """The ``results.json`` object, after the context block (tool, parameters, options)."""
        return context(self.meta.params, self.meta.options) | {
            "meta": self.meta.to_dict(), "source": self.source.to_dict(),
            "paper": None if self.paper is None else self.paper.to_dict(),
            "beside_paper": [x.to_dict() for x in self.beside_paper],
            "convergence_1d": self.convergence_1d.to_dict(),
            "compare": self.compare.to_dict(),
            "gauge_3d": None if self.gauge_3d is None else [m.to_dict() for m in self.gauge_3d],
            "method_checks": None if self.method_checks is None
            else self.method_checks.to_dict(),
            "renders": self.renders.to_dict(), "figures": self.figures.to_dict()}


def _compare(source: SolidSource, options: StudyOptions,
             finest: list[FinestLevel]) -> tuple[Comparison, RenderSet]:
    """The comparison and the modes to render; its finest level is appended to ``finest``."""
    from chisel.studies.compare import compare_with_modes
    from chisel.studies.report.render import pick_modes

    gauge = source.supports(Capability.GAUGE_3D)
    comparison, level = compare_with_modes(
        source, options.compare_options(options.memory_bound_gb(), gauge=gauge))
    finest.append(level)
    renders = pick_modes(level.mesh, level.axial, n_axial=options.n_axial,
                         n_bending=options.n_bending)
    return comparison, renders


def _gauge_3d(source: SolidSource, options: StudyOptions, comparison: Comparison,
              finest: list[FinestLevel]) -> tuple[Measurement3D, ...]:
    """The Fig. 6 3D panel's records on the modes of the comparison's finest level: those
    this run computed (``finest``), or the level solved again as it was."""
    from chisel.studies.compare import finest_again
    from chisel.studies.measurement import SolvedSolid, panel_records

    log.info("3D gauge records (Fig. 6 3D panel)")
    level = finest[0] if finest else finest_again(
        source, options.compare_options(options.memory_bound_gb(), gauge=True), comparison)
    o = Simulate3DOptions(h_mm=comparison.mesh.h_mm, cutoff_hz=options.gauge_cutoff_hz,
                          check_cutoff=False, duration=4e-3, cache_dir=options.mesh_cache)
    return panel_records(source, o, options.damping, solved=SolvedSolid.from_axial(level.axial))


def _convergence_1d(source: SolidSource, options: StudyOptions) -> ConvergenceResult:
    from chisel.studies.convergence.rod import convergence_1d, sliced_convergence

    if source.supports(Capability.PAPER):
        return convergence_1d(source.params, levels=options.levels_1d, n_modes=options.n_axial)
    return sliced_convergence(source, levels=options.levels_1d, n_modes=options.n_axial)


def step_inputs(source: SolidSource, options: StudyOptions) -> dict[str, dict]:
    """What each step depends on (its cache key's inputs), by step name.

    The 1D steps do not see the Poisson ratio or any 3D option; the comparison sees the
    solid, the material and its own options only.
    """
    rod = source_inputs(source, rod=True)
    solid = source_inputs(source)
    gauge = source.supports(Capability.GAUGE_3D)
    compare = (asdict(options.compare_options(1.0, gauge=gauge))
               | {"max_memory_gb": options.max_memory_gb})
    return {
        "paper": rod,
        "converge-1d": {**rod, "levels": options.levels_1d, "n_axial": options.n_axial},
        "compare": {**solid, "compare": compare, "n_bending": options.n_bending},
        "gauge-3d": {**solid, "compare": compare, "cutoff_hz": options.gauge_cutoff_hz,
                     "damping": asdict(options.damping)},
    }


def run_study(source: SolidSource, options: StudyOptions, *, cache: StepCache,
              out: Path) -> StudyResult:
    """Run every step the source supports (cached) and write the renders and figures."""
    from chisel.studies.convergence.nested import convergence_3d
    from chisel.studies.paper import reproduce_paper
    from chisel.studies.report.figures import write_figures, write_renders

    start = time.perf_counter()
    inputs = step_inputs(source, options)
    paper = cache.run("paper", lambda: reproduce_paper(source.params), inputs=inputs["paper"],
                      code=CODE_1D)[0] if source.supports(Capability.PAPER) else None
    conv1d, _ = cache.run("converge-1d", lambda: _convergence_1d(source, options),
                          inputs=inputs["converge-1d"], code=CODE_1D)
    finest: list[FinestLevel] = []  # the compare step's finest level, if computed now
    (comparison, renders), _ = cache.run("compare", lambda: _compare(source, options, finest),
                                         inputs=inputs["compare"], code=CODE_3D)
    gauge = None
    if source.supports(Capability.GAUGE_3D):
        gauge, _ = cache.run("gauge-3d", lambda: _gauge_3d(source, options, comparison, finest),
                             inputs=inputs["gauge-3d"], code=CODE_GAUGE)
    finest.clear()
    checks = None
    if options.method_checks:
        with cache.timed("method-checks"):
            checks = convergence_3d(source, options.sweep_options(), cache=cache)
    with cache.timed("pictures"):
        pictures = write_renders(renders, out, gif=options.gif)
        figures = write_figures(source, paper=paper, conv1d=conv1d,
                                comparison=comparison, gauge=gauge, out=out)
    meta = StudyMeta(options=options, params=source.params,
                     seconds=time.perf_counter() - start,
                     steps_computed=tuple(cache.computed), steps_loaded=tuple(cache.loaded),
                     costs=tuple(cache.costs))
    return StudyResult(meta=meta, source=source.describe(), paper=paper,
                       beside_paper=() if paper is not None else beside_paper(comparison),
                       convergence_1d=conv1d,
                       compare=comparison, gauge_3d=gauge, method_checks=checks,
                       renders=pictures, figures=figures)
