r"""The paper's area assumptions measured on the drawing-faithful chisel.

Every rod here is the converged one (about 1 mm elements, :func:`chisel.fem1d.converged_rod`),
so its discretisation drops out. The reference is the rod with the paper's *nominal* areas of
this chisel (20 % off the upper shank, the sharp hexagon from across flats, the tip linear from
the ram to edge width × thickness); each assumption is then replaced, section by section, by
the areas sliced on the B-rep of the drawing-faithful solid
(:func:`chisel.geometry.slicing.sliced_profile`), and finally all of them together:

* δ_i = f_i/f_nominal − 1 per mode; share of the 1D–3D gap (f_i − f_nom)/(f_3D − f_nom);
* interaction = δ_all − Σ_i δ_i (the assumptions do not act alone: replacing one changes the
  mode shapes the others act on); it is stated with the bound
  :data:`INTERACTION_SHARE` · Σ_i |δ_i|;
* remainder = f_3D/f_all − 1: what the areas do not explain, set beside the 3D effects the
  error-budget solids isolate (uniform cylinder: lateral inertia and clamp; stepped cylinder:
  the flow of stress round the steps);
* the grooved shank's real mean area reduction against the assumed one, the real tip area law
  against the linear one, and the mass of the rods against the CAD mass.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any

import numpy as np
from chisel.fem1d import converged_rod, rod_modes
from chisel.fem1d.sliced import rod_mass_kg
from chisel.geometry import ChiselParams, chisel_sections
from chisel.geometry.slicing import SlicedProfile
from chisel.studies.compare import hybrid_profile

#: Assumption of each nominal section, as the paper applies it to a drawing.
ASSUMPTIONS = {"upper_shank": "channels remove 20 % of the shank",
               "lower_shank": "the lower shank a plain cylinder of the shank diameter",
               "ram": "hexagon area from the across-flats size (sharp corners)",
               "tip": "tip area linear from the ram hexagon to edge width x thickness"}
#: The individual effects add up to the joint one within this share of Σ|δ_i| (the interaction
#: is second order in the area changes; on the default drawing it measured 0.4-1.2 %).
INTERACTION_SHARE = 0.05
TIP_FRACTIONS = (0.0, 0.25, 0.5, 0.75, 1.0)  #: tip heights (fraction of its length) reported


@dataclass(frozen=True, kw_only=True)
class AssumptionEffect:
    """One assumption replaced by the areas sliced on the solid."""

    section: str  #: nominal section, or ``all``
    assumption: str  #: what the paper assumes there
    f1d_hz: tuple[float, ...]  #: converged rod with that section sliced [Hz]
    rel_change: tuple[float, ...]  #: f / f_nominal − 1
    share_of_gap: tuple[float, ...] | None  #: (f − f_nom) / (f_3D − f_nom); None without 3D


@dataclass(frozen=True, kw_only=True)
class ShankAreas:
    """The grooved shank: the assumed area reduction against the real one."""

    assumed_reduction: float  #: ``channel_area_reduction``
    real_mean_reduction: float  #: 1 − mean A / A_shank over the nominal upper shank
    grooved_length_m: float  #: impact face to the lowest groove end [m]
    grooved_mean_reduction: float  #: 1 − mean A / A_shank over that length
    max_reduction: float  #: largest reduction in any slice (where the grooves overlap)


@dataclass(frozen=True, kw_only=True)
class TipLaw:
    """The tip's real area law against the linear one, at :data:`TIP_FRACTIONS`."""

    fractions: tuple[float, ...]  #: height / tip length (0: the edge)
    linear_m2: tuple[float, ...]  #: nominal linear law [m^2]
    real_m2: tuple[float, ...]  #: sliced [m^2]
    mean_linear_m2: float  #: mean of the linear law [m^2]
    mean_real_m2: float  #: mean of the sliced law [m^2]


@dataclass(frozen=True, kw_only=True)
class AreaMeasurement:
    """The paper's area assumptions, measured (module docstring)."""

    f1d_nominal_hz: tuple[float, ...]  #: converged rod, nominal areas [Hz]
    f3d_hz: tuple[float, ...] | None  #: 3D axial frequencies of the drawing solid [Hz]
    effects: tuple[AssumptionEffect, ...]  #: one assumption at a time
    together: AssumptionEffect  #: every section sliced
    interaction_rel: tuple[float, ...]  #: δ_all − Σ δ_i
    interaction_bound_rel: tuple[float, ...]  #: INTERACTION_SHARE · Σ_i |δ_i|
    remainder_rel: tuple[float, ...] | None  #: f_3D / f_all − 1 (3D effects)
    three_d_effects: dict[str, tuple[float, ...]]  #: error-budget solids: 3D/1D − 1 increments
    shank: ShankAreas
    tip: TipLaw
    mass_kg: dict[str, float]  #: ``cad``, ``rod_sliced``, ``rod_nominal``

    def to_dict(self) -> dict[str, Any]:
        """Plain fields for JSON."""
        return asdict(self)


