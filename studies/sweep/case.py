r"""One case of a sweep: a pure function of the chisel, its solid kind and the options.

For chisel ``p`` and solid ``kind`` the case computes

* the paper's 15-element rod (4/4/4/3; one section of 15 for the uniform cylinder) and the
  converged rod (:func:`chisel.fem1d.converged_rod`: elements of at most
  :data:`chisel.fem1d.FINE_ELEMENT_LENGTH`), each with its first ``n_axial`` frequencies, by
  :func:`chisel.fem1d.rod_modes`;
* the mass ρ ∫A(z) dz of the solid's nominal area law;
* with the informed rod, its first ``n_axial`` frequencies
  (:func:`chisel.studies.informed.informed_hz`: the solid's slices and its regions'
  compliances from their caches, computed on a miss);
* with 3D, the first ``n_axial`` axial frequencies certified on graded curved P2 levels
  (:func:`chisel.studies.convergence.certified.certify_axial`, from ``h_mm`` until every error
  bar is below ``rtol``; the inertia count proving no mode was missed on each level), their
  error bars, the gaps f_15 / f_3D − 1, f_conv / f_3D − 1 (and f_informed / f_3D − 1), and
  each axial mode's nearest
  non-axial neighbour on the finest level (kind, frequency and gap f_nb / f_ax − 1);
* the damping ratios ξ = α/2ω + βω/2 of every model's axial modes under the given Rayleigh law
  (:class:`chisel.damping.RayleighCoefficients`).

A case never raises: an invalid chisel, a CAD or mesh failure or a solver failure makes a
``failed`` :class:`CaseResult` carrying the error text. :func:`run_chunk` is what a Dask worker
(or the serial loop) runs: plain data in, plain data out, BLAS/MKL on one thread.
"""

from __future__ import annotations

import math
import os
import socket
import time
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass, field, fields
from typing import TYPE_CHECKING, Any

import numpy as np
from chisel.damping import RayleighCoefficients
from chisel.fem1d import Rod, rod_modes
from chisel.fem1d.rods import nominal_rod, paper_rod
from chisel.geometry import ChiselParams, variant_profile
from chisel.studies.informed import InformedOptions
from chisel.studies.steps import step_key
from chisel.studies.sweep.spec import SweepSpec

if TYPE_CHECKING:
    from chisel.fem3d.axial import AxialModes

UNDAMPED = RayleighCoefficients(0.0, 0.0)  #: α = β = 0
#: Modules whose source a case result depends on (part of its key).
CODE = ("chisel.geometry", "chisel.fem1d", "chisel.fem3d", "chisel.damping",
        "chisel.studies.informed", "chisel.studies.sweep.case")


@dataclass(frozen=True, kw_only=True)
class CaseOptions:
    """What a case computes besides its chisel (all part of the key, except ``cache_dir``)."""

    n_axial: int = 4  #: axial modes per model
    run_3d: bool = False  #: also solve the 3D model
    h_mm: float = SweepSpec.h_mm  #: 3D: the coarsest certified level [mm]
    rtol: float = SweepSpec.rtol  #: 3D: the certified sequence's request [-]
    damping: RayleighCoefficients = UNDAMPED  #: the Rayleigh law for the damping ratios
    cache_dir: str | None = None  #: mesh cache (default: ``$CHISEL_CACHE``); not in the key
    run_informed: bool = False  #: also the informed rod
    informed: InformedOptions = field(default_factory=InformedOptions)  #: its region solves

    def key_inputs(self) -> dict[str, Any]:
        """The options that change the result."""
        out = {"n_axial": self.n_axial, "run_3d": self.run_3d,
               "damping": [self.damping.alpha, self.damping.beta]}
        if self.run_3d:
            out.update(h_mm=self.h_mm, rtol=self.rtol)
        if self.run_informed:
            out.update(informed=asdict(self.informed))
        return out


def case_key(params: Mapping[str, Any], kind: str, options: CaseOptions, *,
             code: str | None = None) -> str:
    """The content hash of a case: its chisel, kind, options and the source of :data:`CODE`.

    ``code`` is ``code_version(*CODE)`` if the caller has it (a sweep hashes it once).
    """
    inputs = {"params": dict(params), "kind": kind, "options": options.key_inputs()}
    return step_key("sweep-case", inputs, CODE, version=code)


