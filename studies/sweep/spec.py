"""The sweep specification: a TOML file read into a validated, frozen :class:`SweepSpec`.

Everything is checked here, before any case runs, and every refusal names the key::

    [sweep]
    design = "grid"        # grid | lhs | sobol
    samples = 64           # lhs / sobol only (sobol: a power of 2, the Saltelli base size)
    seed = 1
    models = ["1d", "3d"]  # "1d" and/or "informed"; "3d" optional
    h_mm = 12.0            # 3D: coarsest certified level [mm]; rtol = 0.01; n_axial = 4
    region_h_mm = 2.12     # informed: slab mesh of a non-round region [mm]
    [sweep.parameters]
    ram_length_mm = [120.0, 140.0, 160.0]            # grid: the values
    tip_length_mm = { min = 20.0, max = 40.0 }       # lhs / sobol: the range
    kind = ["drawing", "stepped_cylinder"]            # the solid: levels, in any design
    [sweep.damping]        # alpha [1/s] and beta [s], or xi with f1_hz and f2_hz (eq. 1.2)
    alpha = 3153.7
    beta = 8.86e-7
    [sweep.analysis]
    map = ["ram_length_mm", "tip_length_mm"]         # the "good enough" map's two axes
    threshold = 0.01                                 # its contour (1D vs 3D) [-]

Parameters are any :class:`~chisel.geometry.ChiselParams` field (material and clamp length
included) and ``kind``; each value or range end is checked against the field's own range.
The unswept fields come from the base chisel (``--config`` / ``--set``).

Models: ``1d`` is the paper's 15-element rod and the converged rod of the solid's nominal
area law (milliseconds a case); ``informed`` adds the informed rod
(:mod:`chisel.studies.informed`: the solid built and sliced, its regions' compliances solved
once and cached, then milliseconds a case), with the paper's and the converged rod beside it;
``3d`` the certified 3D solid.
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass, field, fields
from enum import StrEnum
from pathlib import Path
from typing import Any

from chisel.damping import RayleighCoefficients, rayleigh_coefficients
from chisel.geometry import KINDS, ChiselParams
from chisel.geometry.params import check_range
from chisel.studies.damping_law import paper_law
from chisel.studies.informed import InformedOptions


class Design(StrEnum):
    """How the cases are placed in the parameter space."""

    GRID = "grid"  #: every combination of the listed values
    LHS = "lhs"  #: Latin hypercube of ``samples`` points (scipy.stats.qmc)
    SOBOL = "sobol"  #: Saltelli's scheme on a scrambled Sobol' sequence (Sobol indices)


MODELS = ("1d", "informed", "3d")  #: models a sweep can run
CATEGORICAL = {"kind": KINDS}  #: parameters that take named levels, not numbers
#: The default damping law: the paper's eq. 5.4 (α, β from ξ = 0.06 at the measured ω1*, ω2*).
PAPER_LAW = paper_law().coefficients
_FIELDS = {f.name: f for f in fields(ChiselParams)}
_SWEEP_KEYS = {"design", "samples", "seed", "models", "h_mm", "rtol", "n_axial", "cases_3d",
               "parameters", "damping", "analysis", "region_h_mm"}


@dataclass(frozen=True, kw_only=True)
class Axis:
    """One swept parameter: grid values / categorical levels, or a [low, high] range."""

    name: str  #: a ChiselParams field or ``kind``
    values: tuple[Any, ...] = ()  #: grid values, or the levels of a categorical parameter
    low: float | None = None  #: range start (lhs / sobol numeric parameters)
    high: float | None = None  #: range end

    @property
    def is_range(self) -> bool:
        """True for a numeric range sampled by lhs / sobol."""
        return self.low is not None

    def to_dict(self) -> dict[str, Any]:
        """``{"min", "max"}`` for a range, else the list of values."""
        return {"min": self.low, "max": self.high} if self.is_range else {"values": self.values}


@dataclass(frozen=True, kw_only=True)
class SweepSpec:
    """A validated sweep: the design, the swept axes, the models and their options."""

    design: Design
    axes: tuple[Axis, ...]
    samples: int | None = None  #: lhs points, or sobol base points N (N (d + 2) cases)
    seed: int = 1
    models: tuple[str, ...] = ("1d",)
    h_mm: float = 12.0  #: 3D: the coarsest level of the certified sequence [mm]
    rtol: float = 1e-2  #: 3D: the certified sequence's request [-]
    n_axial: int = 4  #: axial modes per model
    cases_3d: int | None = None  #: run 3D on the first this many cases only (None: all)
    damping: RayleighCoefficients = PAPER_LAW  #: the law for the damping ratios
    map_axes: tuple[str, str] | None = None  #: the good-enough map's axes
    threshold: float = 0.01  #: the map's contour level on |f_15 / f_3D − 1| [-]
    #: informed: its region solves
    informed: InformedOptions = field(default_factory=InformedOptions)

    @property
    def names(self) -> tuple[str, ...]:
        """The swept parameter names, in spec order."""
        return tuple(a.name for a in self.axes)

    @property
    def case_count(self) -> int:
        """The design's number of cases, counted without making them: the product of the
        grid's levels, the LHS points, or N (d + 2) Sobol' cases."""
        if self.design is Design.GRID:
            return math.prod(len(a.values) for a in self.axes)
        if self.design is Design.LHS:
            return int(self.samples or 0)
        return int(self.samples or 0) * (len(self.axes) + 2)

    @property
    def with_3d(self) -> bool:
        """True if the sweep runs the 3D model on some cases."""
        return "3d" in self.models and self.cases_3d != 0

    @property
    def with_informed(self) -> bool:
        """True if the sweep runs the informed rod on every case."""
        return "informed" in self.models

    def to_dict(self) -> dict[str, Any]:
        """The spec as JSON data (for summary.json)."""
        return {"design": str(self.design), "samples": self.samples, "seed": self.seed,
                "models": list(self.models), "h_mm": self.h_mm, "rtol": self.rtol,
                "n_axial": self.n_axial, "cases_3d": self.cases_3d,
                "parameters": {a.name: a.to_dict() for a in self.axes},
                "damping": {"alpha": self.damping.alpha, "beta": self.damping.beta},
                "map": list(self.map_axes or ()), "threshold": self.threshold,
                "region_h_mm": self.informed.solid_h_mm}


def load_spec(path: str | Path) -> SweepSpec:
    """Read and validate the sweep spec at ``path`` (``ValueError`` naming the key if bad)."""
    path = Path(path)
    try:
        data = tomllib.loads(path.read_text())
    except FileNotFoundError:
        raise ValueError(f"sweep spec {path}: not found") from None
    except tomllib.TOMLDecodeError as err:
        raise ValueError(f"sweep spec {path}: not valid TOML ({err})") from None
    try:
        return parse_spec(data)
    except ValueError as err:
        raise ValueError(f"sweep spec {path}: {err}") from None


def parse_spec(data: dict[str, Any]) -> SweepSpec:
    """Validate the TOML data of a spec (a ``[sweep]`` table) into a :class:`SweepSpec`."""
    sweep = data.get("sweep")
    if not isinstance(sweep, dict):
        raise ValueError("a [sweep] table is required")
    _no_unknown(sweep, _SWEEP_KEYS, "sweep")
    design = _design(sweep.get("design", "grid"))
    samples = _samples(design, sweep.get("samples"))
    params = sweep.get("parameters")
    if not isinstance(params, dict) or not params:
        raise ValueError("sweep.parameters: at least one parameter is required")
    axes = tuple(_axis(design, name, value) for name, value in params.items())
    models = _models(sweep.get("models", ["1d"]))
    analysis = _table(sweep, "analysis")
    _no_unknown(analysis, {"map", "threshold"}, "sweep.analysis")
    return SweepSpec(
        design=design, axes=axes, samples=samples, seed=_int(sweep, "seed", _default("seed"), lo=0),
        models=models, h_mm=_positive(sweep, "h_mm", _default("h_mm")), rtol=_rtol(sweep),
        n_axial=_int(sweep, "n_axial", _default("n_axial"), lo=1), cases_3d=_cases_3d(sweep),
        damping=_damping(_table(sweep, "damping")),
        map_axes=_map_axes(analysis.get("map"), axes),
        threshold=_positive(analysis, "threshold", _default("threshold"),
                            where="sweep.analysis"),
        informed=_informed(sweep))


def _default(name: str) -> Any:
    """The default of :class:`SweepSpec` field ``name`` (a key the spec leaves out)."""
    return SweepSpec.__dataclass_fields__[name].default


def _no_unknown(table: dict[str, Any], allowed: set[str], where: str) -> None:
    unknown = sorted(set(table) - allowed)
    if unknown:
        raise ValueError(f"{where}.{unknown[0]}: unknown key; allowed: "
                         f"{', '.join(sorted(allowed))}")


def _table(sweep: dict[str, Any], name: str) -> dict[str, Any]:
    value = sweep.get(name, {})
    if not isinstance(value, dict):
        raise ValueError(f"sweep.{name} must be a table, got {value!r}")
    return value


def _design(value: Any) -> Design:
    try:
        return Design(value)
    except ValueError:
        raise ValueError(f"sweep.design must be one of {', '.join(Design)}, "
                         f"got {value!r}") from None


def _samples(design: Design, value: Any) -> int | None:
    if design is Design.GRID:
        if value is not None:
            raise ValueError("sweep.samples: not used by design = 'grid' (the values set it)")
        return None
    if isinstance(value, bool) or not isinstance(value, int) or value < 1:
        raise ValueError(f"sweep.samples must be an integer >= 1 for design = '{design}', "
                         f"got {value!r}")
    if design is Design.SOBOL and value & (value - 1):
        raise ValueError(f"sweep.samples must be a power of 2 for design = 'sobol' (the Sobol' "
                         f"sequence's balance), got {value}")
    return value


def _axis(design: Design, name: str, value: Any) -> Axis:
    """One parameter's entry, checked for name, form and range."""
    key = f"sweep.parameters.{name}"
    if name not in _FIELDS and name not in CATEGORICAL:
        raise ValueError(f"{key}: unknown parameter; allowed: {', '.join(_FIELDS)}, "
                         f"{', '.join(CATEGORICAL)} (see `chisel params`)")
    if name in CATEGORICAL:
        return _levels(key, name, value)
    if isinstance(value, dict):
        if design is Design.GRID:
            raise ValueError(f"{key}: design = 'grid' needs a list of values, got a range "
                             f"{value!r}")
        return _range(key, name, value)
    if isinstance(value, list):
        if design is not Design.GRID:
            raise ValueError(f"{key}: design = '{design}' needs a range {{ min = ..., max = ... "
                             f"}}, got a list {value!r}")
        if not value:
            raise ValueError(f"{key}: empty list of values")
        for v in value:
            _in_range(key, name, v)
        return Axis(name=name, values=tuple(float(v) for v in value))
    raise ValueError(f"{key}: expected a list of values or {{ min = ..., max = ... }}, "
                     f"got {value!r}")


