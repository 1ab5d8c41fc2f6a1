"""Every ``chisel`` command: the module that registers it and its one-line summary.

The parser of a command is built only when that command runs (its module imports what the
command needs), so ``chisel --version`` and ``chisel params`` start without the numerical
libraries; ``chisel --help`` lists every command from this table.
"""

from __future__ import annotations

#: command -> (module registering it, one-line summary)
COMMANDS = {
    "params": ("params", "every chisel parameter with its unit, default, value and range"),
    "paper": ("paper", "the paper's Tables 1, 2, 4, eq. 5.3/5.4 and Fig. 6 beside ours"),
    "calibrate": ("paper", "fit parameters to target natural frequencies"),
    "geometry": ("geometry", "the solid: its sections and sliced areas, STEP/STL"),
    "mesh": ("geometry", "tetrahedral mesh with tags, as VTU"),
    "modes": ("modes", "natural modes: the 1D rods, or the 3D solid with its axial modes"),
    "compare": ("compare", "1D rods vs the certified 3D solid: axial frequencies ± error bars, "
                           "MAC, area assumptions, error budget, damping"),
    "converge": ("converge", "mesh convergence of the axial frequencies (1D rod or 3D solid)"),
    "render": ("render", "PNG of each mode (deformed, coloured by |u|), GIF, VTU; no display"),
    "simulate": ("simulate", "free damped gauge strain after an impact, 1D rod or 3D solid "
                             "(CSV + PNG)"),
    "export": ("export", "the 3D model as a CalculiX/Abaqus .inp (mesh, material, clamp, "
                         "*FREQUENCY)"),
    "study": ("study", "paper, 1D rods and certified 3D, comparison, renders, report"),
    "identify": ("identify", "f, xi per mode and Rayleigh alpha, beta from strain records"),
    "synth": ("identify", "write a synthetic free-decay record (CSV, TDMS or UFF 58 by suffix)"),
    "sweep": ("sweep", "many chisels at once (grid / LHS / Sobol) on a Dask cluster"),
}


def summary(command: str) -> str:
    """The one-line summary of ``command`` (its ``--help`` listing)."""
    return COMMANDS[command][1]
