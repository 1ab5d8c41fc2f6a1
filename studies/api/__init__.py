"""chisel: axial dynamics of hammer-drill working tools.

A chisel is modelled as a 1D rod of linear finite elements (``M``, ``K`` of eq. 3.2) and as a
3D elastic solid (scikit-fem P1/P2 tetrahedra); both take Rayleigh's internal resistance
``C = alpha M + beta K`` from one module, with ``alpha, beta`` from a damping ratio and two
frequencies (eq. 1.2), and the damping ratio can be identified from free-decay strain records.

Subpackages (one physics each; imports flow ``geometry``, ``damping`` -> ``fem1d``, ``fem3d``
-> ``studies``):

* :mod:`chisel.geometry`: parameters (mm), A(z), cadquery solids, tetrahedral meshes;
* :mod:`chisel.fem1d`: the axial rod, its modes and its free damped response;
* :mod:`chisel.fem3d`: 3D elasticity, eigen solve, mode classification;
* :mod:`chisel.damping`: the Rayleigh law and identification from strain records;
* :mod:`chisel.studies`: paper reproduction, convergence, 1D vs 3D, reports, the CLI.

Examples
--------
The paper's 15-element rod of the default chisel:

>>> import chisel
>>> p = chisel.ChiselParams()
>>> modes = chisel.rod_modes(chisel.chisel_rod(p), 4)
>>> [round(f) for f in modes.frequencies_hz]  # doctest: +SKIP
[5620, 17098, 26655, 39432]

Rayleigh coefficients of eq. 5.4 (xi = 0.06 at the two measured frequencies):

>>> r = chisel.rayleigh_coefficients(0.06, 35683.0, 99739.0)
>>> round(r.alpha), f"{r.beta:.3g}"
(3153, '8.86e-07')

The rods of a solid and its certified 3D solid (cadquery and gmsh; a minute):

>>> source = chisel.parametric_source(p)                           # or chisel.step_source(F, p)
>>> c = chisel.compare(source)                                     # doctest: +SKIP
>>> [round(a.f3d_hz) for a in c.axial]                             # doctest: +SKIP

Damping from a strain record:

>>> ident = chisel.identify(chisel.load_record("FDO1.csv"))          # doctest: +SKIP
"""

from __future__ import annotations

import importlib
from typing import Any

#: public name -> module defining it; imported on first use, so ``chisel`` starts fast
_ENTRY_POINTS = {
    "ChiselParams": "chisel.geometry.params",
    "make_params": "chisel.geometry.config",
    "parametric_source": "chisel.geometry.source",
    "step_source": "chisel.geometry.source",
    "mesh_solid": "chisel.geometry.mesh",
    "chisel_rod": "chisel.fem1d.rod",
    "rod_modes": "chisel.fem1d.modal",
    "gauge_strain_response": "chisel.fem1d.response",
    "Material": "chisel.fem3d.forms",
    "solve_modes": "chisel.fem3d.modal",
    "find_axial_modes": "chisel.fem3d",
    "rayleigh_coefficients": "chisel.damping.rayleigh",
    "damped_modes": "chisel.damping.rayleigh",
    "load_record": "chisel.damping.records",
    "IdentifyOptions": "chisel.damping.identify",
    "identify": "chisel.damping.identify",
    "compare": "chisel.studies.compare",
    "CompareOptions": "chisel.studies.compare",
    "certify_axial": "chisel.studies.convergence.certified",
    "certify_frequencies": "chisel.studies.convergence.certified",
    "CertifyOptions": "chisel.studies.convergence.certified",
}

__version__ = "0.1.0"  #: the distribution's version (pyproject.toml reads it from here)

__all__ = ["__version__", *sorted(_ENTRY_POINTS)]


def __getattr__(name: str) -> Any:
    """Import an entry point on first access (PEP 562)."""
    if name not in _ENTRY_POINTS:
        raise AttributeError(f"module 'chisel' has no attribute {name!r}")
    value = getattr(importlib.import_module(_ENTRY_POINTS[name]), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_ENTRY_POINTS))
