"""An interactive 3D mode viewer as one self-contained HTML fragment (no CDN, works offline).

:func:`viewer_html` takes the mesh's outer surface (its boundary triangles; above
``max_triangles`` decimated by VTK's ``vtkDecimatePro``, which removes vertices and never moves
one, so the kept vertices keep their displacements) and the vertex displacements of the modes
to show, and returns a ``<section>`` holding a canvas, a mode picker, an animation switch, an
amplitude slider and the page script ``viewer.js`` with the data inlined as base64 Float32 /
Uint32 arrays. The script draws with WebGL (a 2D-canvas painter's algorithm where WebGL is
missing); drag rotates, the wheel zooms. Each mode is scaled to max |u| = 1 and drawn at the
slider's fraction of the longest extent (default
:data:`chisel.studies.report.render.DEFAULT_AMPLITUDE`),
coloured by |u| / max (viridis).
"""

from __future__ import annotations

import base64
import html
import json
import math
from collections.abc import Sequence
from importlib.resources import files

import numpy as np
from chisel.geometry.tetmesh import TetMesh, boundary_faces
from chisel.studies.report.render import DEFAULT_AMPLITUDE, RenderSet
from numpy.typing import NDArray

MAX_TRIANGLES = 20_000  #: surface triangles kept before decimation (~0.5 MB of page data)
CANVAS = (960, 420)  #: canvas size [px]
PERIOD_MS = 1500.0  #: animation period [ms]


def surface(mesh: TetMesh, *, max_triangles: int = MAX_TRIANGLES
            ) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
    """(vertex ids into ``mesh``, triangles (m, 3) into those ids) of the outer surface.

    Raises
    ------
    ValueError
        If ``max_triangles`` < 4 or decimation moved a vertex (it must only remove them).
    """
    if max_triangles < 4:
        raise ValueError(f"max_triangles must be >= 4, got {max_triangles}")
    faces = boundary_faces(mesh.tets)
    if len(faces) > max_triangles:
        faces = _decimate(mesh, faces, max_triangles)
    ids, local = np.unique(faces, return_inverse=True)
    return ids, local.reshape(-1, 3)


def _decimate(mesh: TetMesh, faces: NDArray[np.int64], target: int) -> NDArray[np.int64]:
    """Faces of the surface reduced towards ``target`` triangles, in ``mesh``'s vertex ids."""
    from chisel.studies.report.render import pyvista_offscreen
    from scipy.spatial import cKDTree

    pv = pyvista_offscreen()
    ids = np.unique(faces)
    remap = np.full(mesh.n_points, -1)
    remap[ids] = np.arange(len(ids))
    poly = pv.PolyData.from_regular_faces(mesh.points_mm[ids], remap[faces])
    reduced = poly.decimate_pro(1.0 - target / len(faces), preserve_topology=True)
    distance, nearest = cKDTree(mesh.points_mm[ids]).query(reduced.points)
    if distance.max(initial=0.0) > 1e-9 * float(np.ptp(mesh.points_mm)):
        raise ValueError("decimation moved a surface vertex; displacements would not match")
    return ids[nearest[reduced.regular_faces]]


def _b64(array: NDArray, dtype: str) -> str:
    return base64.b64encode(np.ascontiguousarray(array, dtype=dtype).tobytes()).decode()


def _data(mesh: TetMesh, modes: Sequence[tuple[str, NDArray[np.float64]]],
          max_triangles: int) -> dict:
    """The JSON the script reads: centred surface points [mm], triangles, unit-peak modes."""
    ids, tris = surface(mesh, max_triangles=max_triangles)
    points = mesh.points_mm[ids]
    centre = 0.5 * (points.min(axis=0) + points.max(axis=0))
    shown = []
    for label, u in modes:
        u = np.asarray(u, float)
        if u.shape != (mesh.n_points, 3):
            raise ValueError(f"mode {label!r}: displacement must be ({mesh.n_points}, 3), got "
                             f"{u.shape}")
        peak = float(np.linalg.norm(u[ids], axis=1).max())
        if not peak > 0.0:
            raise ValueError(f"mode {label!r}: zero on the surface, nothing to show")
        shown.append({"label": label, "u": _b64(u[ids] / peak, "<f4")})
    return {"points": _b64(points - centre, "<f4"), "triangles": _b64(tris, "<u4"),
            "length": float(np.ptp(points, axis=0).max()), "modes": shown,
            "period_ms": PERIOD_MS, "view": {"yaw": 0.35, "pitch": 0.45}}


def viewer_html(mesh: TetMesh, modes: Sequence[tuple[str, NDArray[np.float64]]], *,
                element_id: str = "mode-viewer", max_triangles: int = MAX_TRIANGLES,
                size: tuple[int, int] = CANVAS) -> str:
    """The viewer fragment for ``modes`` = [(label, vertex displacement (n_points, 3)), ...]."""
    if not modes:
        raise ValueError("the viewer needs at least one mode")
    if not element_id.replace("-", "").isalnum():
        raise ValueError(f"element_id must be letters, digits and '-', got {element_id!r}")
    data = json.dumps(_data(mesh, modes, max_triangles)).replace("</", "<\\/")
    options = "".join(f'<option value="{k}">{html.escape(label)}</option>'
                      for k, (label, _) in enumerate(modes))
    script = files("chisel.studies.report").joinpath("viewer.js").read_text()
    step = 0.01
    return (
        f'<section class="mode-viewer" id="{element_id}">'
        f'<div><label>mode <select>{options}</select></label> '
        '<label><input type="checkbox" class="animate" checked> animate</label> '
        f'<label>amplitude <input type="range" class="amplitude" min="0" max="0.25" '
        f'step="{step}" value="{math.floor(DEFAULT_AMPLITUDE / step) * step:.2f}"></label> '
        '<span>drag to rotate, wheel to zoom</span></div>'
        f'<canvas width="{size[0]}" height="{size[1]}" style="border:1px solid #bbb;'
        'max-width:100%;touch-action:none"></canvas>'
        '<div class="caption"></div>'
        f'<script type="application/json" id="{element_id}-data">{data}</script>'
        f'<script data-viewer="{element_id}">{script}</script></section>'
    )


def viewer_page(fragment: str, *, title: str = "Chisel modes") -> str:
    """A standalone HTML page around a viewer fragment."""
    return (f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>{html.escape(title)}"
            f"</title></head><body>\n{fragment}\n</body></html>\n")


def render_set_viewer(renders: RenderSet, *, element_id: str = "mode-viewer") -> str:
    """The viewer of a :class:`chisel.studies.report.render.RenderSet`'s drawn modes (axial and the
    first bending ones), labelled with their number, kind and frequency."""
    modes = [(f"mode {n}: {kind}, {f:.1f} Hz", u) for n, kind, f, u in
             zip(renders.numbers, renders.kinds, renders.frequencies_hz, renders.shapes_m,
                 strict=True)]
    return viewer_html(renders.mesh, modes, element_id=element_id)
