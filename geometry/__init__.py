"""Chisel geometry: parameters, exact cross-section areas, the solid sources, meshes.

* :mod:`.params` (the one frozen dataclass of dimensions and material), :mod:`.config`
  (TOML and ``--set``), :mod:`.features` (closed-form feature sizes);
* :mod:`.sections` and :mod:`.solids`: the nominal area law A(z) and the solid kinds;
* :mod:`.source`: the one input of every model, a parametric or a STEP solid; :mod:`.cad`,
  :mod:`.drawing`, :mod:`.step`, :mod:`.slicing`: building, reading and slicing solids;
* :mod:`.mesh`, :mod:`.gmsh_mesh`, :mod:`.graded_mesh`, :mod:`.refine`, :mod:`.tagging`,
  :mod:`.tetmesh`, :mod:`.cache`: tetrahedral meshes, tagged, refined and cached.

The names below are imported on first use (PEP 562), and cadquery, pytetwild and gmsh only
inside the functions that need them, so importing :mod:`chisel.geometry` costs nothing.
"""

from __future__ import annotations

import importlib
from typing import Any

#: public name -> the module defining it
_EXPORTS = {
    "make_params": "config", "MM": "params", "ChiselParams": "params", "SIParams": "params",
    "parameter_table": "params", "si": "params", "channel_depth_mm": "features",
    "hexagon_area_mm2": "features", "SECTION_NAMES": "sections", "AreaProfile": "sections",
    "Section": "sections", "area": "sections", "chisel_sections": "sections",
    "gauge_z": "sections", "nominal_profile": "sections", "volume_m3": "sections",
    "KINDS": "solids", "variant_profile": "solids", "variant_sections": "solids",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str) -> Any:
    """Import an exported name on first access."""
    if name not in _EXPORTS:
        raise AttributeError(f"module 'chisel.geometry' has no attribute {name!r}")
    value = getattr(importlib.import_module(f"chisel.geometry.{_EXPORTS[name]}"), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_EXPORTS))