def _levels(key: str, name: str, value: Any) -> Axis:
    allowed = CATEGORICAL[name]
    levels = [value] if isinstance(value, str) else value
    if not isinstance(levels, list) or not levels:
        raise ValueError(f"{key}: expected a non-empty list of {', '.join(allowed)}, "
                         f"got {value!r}")
    bad = [v for v in levels if v not in allowed]
    if bad:
        raise ValueError(f"{key}: {bad[0]!r} is not one of {', '.join(allowed)}")
    return Axis(name=name, values=tuple(levels))


def _range(key: str, name: str, value: dict[str, Any]) -> Axis:
    _no_unknown(value, {"min", "max"}, key)
    if "min" not in value or "max" not in value:
        raise ValueError(f"{key}: a range needs both min and max, got {value!r}")
    lo, hi = value["min"], value["max"]
    _in_range(f"{key}.min", name, lo)
    _in_range(f"{key}.max", name, hi)
    if lo > hi:
        raise ValueError(f"{key}: min = {lo} > max = {hi}")
    if lo == hi:
        raise ValueError(f"{key}: empty range (min = max = {lo}); fix the value with --set "
                         f"{name}={lo} instead")
    return Axis(name=name, low=float(lo), high=float(hi))


def _in_range(key: str, name: str, value: Any) -> None:
    try:
        check_range(name, value, _FIELDS[name].metadata)
    except ValueError as err:
        raise ValueError(f"{key}: {err}") from None


