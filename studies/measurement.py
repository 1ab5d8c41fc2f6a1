"""The strain-gauge measurement simulated in 3D, with the 1D rod's gauge strain beside it.

:func:`simulate_3d` meshes the solid, solves every mode below twice the cutoff (inertia
count: none missed), applies one damping law to both models, and returns the bridge's record
(modes below the cutoff), the same record with the cutoff doubled (the truncation check), the
per-mode contributions at the gauge, and the 1D rod's gauge strain for the same half-sine
pulse and the same α, β, over the rod's modes below the same cutoff
(:func:`chisel.fem3d.response.modal_coordinates` on the rod's modes: one closed form for both).
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from chisel.fem3d.gauge import Bridge, GaugeSpec, bridge_vector
from chisel.fem3d.response import Impact, ModalResponse, default_duration, sample_times
from chisel.geometry import MM
from chisel.geometry.source import SolidSource
from chisel.studies.damping_law import DampingLaw, DampingLawOptions, resolve_damping
from numpy.typing import NDArray

if TYPE_CHECKING:
    from chisel.fem3d.axial import AxialModes
    from chisel.fem3d.classify import ModeClasses
    from chisel.fem3d.modal import Assembly, Modes3D

log = logging.getLogger(__name__)


@dataclass(frozen=True, kw_only=True)
class Simulate3DOptions:
    """Mesh, impact, gauge and record of a simulated 3D measurement (mm where typed)."""

    h_mm: float = 6.0  #: size of the graded curved P2 mesh [mm]
    cutoff_hz: float = 60e3  #: modes below this are kept [Hz]
    check_cutoff: bool = True  #: also solve up to 2 × cutoff and report the change
    duration: float = 2e-3  #: record length [s]
    sample_rate: float = 1e6  #: [Hz]
    impulse: float = 1e-2  #: J [N s]
    pulse: float | None = None  #: half-sine duration [s]; None: default_duration(cutoff)
    eccentric_mm: float = 0.0  #: striker offset from the axis [mm]
    tilt_deg: float = 0.0  #: striker tilt from the axis [deg]
    gauge_mm: tuple[float, float] = (3.0, 1.5)  #: foil grid length × width [mm]
    gauge_angle_deg: float = 90.0  #: outward normal of the gauge's flat [deg] (+y flat)
    bridge: Bridge = Bridge.QUARTER  #: quarter or half bridge
    cache_dir: Path | None = None  #: mesh cache
    #: refuse a mesh whose solve is estimated above this, after meshing [GB] (None: no check)
    max_memory_gb: float | None = None

    def __post_init__(self) -> None:
        if not self.h_mm > 0:
            raise ValueError(f"h_mm must be > 0 mm, got {self.h_mm}")
        for name in ("cutoff_hz", "duration", "sample_rate", "impulse"):
            if not getattr(self, name) > 0:
                raise ValueError(f"{name} must be > 0, got {getattr(self, name)}")
        if self.pulse is not None and not self.pulse > 0:
            raise ValueError(f"pulse duration must be > 0 s, got {self.pulse}")
        if len(self.gauge_mm) != 2 or not min(self.gauge_mm) > 0:
            raise ValueError(f"--gauge-mm needs length and width > 0 mm, got {self.gauge_mm}")
        Bridge(self.bridge)
        self.impact()  # eccentricity and tilt checked here, before any meshing

    def check_against(self, source: SolidSource) -> None:
        """Refuse a blow or a foil that cannot lie on ``source``, before any meshing (against
        the solid's envelope; the mesh's own faces are checked before the solve)."""
        reach = source.impact_radius_mm
        if self.eccentric_mm > reach:
            raise ValueError(f"--eccentric-mm {self.eccentric_mm:g} lies outside the impact "
                             f"face of {source.label} (it reaches at most {reach:.3g} mm from "
                             "the axis)")
        length, width = self.gauge_mm
        lo, hi = source.gauge_span_mm
        z = source.gauge_z_mm
        if z - length / 2.0 < lo or z + length / 2.0 > hi:
            raise ValueError(f"--gauge-mm {length:g} {width:g}: a {length:g} mm foil centred "
                             f"at z = {z:.4g} mm leaves the gauge's flat of {source.label} "
                             f"(z = {lo:.4g} to {hi:.4g} mm)")
        if width > 2.0 * source.radius_mm:
            raise ValueError(f"--gauge-mm {length:g} {width:g}: a {width:g} mm wide foil is "
                             f"wider than {source.label} ({2 * source.radius_mm:.3g} mm at most)")

    def impact(self) -> Impact:
        """The blow these options describe (offset and tilt toward the gauge's flat)."""
        return Impact(impulse=self.impulse, duration=self.pulse or default_duration(
            self.cutoff_hz), eccentricity=self.eccentric_mm * MM, tilt_deg=self.tilt_deg,
            direction_deg=self.gauge_angle_deg)

    def gauge(self, source: SolidSource) -> GaugeSpec:
        """The foil at the solid's gauge height."""
        return GaugeSpec(z=source.gauge_z_mm * MM, length=self.gauge_mm[0] * MM,
                         width=self.gauge_mm[1] * MM, angle_deg=self.gauge_angle_deg)


@dataclass(frozen=True)
class ModeContribution:
    """One 3D mode as the gauge sees it."""

    frequency_hz: float  #: undamped f [Hz]
    kind: str  #: axial, bending, torsional or mixed
    xi: float  #: ξ = α/(2ω) + βω/2 [-]
    amplitude: float  #: signed free-decay amplitude of its gauge strain at t = 0 [-]
    axial_energy_fraction: float  #: e_z [-]

    def to_dict(self) -> dict[str, Any]:
        """JSON row."""
        return dict(self.__dict__)


@dataclass(frozen=True)
class Measurement3D:
    """A simulated 3D gauge record and what made it."""

    time: NDArray[np.float64]  #: t [s], (n,)
    strain: NDArray[np.float64]  #: bridge output (strain of one gauge) [-], (n,)
    strain_doubled: NDArray[np.float64] | None  #: the same with 2 × cutoff [-], (n,)
    strain_1d: NDArray[np.float64]  #: 1D rod gauge strain, same pulse and α, β [-], (n,)
    modes: tuple[ModeContribution, ...]  #: every 3D mode below the cutoff
    damping: DampingLaw  #: the law applied to both models
    options: Simulate3DOptions  #: what was asked
    impact: Impact  #: the blow as applied
    mesh: dict[str, Any]  #: dofs, h, kind, mesher

    @property
    def strain_peak(self) -> float:
        """max |ε| of the 3D record [-]."""
        return float(np.abs(self.strain).max())

    @property
    def strain_1d_peak(self) -> float:
        """max |ε| of the rod's record [-]."""
        return float(np.abs(self.strain_1d).max())

    @property
    def bending_share(self) -> float:
        """Largest |bending amplitude| at the gauge over the largest |axial| one [-]."""
        axial = [abs(c.amplitude) for c in self.modes if c.kind == "axial"]
        bending = [abs(c.amplitude) for c in self.modes if c.kind == "bending"]
        return max(bending) / max(axial) if axial and bending else float("nan")

    @property
    def cutoff_change(self) -> float | None:
        """‖ε(f_c) − ε(2f_c)‖ / ‖ε(2f_c)‖ [-] (None if not checked)."""
        if self.strain_doubled is None:
            return None
        diff = np.linalg.norm(self.strain - self.strain_doubled)
        return float(diff / np.linalg.norm(self.strain_doubled))

    def to_dict(self) -> dict[str, Any]:
        """The ``chisel simulate --model 3d --json`` object."""
        o = self.options
        return {"model": "3d", "mesh": self.mesh,
                "damping": self.damping.to_dict(),
                "impact": {"impulse_n_s": self.impact.impulse, "pulse": "half-sine",
                           "pulse_duration_s": self.impact.duration,
                           "eccentric_mm": o.eccentric_mm, "tilt_deg": o.tilt_deg,
                           "direction_deg": self.impact.direction_deg},
                "gauge": {"length_mm": o.gauge_mm[0], "width_mm": o.gauge_mm[1],
                          "angle_deg": o.gauge_angle_deg, "bridge": str(Bridge(o.bridge))},
                "cutoff_hz": o.cutoff_hz,
                "cutoff_check": {"doubled_cutoff_hz": 2 * o.cutoff_hz,
                                 "rms_change": self.cutoff_change},
                "samples": len(self.time), "sample_rate_hz": o.sample_rate,
                "peak_strain": self.strain_peak, "peak_strain_1d": self.strain_1d_peak,
                "bending_share": self.bending_share,
                "modes": [m.to_dict() for m in self.modes]}


def rod_strain_same_pulse(source: SolidSource, damping: DampingLaw, impact: Impact,
                          t: NDArray[np.float64], cutoff_hz: float) -> NDArray[np.float64]:
    """The sliced rod's gauge strain for the same half-sine and α, β, modes below
    ``cutoff_hz`` (its 1 mm elements are converged far above any cutoff used here)."""
    from chisel.fem1d import rod_modes
    from chisel.fem1d.rods import source_sliced_rod
    from chisel.fem3d.response import modal_coordinates

    rod = source_sliced_rod(source)
    modes = rod_modes(rod)
    keep = modes.frequencies_hz < cutoff_hz
    eta = modal_coordinates(modes.omega[keep], modes.shapes[0, keep],
                            damping.coefficients, impact, t)
    return rod.gauge_strain(modes.shapes[:, keep]) @ eta


def _contributions(response: ModalResponse, classes: Any, row: NDArray) -> tuple:
    amp = response.output_amplitudes(row)
    xi = response.damping_ratios
    f = response.modes.frequencies_hz
    return tuple(ModeContribution(frequency_hz=float(f[k]), kind=classes.kinds[k],
                                  xi=float(xi[k]), amplitude=float(amp[k]),
                                  axial_energy_fraction=float(classes.axial_energy_fraction[k]))
                 for k in range(len(f)) if f[k] < response.cutoff_hz)


def _axial_omegas(classes: Any, omega: NDArray) -> tuple[float, float]:
    axial = [float(w) for w, k in zip(omega, classes.kinds, strict=True) if k == "axial"]
    if len(axial) < 2:
        raise ValueError("--xi needs two axial modes below the cutoff; raise --cutoff-hz")
    return axial[0], axial[1]


@dataclass(frozen=True)
class SolvedSolid:
    """The meshed, assembled solid with every mode below the top cutoff, classified."""

    assembly: Assembly  #: mesh, bases, K, M and clamp
    modes: Modes3D  #: every mode below ``top_hz``
    classes: ModeClasses  #: their classification
    top_hz: float  #: the cutoff solved to [Hz]

    @classmethod
    def from_axial(cls, axial: AxialModes) -> SolvedSolid:
        """The solid of an axial-mode search: every mode below its cutoff."""
        return cls(assembly=axial.modes.assembly, modes=axial.modes, classes=axial.classes,
                   top_hz=axial.cutoff_hz)


def solve_solid(source: SolidSource, options: Simulate3DOptions) -> SolvedSolid:
    """Mesh, assemble and solve every mode below the cutoff (2 × with the check)."""
    from chisel.fem3d import Material, assemble, classify_modes
    from chisel.fem3d.response import impact_load, modes_below
    from chisel.geometry.graded_mesh import graded_mesh
    from chisel.studies.memory import check_graded_mesh

    options.check_against(source)
    mesh = graded_mesh(source, h_mm=options.h_mm, cache_dir=options.cache_dir)
    if options.max_memory_gb is not None:
        check_graded_mesh(mesh, bound_gb=options.max_memory_gb,
                          what=f"{source.label} at --h-mm {options.h_mm:g}",
                          advice="raise --h-mm or --max-memory-gb")
    assembly = assemble(mesh, Material.from_params(source.params), order=2)
    impact_load(assembly, options.impact())  # the blow and the foil on the mesh's own
    bridge_vector(assembly.basis, options.gauge(source), options.bridge)  # faces, pre-solve
    top = options.cutoff_hz * (2.0 if options.check_cutoff else 1.0)
    modes = modes_below(assembly, top)
    return SolvedSolid(assembly=assembly, modes=modes, classes=classify_modes(modes),
                       top_hz=top)


def measure(source: SolidSource, solid: SolvedSolid, options: Simulate3DOptions,
            damping: DampingLawOptions) -> Measurement3D:
    """The gauge record of ``options`` on an already solved solid (modes up to its top)."""
    from chisel.fem3d.response import modal_response

    if options.cutoff_hz * (2.0 if options.check_cutoff else 1.0) > solid.top_hz * (1 + 1e-12):
        raise ValueError(f"cutoff {options.cutoff_hz} Hz needs modes above the {solid.top_hz} "
                         "Hz solved")
    impact, modes, classes = options.impact(), solid.modes, solid.classes
    law = resolve_damping(damping, lambda: _axial_omegas(classes, modes.omega))
    response = modal_response(modes, law.coefficients, impact, cutoff_hz=options.cutoff_hz)
    row = bridge_vector(solid.assembly.basis, options.gauge(source), options.bridge)
    t = sample_times(options.duration, options.sample_rate)
    log.info("modal sum: %d modes below %.0f Hz, %d samples",
             int((modes.frequencies_hz < options.cutoff_hz).sum()), options.cutoff_hz, len(t))
    top = 2 * options.cutoff_hz
    doubled = response.output(row, t, below_hz=top) if options.check_cutoff else None
    return Measurement3D(
        time=t, strain=response.output(row, t), strain_doubled=doubled,
        strain_1d=rod_strain_same_pulse(source, law, impact, t, options.cutoff_hz),
        modes=_contributions(response, classes, row), damping=law, options=options,
        impact=impact, mesh={"n_dofs": solid.assembly.n_dofs, "h_mm": options.h_mm,
                             "mesher": "gmsh, graded, curved", "order": 2,
                             "modes_solved": modes.n_modes,
                             "highest_hz": float(modes.frequencies_hz[-1])})


def simulate_3d(source: SolidSource, options: Simulate3DOptions,
                damping: DampingLawOptions) -> Measurement3D:
    """Simulate the gauge record of ``options`` on ``source`` (see module docstring)."""
    return measure(source, solve_solid(source, options), options, damping)


#: The study's Fig. 6 3D panel: a centred blow and one this far off the axis [mm].
PANEL_ECCENTRIC_MM = 1.0


def panel_records(source: SolidSource, options: Simulate3DOptions,
                  damping: DampingLawOptions, *, solved: SolvedSolid | None = None
                  ) -> tuple[Measurement3D, Measurement3D]:
    """The centred and the :data:`PANEL_ECCENTRIC_MM` eccentric quarter-bridge records on one
    solve (the study's Fig. 6 3D panel): ``solved`` (modes up to the cutoff at least), or the
    source solved at ``options.h_mm``."""
    solid = solve_solid(source, options) if solved is None else solved
    return tuple(measure(source, solid, replace(options, eccentric_mm=e), damping)
                 for e in (0.0, PANEL_ECCENTRIC_MM))