def _effect(section: str, assumption: str, f: np.ndarray, base: np.ndarray,
            f3d: np.ndarray | None) -> AssumptionEffect:
    share = None if f3d is None else tuple(((f - base) / (f3d - base)).tolist())
    return AssumptionEffect(section=section, assumption=assumption, f1d_hz=tuple(f.tolist()),
                            rel_change=tuple((f / base - 1.0).tolist()), share_of_gap=share)


def shank_areas(p: ChiselParams, sliced: SlicedProfile) -> ShankAreas:
    """Mean and largest area reduction of the grooved shank (module docstring)."""
    from chisel.geometry.drawing import grooves

    upper = chisel_sections(p)[0]
    plain = chisel_sections(p)[1].area_top
    low = min(g.z_bottom for g in grooves(p)) * 1e-3
    z = np.linspace(low, upper.z_top, 2001)[1:-1]
    return ShankAreas(
        assumed_reduction=p.channel_area_reduction,
        real_mean_reduction=1.0 - sliced.profile.mean_area(upper.z_bottom, upper.z_top) / plain,
        grooved_length_m=upper.z_top - low,
        grooved_mean_reduction=1.0 - sliced.profile.mean_area(low, upper.z_top) / plain,
        max_reduction=float(1.0 - sliced.profile.area(z).min() / plain))


def tip_law(p: ChiselParams, sliced: SlicedProfile) -> TipLaw:
    """The sliced tip A(z) against the nominal linear law at :data:`TIP_FRACTIONS`."""
    tip = chisel_sections(p)[3]
    inset = 1e-7  # stay inside the tip at its ends (the ram above has its own area)
    z = np.clip(np.array(TIP_FRACTIONS) * tip.length, inset, tip.length - inset)
    linear = tip.area_bottom + (tip.area_top - tip.area_bottom) * z / tip.length
    return TipLaw(fractions=TIP_FRACTIONS, linear_m2=tuple(linear.tolist()),
                  real_m2=tuple(sliced.profile.area(z).tolist()),
                  mean_linear_m2=0.5 * (tip.area_bottom + tip.area_top),
                  mean_real_m2=sliced.profile.mean_area(0.0, tip.length))


def measure_area_assumptions(p: ChiselParams, sliced: SlicedProfile, *, n_modes: int = 4,
                             f3d_hz: np.ndarray | None = None,
                             three_d_effects: dict[str, tuple[float, ...]] | None = None
                             ) -> AreaMeasurement:
    """Measure each area assumption of the paper on ``sliced`` (the drawing solid's A(z))."""
    f3d = None if f3d_hz is None else np.asarray(f3d_hz, float)[:n_modes]
    base_rod = converged_rod(p)
    base = rod_modes(base_rod, n_modes).frequencies_hz
    effects = []
    for name, assumption in ASSUMPTIONS.items():
        f = rod_modes(converged_rod(p, profile=hybrid_profile(p, sliced.profile, [name])), n_modes)
        effects.append(_effect(name, assumption, f.frequencies_hz, base, f3d))
    all_rod = converged_rod(p, profile=hybrid_profile(p, sliced.profile, list(ASSUMPTIONS)))
    f_all = rod_modes(all_rod, n_modes).frequencies_hz
    together = _effect("all", "every section's area sliced on the solid", f_all, base, f3d)
    deltas = [np.array(e.rel_change) for e in effects]
    interaction = np.array(together.rel_change) - sum(deltas)
    return AreaMeasurement(
        f1d_nominal_hz=tuple(base.tolist()),
        f3d_hz=None if f3d is None else tuple(f3d.tolist()),
        effects=tuple(effects), together=together,
        interaction_rel=tuple(interaction.tolist()),
        interaction_bound_rel=tuple((INTERACTION_SHARE * sum(np.abs(d) for d in deltas)).tolist()),
        remainder_rel=None if f3d is None else tuple((f3d / f_all - 1.0).tolist()),
        three_d_effects=dict(three_d_effects or {}),
        shank=shank_areas(p, sliced), tip=tip_law(p, sliced),
        mass_kg={"cad": p.density_kg_m3 * sliced.volume_m3,
                 "rod_sliced": rod_mass_kg(all_rod), "rod_nominal": rod_mass_kg(base_rod)})