def _models(value: Any) -> tuple[str, ...]:
    if not isinstance(value, list) or not {"1d", "informed"} & set(value) \
            or any(m not in MODELS for m in value):
        raise ValueError(f"sweep.models must list '1d' and/or 'informed', and optionally "
                         f"'3d', got {value!r}")
    return tuple(m for m in MODELS if m in value)


def _informed(sweep: dict[str, Any]) -> InformedOptions:
    if "region_h_mm" not in sweep:
        return InformedOptions()
    value = _positive(sweep, "region_h_mm", 1.0)
    try:
        return InformedOptions(solid_h_mm=value)
    except ValueError as err:
        raise ValueError(f"sweep.{str(err).replace('solid_h_mm', 'region_h_mm')}") from None


def _int(table: dict[str, Any], name: str, default: int, *, lo: int) -> int:
    value = table.get(name, default)
    if isinstance(value, bool) or not isinstance(value, int) or value < lo:
        raise ValueError(f"sweep.{name} must be an integer >= {lo}, got {value!r}")
    return value


def _positive(table: dict[str, Any], name: str, default: float, *, where: str = "sweep") -> float:
    value = table.get(name, default)
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value) \
            or value <= 0:
        raise ValueError(f"{where}.{name} must be a finite number > 0, got {value!r}")
    return float(value)


