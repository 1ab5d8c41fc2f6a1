"""Units of time and strain as labs spell them, to SI factors.

A unit is compared after :func:`canonical`: lower case, spaces removed, the Greek small mu
(U+03BC, and its capital) read as the micro sign (U+00B5) that looks the same, and the
epsilon variants ϵ (U+03F5) and ɛ (U+025B) as ε (U+03B5). So ``µm/m``, ``μm/m``, ``um/m``
and ``µm / m`` are one unit.

``strain`` and ``-`` are units only inside a header's brackets (``eps [strain]``): a column
*named* strain says nothing of its unit, which labs write as m/m, mm/m or µm/m alike.
"""

from __future__ import annotations

MICRO = "\u00b5"  #: the micro sign µ, the canonical spelling
TIME_UNITS = {"s": 1.0, "sec": 1.0, "ms": 1e-3, "us": 1e-6, "µs": 1e-6}  #: to seconds
STRAIN_UNITS = {"m/m": 1.0, "strain": 1.0, "-": 1.0, "mm/m": 1e-3, "um/m": 1e-6,
                "µm/m": 1e-6, "ue": 1e-6, "µε": 1e-6, "microstrain": 1e-6, "ustrain": 1e-6,
                "µstrain": 1e-6}  #: to strain [-]
#: strain units that also mean the unit when they are a column's whole name
NAME_UNITS = frozenset(STRAIN_UNITS) - {"strain", "-"}
STRAIN_UNITS_HELP = ("m/m (or strain, -), mm/m, um/m = µm/m, ue = µε = microstrain = ustrain; "
                     "µ may be the micro sign U+00B5 or the Greek mu U+03BC")  #: for messages

_SPELLINGS = str.maketrans({"\u03bc": MICRO, "\u03f5": "\u03b5", "\u025b": "\u03b5",
                            " ": None, "\t": None})


def canonical(unit: str) -> str:
    """``unit`` as the tables spell it: lower case, no spaces, µ for either mu, ε for ϵ/ɛ."""
    return unit.strip().lower().translate(_SPELLINGS)


def strain_factor(unit: str) -> float | None:
    """Factor from ``unit`` to strain [-] (None: not a strain unit)."""
    return STRAIN_UNITS.get(canonical(unit))


def time_factor(unit: str) -> float | None:
    """Factor from ``unit`` to seconds (None: not a time unit)."""
    return TIME_UNITS.get(canonical(unit))


def check_units_option(units: str | None) -> float | None:
    """The factor of a ``units`` (``--units``) value; ``ValueError`` naming the allowed ones."""
    if units is None:
        return None
    factor = strain_factor(units)
    if factor is None:
        raise ValueError(f"units (--units) must be a strain unit: {STRAIN_UNITS_HELP}; "
                         f"got {units!r}")
    return factor
