"""The 1D axial rod model of the chisel (paper Sections 3–4): numpy and scipy only."""

from chisel.fem1d.informed import SeriesCompliance, informed_rod
from chisel.fem1d.modal import RodModes, rayleigh_love_hz, rod_modes, state_space_frequencies
from chisel.fem1d.response import StrainResponse, gauge_strain_response, modal_displacements
from chisel.fem1d.rod import (
    FINE_ELEMENT_LENGTH,
    PAPER_ELEMENTS,
    Rod,
    chisel_rod,
    converged_rod,
    elements_for,
    rod_from_profile,
    uniform_rod,
)

__all__ = [
    "FINE_ELEMENT_LENGTH",
    "PAPER_ELEMENTS",
    "Rod",
    "RodModes",
    "SeriesCompliance",
    "StrainResponse",
    "chisel_rod",
    "converged_rod",
    "elements_for",
    "gauge_strain_response",
    "informed_rod",
    "modal_displacements",
    "rayleigh_love_hz",
    "rod_from_profile",
    "rod_modes",
    "state_space_frequencies",
    "uniform_rod",
]