def _rtol(sweep: dict[str, Any]) -> float:
    value = _positive(sweep, "rtol", _default("rtol"))
    if not value < 0.1:
        raise ValueError(f"sweep.rtol must be in (0, 0.1), got {value!r}")
    return value


def _cases_3d(sweep: dict[str, Any]) -> int | None:
    return None if "cases_3d" not in sweep else _int(sweep, "cases_3d", 0, lo=0)


def _damping(table: dict[str, Any]) -> RayleighCoefficients:
    """α, β given directly, or from ξ at two frequencies (eq. 1.2); default: eq. 5.4."""
    if not table:
        return PAPER_LAW
    if set(table) == {"alpha", "beta"}:
        for k in ("alpha", "beta"):
            if isinstance(table[k], bool) or not isinstance(table[k], int | float) \
                    or table[k] < 0:
                raise ValueError(f"sweep.damping.{k} must be a number >= 0, got {table[k]!r}")
        return RayleighCoefficients(float(table["alpha"]), float(table["beta"]))
    if set(table) == {"xi", "f1_hz", "f2_hz"}:
        try:
            return rayleigh_coefficients(table["xi"], 2 * math.pi * table["f1_hz"],
                                         2 * math.pi * table["f2_hz"])
        except (TypeError, ValueError) as err:
            raise ValueError(f"sweep.damping: {err}") from None
    raise ValueError(f"sweep.damping: give alpha and beta, or xi, f1_hz and f2_hz; got "
                     f"{', '.join(sorted(table))}")


def _map_axes(value: Any, axes: tuple[Axis, ...]) -> tuple[str, str] | None:
    if value is None:
        numeric = [a.name for a in axes if a.name not in CATEGORICAL]
        return (numeric[0], numeric[1]) if len(numeric) >= 2 else None
    names = {a.name for a in axes if a.name not in CATEGORICAL}
    if not isinstance(value, list) or len(value) != 2 or value[0] == value[1] \
            or any(v not in names for v in value):
        raise ValueError(f"sweep.analysis.map must name two different swept numeric parameters "
                         f"({', '.join(sorted(names))}), got {value!r}")
    return (value[0], value[1])
