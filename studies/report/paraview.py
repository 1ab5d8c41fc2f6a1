"""Every computed mode as a ParaView collection: ``modes.pvd`` + one VTU per mode.

The PVD's ``timestep`` is the mode number (1-based, ascending frequency), so ParaView's time
slider steps through the modes. Each VTU holds the tets with points and the point vector
``displacement`` in one unit system, metres, and as numeric field data the mode's ``mode``
number, ``frequency_hz``, ``kind_code`` (the index of its kind in
:data:`chisel.fem3d.classify.KINDS`), ``axial_energy_fraction`` and ``damping_ratio``: numbers
only, so that meshio reads the files as well as ParaView and pyvista. The text that goes with
them (each mode's ``kind``, the ``units``, the ``damping_law``, the shapes' ``normalisation``)
is in ``modes.json`` beside the PVD. Files are zlib compressed; each is written through a
temporary name and the PVD last, so an interrupted run leaves no collection that points at
missing files.
"""

from __future__ import annotations

import json
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from chisel.fem3d.classify import KINDS
from chisel.geometry.params import MM
from chisel.studies.report.modeset import NORMALISATION, ModeSet
from chisel.studies.report.output import atomic_path, write_text
from numpy.typing import NDArray

UNITS = "m"  #: length unit of points and displacements in every VTU written here
COLLECTION = "modes.pvd"  #: the collection's file name in its directory
INDEX = "modes.json"  #: the collection's text fields, beside it


def _grid(modes: ModeSet, k: int):
    """The mesh [m] with mode ``k``'s displacement [m] and its numeric field data."""
    from chisel.studies.report.render import pyvista_offscreen

    pv = pyvista_offscreen()
    grid = pv.UnstructuredGrid({pv.CellType.TETRA: modes.mesh.tets}, modes.mesh.points_mm * MM)
    grid.point_data["displacement"] = modes.shapes_m[k]
    fields = {"mode": np.array([k + 1], np.int32),
              "frequency_hz": np.array([modes.frequencies_hz[k]]),
              "kind_code": np.array([KINDS.index(modes.kinds[k])], np.int32),
              "axial_energy_fraction": np.array([modes.axial_energy_fractions[k]]),
              "damping_ratio": np.array([modes.damping_ratios[k]])}
    for name, value in fields.items():
        grid.field_data[name] = value
    return grid


def _index(modes: ModeSet, files: list[str]) -> dict:
    return {"units": UNITS, "normalisation": NORMALISATION, "damping_law": modes.damping_law,
            "kinds": list(KINDS),
            "modes": [{"mode": k + 1, "file": files[k], "frequency_hz": float(f),
                       "kind": modes.kinds[k]} for k, f in enumerate(modes.frequencies_hz)]}


def write_mode_collection(modes: ModeSet, directory: str | Path) -> Path:
    """Write ``directory/modes.pvd``, ``directory/modes.json`` and
    ``directory/modes/mode_NNN.vtu``; returns the PVD path."""
    directory = Path(directory)
    root = ET.Element("VTKFile", type="Collection", version="0.1", byte_order="LittleEndian")
    collection = ET.SubElement(root, "Collection")
    files = []
    for k in range(modes.n_modes):
        name = f"modes/mode_{k + 1:03d}.vtu"
        with atomic_path(directory / name) as tmp:
            _grid(modes, k).save(str(tmp), binary=True)
        ET.SubElement(collection, "DataSet", timestep=str(k + 1), group="", part="0",
                      file=name)
        files.append(name)
    write_text(directory / INDEX, json.dumps(_index(modes, files), indent=1) + "\n")
    ET.indent(root)
    return write_text(directory / COLLECTION,
                      '<?xml version="1.0"?>\n' + ET.tostring(root, encoding="unicode") + "\n")


@dataclass(frozen=True)
class CollectionEntry:
    """One mode read back from a collection."""

    timestep: float  #: the PVD timestep (the mode number)
    frequency_hz: float  #: field data ``frequency_hz``
    kind: str  #: field data ``kind``
    units: str  #: field data ``units``
    points: NDArray[np.float64]  #: (n_points, 3) [units]
    displacement: NDArray[np.float64]  #: (n_points, 3) [units]


def read_mode_collection(pvd: str | Path) -> list[CollectionEntry]:
    """Read a collection written by :func:`write_mode_collection` (VTK's reader, as ParaView;
    the text fields from its ``modes.json``)."""
    from chisel.studies.report.render import pyvista_offscreen

    pv = pyvista_offscreen()
    pvd = Path(pvd)
    index = json.loads((pvd.parent / INDEX).read_text())
    entries = []
    for ds in ET.parse(pvd).getroot().iter("DataSet"):
        grid = pv.read(str(pvd.parent / ds.attrib["file"]))
        fd = grid.field_data
        entries.append(CollectionEntry(
            timestep=float(ds.attrib["timestep"]), frequency_hz=float(fd["frequency_hz"][0]),
            kind=index["kinds"][int(fd["kind_code"][0])], units=index["units"],
            points=np.array(grid.points), displacement=np.array(grid.point_data["displacement"])))
    return entries