_VECTORS = ("f15_hz", "f1d_hz", "xi_15", "xi_1d", "f3d_hz", "f3d_error_hz", "gap15_rel",
            "gap1d_rel", "xi_3d", "neighbour_hz", "neighbour_gap_rel", "f_informed_hz",
            "xi_informed", "gap_informed_rel")


@dataclass(frozen=True, kw_only=True)
class CaseResult:
    """Everything a case records (frequencies [Hz], gaps and ratios [-], mass [kg])."""

    key: str  #: content hash (see :func:`case_key`)
    index: int  #: position in the design
    values: Mapping[str, Any]  #: the swept values
    status: str  #: ``"ok"`` or ``"failed"``
    error: str = ""  #: the failure, one line
    seconds: float = 0.0  #: wall time of the case [s]
    cpu_seconds: float = 0.0  #: CPU time of its process meanwhile [s] (wall − CPU: waiting)
    worker: str = ""  #: host:pid that ran it
    mass_kg: float = math.nan  #: ρ ∫A dz of the solid [kg]
    f15_hz: tuple[float, ...] = ()  #: paper's 15-element rod, (n_axial,)
    f1d_hz: tuple[float, ...] = ()  #: converged rod, (n_axial,)
    xi_15: tuple[float, ...] = ()  #: Rayleigh ξ of the 15-element rod's modes
    xi_1d: tuple[float, ...] = ()  #: Rayleigh ξ of the converged rod's modes
    dofs_3d: int = 0  #: free DOFs of the 3D model (0: not run)
    f3d_hz: tuple[float, ...] = ()  #: 3D axial frequencies
    f3d_error_hz: tuple[float, ...] = ()  #: their certified error bounds
    gap15_rel: tuple[float, ...] = ()  #: f_15 / f_3D − 1
    gap1d_rel: tuple[float, ...] = ()  #: f_conv / f_3D − 1
    xi_3d: tuple[float, ...] = ()  #: Rayleigh ξ of the 3D axial modes
    neighbour_kind: tuple[str, ...] = ()  #: nearest non-axial 3D mode's kind, per axial mode
    neighbour_hz: tuple[float, ...] = ()  #: its frequency
    neighbour_gap_rel: tuple[float, ...] = ()  #: f_nb / f_ax − 1
    f_informed_hz: tuple[float, ...] = ()  #: the informed rod (empty: not run)
    xi_informed: tuple[float, ...] = ()  #: Rayleigh ξ of its modes
    gap_informed_rel: tuple[float, ...] = ()  #: f_informed / f_3D − 1
    info: Mapping[str, Any] = field(default_factory=dict)  #: 3D timings

    def to_dict(self) -> dict[str, Any]:
        """Plain data (the cache entry; NaN becomes null in its JSON)."""
        out = {f.name: getattr(self, f.name) for f in fields(self)}
        return out | {"values": dict(self.values), "info": dict(self.info)}

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> CaseResult:
        """The inverse of :meth:`to_dict`."""
        out = dict(data)
        for name in _VECTORS:
            out[name] = tuple(math.nan if v is None else float(v) for v in out.get(name, ()))
        out["neighbour_kind"] = tuple(out.get("neighbour_kind", ()))
        out["mass_kg"] = math.nan if out.get("mass_kg") is None else out["mass_kg"]
        return cls(**out)

    def row(self, n_axial: int) -> dict[str, Any]:
        """One flat table row: scalars, the swept values, each vector as columns ``name_k``."""
        row: dict[str, Any] = {"index": self.index, "key": self.key, "status": self.status,
                               "error": self.error, "seconds": self.seconds,
                               "cpu_seconds": self.cpu_seconds,
                               "worker": self.worker, "mass_kg": self.mass_kg,
                               "dofs_3d": self.dofs_3d}
        row |= {name: value for name, value in self.values.items()}
        for name in (*_VECTORS, "neighbour_kind"):
            vec = getattr(self, name)
            for k in range(n_axial):
                empty = "" if name == "neighbour_kind" else math.nan
                row[f"{name}_{k + 1}"] = vec[k] if k < len(vec) else empty
        return row


def case_rods(p: ChiselParams, kind: str) -> tuple[Rod, Rod]:
    """The paper's 15-element rod and the converged rod of solid ``kind``'s nominal law."""
    return paper_rod(p, kind), nominal_rod(p, kind)


