r"""The paper's area assumptions measured on a parametric chisel's solid: the one area table.

Every rod here is converged (about 1 mm elements), so its discretisation drops out. The
reference is the rod with the paper's *nominal* areas of the chisel
(:func:`chisel.fem1d.rods.nominal_rod`: 20 % off the upper shank, the sharp hexagon from across
flats, the tip linear from the ram to edge width × thickness); each section's assumption is
then replaced by the areas sliced on the solid's B-rep (:attr:`SolidSource.sliced`), one
section at a time, and finally all of them together, which is the sliced rod of the comparison
(:func:`chisel.fem1d.rods.source_sliced_rod`):

* δ_i = f_i/f_nominal − 1 per mode; share of the 1D–3D gap (f_i − f_nom)/(f_3D − f_nom);
* interaction = δ_all − Σ_i δ_i (the assumptions do not act alone: replacing one changes the
  mode shapes the others act on); it is stated with the bound
  :data:`INTERACTION_SHARE` · Σ_i |δ_i|;
* remainder = f_3D/f_all − 1: what the areas do not explain (the 3D effects, which the
  error-budget solids isolate: :mod:`chisel.studies.budget`);
* the grooved shank's real mean area reduction against the assumed one, the real tip area law
  against the linear one, and the mass of the rods against the CAD mass.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np
from chisel.fem1d import converged_rod, rod_modes
from chisel.fem1d.rods import nominal_rod, source_sliced_rod
from chisel.fem1d.sliced import rod_mass_kg
from chisel.geometry import AreaProfile, ChiselParams, chisel_sections
from chisel.geometry.sections import nominal_profile
from chisel.geometry.slicing import SlicedProfile
from chisel.geometry.source import SolidSource

#: Assumption of each nominal section, as the paper applies it to a drawing.
ASSUMPTIONS = {"upper_shank": "channels remove 20 % of the shank",
               "lower_shank": "the lower shank a plain cylinder of the shank diameter",
               "ram": "hexagon area from the across-flats size (sharp corners)",
               "tip": "tip area linear from the ram hexagon to edge width x thickness"}
#: The individual effects add up to the joint one within this share of Σ|δ_i| (the interaction
#: is second order in the area changes; on the default drawing it measured 0.4-1.2 %).
INTERACTION_SHARE = 0.05
TIP_FRACTIONS = (0.0, 0.25, 0.5, 0.75, 1.0)  #: tip heights (fraction of its length) reported
_INSET = 1e-9  #: section ends are sampled this far inside [m] (areas jump at the ends)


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
    shank: ShankAreas
    tip: TipLaw
    mass_kg: dict[str, float]  #: ``cad``, ``rod_sliced``, ``rod_nominal``

    def to_dict(self) -> dict[str, Any]:
        """Plain fields for JSON."""
        return asdict(self)


def hybrid_profile(p: ChiselParams, measured: AreaProfile, sections: Sequence[str]) -> AreaProfile:
    """Nominal A(z), with the ``sections`` named taken from ``measured`` instead.

    Both laws are linear between their own nodes, so sampling each section at its ends
    (inset by :data:`_INSET` at inner ends, to stay on its side of a jump; the hybrid
    extrapolates back to the jump) and at the source's nodes inside it reproduces them.
    """
    nominal = nominal_profile(p)
    parts = sorted(chisel_sections(p), key=lambda s: s.z_bottom)
    z, area = [], []
    for s in parts:
        source = measured if s.name in sections else nominal
        inner = source.z[(source.z > s.z_bottom) & (source.z < s.z_top)]
        ends = np.array([s.z_bottom + _INSET * (s is not parts[0]),
                         s.z_top - _INSET * (s is not parts[-1])])
        zs = np.unique(np.concatenate([ends, inner]))
        z.append(zs)
        area.append(source.area(zs))
    return AreaProfile.from_samples(np.concatenate(z), np.concatenate(area),
                                    breaks=[s.z_bottom for s in parts[1:]])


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


def measure_area_assumptions(source: SolidSource, *, n_modes: int = 4,
                             f3d_hz: np.ndarray | None = None) -> AreaMeasurement:
    """Measure each area assumption of the paper on ``source``'s sliced A(z)."""
    p, sliced = source.params, source.sliced
    f3d = None if f3d_hz is None else np.asarray(f3d_hz, float)[:n_modes]
    base_rod = nominal_rod(p, source.kind)
    base = rod_modes(base_rod, n_modes).frequencies_hz
    effects = []
    for name, assumption in ASSUMPTIONS.items():
        f = rod_modes(converged_rod(p, profile=hybrid_profile(p, sliced.profile, [name])), n_modes)
        effects.append(_effect(name, assumption, f.frequencies_hz, base, f3d))
    all_rod = source_sliced_rod(source)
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
        shank=shank_areas(p, sliced), tip=tip_law(p, sliced),
        mass_kg={"cad": p.density_kg_m3 * sliced.volume_m3,
                 "rod_sliced": rod_mass_kg(all_rod), "rod_nominal": rod_mass_kg(base_rod)})
