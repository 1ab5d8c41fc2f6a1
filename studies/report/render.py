"""Off-screen mode-shape pictures (PNG, optional GIF of one period); ParaView: :mod:`.paraview`.

No display is needed: VTK's EGL render window is selected in code
(``VTK_DEFAULT_OPENGL_WINDOW=vtkEGLRenderWindow``, set before VTK is first imported) and
every plotter is created with ``off_screen=True``; no Xvfb. Anti-aliasing stays off (black
images have been seen with it on Mesa llvmpipe). The mesh is a
:class:`chisel.geometry.tetmesh.TetMesh` [mm]; displacements are vertex vectors (n_points, 3) [m]
(any normalisation: a mode shape's scale is arbitrary, so the picture states the factor it
used).
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from chisel.geometry.params import MM
from chisel.geometry.tetmesh import TetMesh
from chisel.studies.report.modeset import ModeSet, mode_set
from chisel.studies.report.output import atomic_path
from numpy.typing import NDArray

if TYPE_CHECKING:
    from chisel.fem3d.axial import AxialModes

DEFAULT_AMPLITUDE = 0.08  #: largest deformed displacement shown, as a fraction of the length
WINDOW = (1024, 768)  #: default picture size [px]
GIF_FRAMES = 16  #: frames in one period of the animation
COLOUR = "displacement magnitude / max"  #: the colour field (|u| scaled to [0, 1])


@dataclass(frozen=True, kw_only=True)
class ModeLabel:
    """What the picture says about the mode."""

    number: int  #: mode number (1-based, in the solver's ordering)
    kind: str  #: "axial", "bending", "torsional", "mixed"
    frequency_hz: float  #: natural frequency [Hz]

    def text(self) -> str:
        """One caption line."""
        return f"mode {self.number}: {self.kind}, {self.frequency_hz:.1f} Hz"


@dataclass(frozen=True)
class RenderSet:
    """Every computed mode, and the ones to draw (what the compare step keeps)."""

    modes: ModeSet  #: every computed mode (the ParaView collection and the viewer get them)
    picked: tuple[int, ...]  #: indices into ``modes`` of the modes to draw, ascending

    @property
    def mesh(self) -> TetMesh:
        """The chisel mesh [mm]."""
        return self.modes.mesh

    @property
    def numbers(self) -> tuple[int, ...]:
        """3D mode numbers (1-based) of the drawn modes."""
        return tuple(k + 1 for k in self.picked)

    @property
    def kinds(self) -> tuple[str, ...]:
        """Kind of each drawn mode."""
        return tuple(self.modes.kinds[k] for k in self.picked)

    @property
    def frequencies_hz(self) -> NDArray[np.float64]:
        """Frequencies of the drawn modes [Hz], (n,)."""
        return self.modes.frequencies_hz[list(self.picked)]

    @property
    def shapes_m(self) -> NDArray[np.float64]:
        """Vertex displacements of the drawn modes [m], (n, n_points, 3)."""
        return self.modes.shapes_m[list(self.picked)]


def pick_modes(mesh: TetMesh, axial: AxialModes, *, n_axial: int, n_bending: int) -> RenderSet:
    """Every mode of ``axial`` (a :class:`chisel.fem3d.axial.AxialModes`) on ``mesh`` (its
    corners, if quadratic), with its first ``n_axial`` axial and ``n_bending`` bending modes
    picked to draw."""
    from chisel.geometry.graded_mesh import corner_mesh

    bending = [k for k, kind in enumerate(axial.classes.kinds) if kind == "bending"][:n_bending]
    return RenderSet(modes=mode_set(corner_mesh(mesh), axial),
                     picked=tuple(sorted(list(axial.axial[:n_axial]) + bending)))


def pyvista_offscreen() -> Any:
    """pyvista, with VTK set up for off-screen EGL rendering."""
    os.environ.setdefault("VTK_DEFAULT_OPENGL_WINDOW", "vtkEGLRenderWindow")
    import pyvista as pv

    pv.OFF_SCREEN = True
    return pv


def _grid(mesh: TetMesh, displacement_m: NDArray[np.float64]) -> Any:
    """The tets as a pyvista grid [mm] with point data ``u`` [mm] and ``|u|/max`` [-]."""
    pv = pyvista_offscreen()
    u = np.asarray(displacement_m, float)
    if u.shape != (mesh.n_points, 3):
        raise ValueError(f"displacement must have shape ({mesh.n_points}, 3), got {u.shape}")
    grid = pv.UnstructuredGrid({pv.CellType.TETRA: mesh.tets}, mesh.points_mm)
    grid.point_data["u"] = u / MM
    mag = np.linalg.norm(u, axis=1)
    peak = float(mag.max())
    if not peak > 0.0:
        raise ValueError("displacement is zero everywhere: nothing to render")
    grid.point_data[COLOUR] = mag / peak
    return grid


def auto_scale(mesh: TetMesh, displacement_m: NDArray[np.float64],
               amplitude: float = DEFAULT_AMPLITUDE) -> float:
    """The factor that shows max |u| as ``amplitude`` × the mesh's longest extent [-]."""
    extent = float(np.ptp(mesh.points_mm, axis=0).max())
    peak = float(np.linalg.norm(displacement_m, axis=1).max()) / MM
    if not peak > 0.0:
        raise ValueError("displacement is zero everywhere: nothing to render")
    return amplitude * extent / peak