def _nearest_neighbours(axial: AxialModes) -> tuple[tuple[str, ...], np.ndarray]:
    """Kind and index of each axial mode's nearest non-axial mode (below or above)."""
    f = axial.modes.frequencies_hz
    kinds, index = [], []
    for i, pair in enumerate(axial.neighbours):
        fa = f[axial.axial[i]]
        near = min((k for k in pair if k is not None), key=lambda k: abs(f[k] - fa))
        kinds.append(axial.classes.kinds[near])
        index.append(near)
    return tuple(kinds), np.asarray(index)


def solve_3d(p: ChiselParams, kind: str, options: CaseOptions,
             estimates_hz: np.ndarray) -> dict[str, Any]:
    """The 3D part of a case: certified axial frequencies and bars, neighbours, DOFs."""
    from chisel.geometry.source import parametric_source
    from chisel.studies.convergence.certified import CertifyOptions, certify_axial

    start = time.perf_counter()
    certify = CertifyOptions(h0_mm=options.h_mm, rtol=options.rtol, n_axial=options.n_axial)
    run = certify_axial(parametric_source(p, kind), options=certify,
                        cache_dir=options.cache_dir, estimates_hz=estimates_hz)
    f3, finest = run.frequencies.frequencies_hz, run.finest.axial
    kinds, near = _nearest_neighbours(finest)
    fn = finest.modes.frequencies_hz[near]
    return {"dofs_3d": finest.modes.n_dofs, "f3d_hz": f3,
            "f3d_error_hz": run.frequencies.errors_hz, "neighbour_kind": kinds,
            "neighbour_hz": fn, "neighbour_gap_rel": fn / f3 - 1,
            "info": {"levels": len(run.frequencies.levels), "converged": run.frequencies.converged,
                     "seconds": time.perf_counter() - start}}


def compute_case(p: ChiselParams, kind: str, options: CaseOptions) -> dict[str, Any]:
    """The numbers of one case (raises on failure; :func:`run_case` records it)."""
    rod15, rod1d = case_rods(p, kind)
    f15 = rod_modes(rod15, options.n_axial).frequencies_hz
    f1d = rod_modes(rod1d, options.n_axial).frequencies_hz
    law = options.damping
    out: dict[str, Any] = {
        "mass_kg": p.density_kg_m3 * variant_profile(p, kind).volume(),
        "f15_hz": f15, "f1d_hz": f1d, "xi_15": law.damping_ratios(2 * math.pi * f15),
        "xi_1d": law.damping_ratios(2 * math.pi * f1d)}
    if options.run_informed:
        from chisel.geometry.source import parametric_source
        from chisel.studies.informed import informed_hz

        fi = informed_hz(parametric_source(p, kind, cache_dir=options.cache_dir),
                         n_modes=options.n_axial, options=options.informed,
                         cache_dir=options.cache_dir)
        out |= {"f_informed_hz": fi, "xi_informed": law.damping_ratios(2 * math.pi * fi)}
    if options.run_3d:
        three = solve_3d(p, kind, options, f1d)
        f3 = three["f3d_hz"]
        three |= {"gap15_rel": f15 / f3 - 1, "gap1d_rel": f1d / f3 - 1,
                  "xi_3d": law.damping_ratios(2 * math.pi * f3)}
        if options.run_informed:
            three["gap_informed_rel"] = np.asarray(out["f_informed_hz"]) / f3 - 1
        out |= three
    return {k: tuple(float(x) for x in v) if isinstance(v, np.ndarray) else v
            for k, v in out.items()}


def run_case(case: Mapping[str, Any], options: CaseOptions) -> CaseResult:
    """Run one case given as data ``{index, key, values, params, kind}``; never raises."""
    start, cpu = time.perf_counter(), time.process_time()
    common = {"key": case["key"], "index": case["index"], "values": case["values"],
              "worker": f"{socket.gethostname()}:{os.getpid()}"}
    try:
        numbers = compute_case(ChiselParams(**case["params"]), case["kind"], options)
        status, error = "ok", ""
    except Exception as err:  # any failure of this case is its result; the sweep goes on
        numbers, status = {}, "failed"
        error = f"{type(err).__name__}: {err}".replace("\n", " ")
    return CaseResult(**common, status=status, error=error,
                      seconds=time.perf_counter() - start,
                      cpu_seconds=time.process_time() - cpu, **numbers)


def run_chunk(cases: Sequence[Mapping[str, Any]], options: CaseOptions) -> list[dict[str, Any]]:
    """Run ``cases`` one after the other with BLAS/MKL on one thread; results as JSON data."""
    from threadpoolctl import threadpool_limits

    with threadpool_limits(limits=1):
        return [run_case(c, options).to_dict() for c in cases]