def _plotter(grid: Any, label: ModeLabel, scale: float, window_size: Sequence[int]) -> Any:
    """A plotter with the undeformed outline, the deformed solid and the caption."""
    pv = pyvista_offscreen()
    pl = pv.Plotter(off_screen=True, window_size=list(window_size))
    pl.disable_anti_aliasing()
    pl.set_background("white")
    surface = grid.extract_surface(algorithm="dataset_surface")
    pl.add_mesh(surface.extract_feature_edges(feature_angle=30.0), color="black",
                line_width=1, name="outline")
    warped = surface.warp_by_vector("u", factor=scale)
    pl.add_mesh(warped, scalars=COLOUR, cmap="viridis", clim=(0.0, 1.0), opacity=0.9,
                show_edges=False, name="deformed",
                scalar_bar_args={"title": COLOUR, "color": "black", "width": 0.4,
                                 "position_x": 0.55})
    pl.add_text(f"{label.text()}\ndisplacement x {scale:.3g}; black: undeformed outline",
                position="upper_left", font_size=12, color="black")
    length = np.ptp(grid.points, axis=0)
    axis = int(np.argmax(length))
    view = np.array([0.35, -1.0, 0.25]) if axis == 2 else np.array([0.0, -1.0, 0.35])
    up = np.eye(3)[0] if axis == 2 else np.eye(3)[2]
    pl.view_vector(view, viewup=up)
    pl.reset_camera()
    pl.camera.zoom(1.25)
    return pl, warped, surface


def render_mode(
    mesh: TetMesh,
    displacement_m: NDArray[np.float64],
    *,
    path: str | Path,
    label: ModeLabel,
    scale: float | None = None,
    window_size: Sequence[int] = WINDOW,
    frames: int | None = None,
) -> Path:
    """Write a PNG of the deformed mesh coloured by |u| over the undeformed outline, or with
    ``frames`` a GIF of one period, u(t) = scale · φ · sin(2πt/T) (Pillow frames).

    Parameters
    ----------
    mesh
        The solid [mm].
    displacement_m
        Vertex displacements (n_points, 3) [m] (a mode shape, any normalisation).
    path
        PNG (or GIF) file to write (atomically).
    label
        Mode number, kind and frequency, written in the picture.
    scale
        Displacement magnification; default :func:`auto_scale`. Stated in the picture.
    window_size
        Picture size (width, height) [px].
    frames
        None: one picture; else the frames of the animated period (at least 2).

    Returns
    -------
    Path
        ``path``.
    """
    if frames is not None and frames < 2:
        raise ValueError(f"frames must be >= 2, got {frames}")
    grid = _grid(mesh, displacement_m)
    scale = auto_scale(mesh, displacement_m) if scale is None else float(scale)
    pl, warped, surface = _plotter(grid, label, scale, window_size)
    try:
        if frames is None:
            with atomic_path(path) as tmp:
                pl.screenshot(str(tmp), return_img=False)
            return Path(path)
        images = _period(pl, warped, surface, scale, frames)
    finally:
        pl.close()
    with atomic_path(path) as tmp:
        images[0].save(tmp, format="GIF", save_all=True, append_images=images[1:],
                       duration=80, loop=0)
    return Path(path)


def _period(pl: Any, warped: Any, surface: Any, scale: float, frames: int) -> list[Any]:
    """The ``frames`` pictures of one period of the warped ``surface`` (Pillow images)."""
    from PIL import Image

    base, u = np.array(surface.points), np.array(surface.point_data["u"])
    images = []
    for k in range(frames):
        warped.points = base + scale * np.sin(2 * np.pi * k / frames) * u
        pl.render()
        images.append(Image.fromarray(pl.screenshot(return_img=True)))
    return images
