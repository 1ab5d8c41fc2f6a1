"""Off-screen mode renders: PNG size and content, a stored reference image and GIF.

The reference ``tests/data/render_reference.png`` was written by :func:`render_mode` for
:func:`reference_case` (regenerate only after a deliberate change of the picture's layout).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import tolerances as tol
from chisel.studies.report.render import ModeLabel, render_mode

REFERENCE = Path(__file__).parents[2] / "data" / "render_reference.png"
SIZE = (400, 300)


def reference_case():
    """A 15 x 15 x 200 mm prism bent like a cantilever's first mode (x-displacement)."""
    from chisel.fem3d.mesh import box_tet_mesh

    mesh = box_tet_mesh(width_mm=15.0, depth_mm=15.0, length_mm=200.0, cells=(2, 2, 16))
    z = mesh.points_mm[:, 2] / 200.0
    u = np.zeros_like(mesh.points_mm)
    u[:, 0] = (1.0 - np.cos(0.5 * np.pi * z)) * 1e-3
    return mesh, u, ModeLabel(number=2, kind="bending", frequency_hz=1234.5)


@pytest.fixture(scope="module")
def case():
    return reference_case()


def _pixels(path: Path) -> np.ndarray:
    from PIL import Image

    return np.asarray(Image.open(path).convert("RGB"), dtype=np.int16)


def test_png_has_requested_size_and_is_not_blank(case, tmp_path):
    mesh, u, label = case
    path = render_mode(mesh, u, path=tmp_path / "m.png", label=label, window_size=SIZE)
    img = _pixels(path)
    assert img.shape == (SIZE[1], SIZE[0], 3)
    colours = np.unique(img.reshape(-1, 3), axis=0)
    assert len(colours) > 50, f"only {len(colours)} distinct colours: a blank picture"


def test_deformed_shape_differs_from_undeformed(case, tmp_path):
    mesh, u, label = case
    deformed = _pixels(render_mode(mesh, u, path=tmp_path / "d.png", label=label,
                                   window_size=SIZE))
    flat = _pixels(render_mode(mesh, u, path=tmp_path / "u.png", label=label, scale=0.0,
                               window_size=SIZE))
    changed = np.any(deformed != flat, axis=2).mean()
    assert changed > 0.02, f"only {changed:.3%} of the pixels moved with the deformation"


def test_matches_the_stored_reference(case, tmp_path):
    import pyvista as pv

    mesh, u, label = case
    path = render_mode(mesh, u, path=tmp_path / "r.png", label=label, window_size=SIZE)
    error = pv.compare_images(str(path), str(REFERENCE))
    assert error < tol.RENDER_REFERENCE_ERROR, f"image error {error} vs the reference"


def test_reference_comparison_catches_a_wrong_camera(case, tmp_path):
    import pyvista as pv

    mesh, u, label = case
    turned = mesh.__class__(points_mm=mesh.points_mm[:, [2, 1, 0]], tets=mesh.tets[:, [1, 0, 2, 3]],
                            tags={}, gauge_mm=mesh.gauge_mm)
    path = render_mode(turned, u[:, [2, 1, 0]], path=tmp_path / "w.png", label=label,
                       window_size=SIZE)
    assert pv.compare_images(str(path), str(REFERENCE)) > tol.RENDER_REFERENCE_ERROR


def test_gif_holds_one_period(case, tmp_path):
    from PIL import Image

    mesh, u, label = case
    path = render_mode(mesh, u, path=tmp_path / "m.gif", label=label, window_size=(160, 120),
                       frames=8)
    with Image.open(path) as gif:
        assert gif.n_frames == 8
        gif.seek(1)
        first_quarter = np.asarray(gif.convert("RGB"))
        gif.seek(0)
        rest = np.asarray(gif.convert("RGB"))
    assert np.any(first_quarter != rest)


def test_zero_field_is_rejected(case, tmp_path):
    mesh, u, label = case
    with pytest.raises(ValueError, match="zero everywhere"):
        render_mode(mesh, 0.0 * u, path=tmp_path / "z.png", label=label)
    assert not (tmp_path / "z.png").exists()


def test_render_cli_rejects_bad_counts_before_meshing(tmp_path, capsys):
    from chisel.studies.cli import main

    assert main(["render", "--axial", "0", "--out", str(tmp_path / "o")]) == 2
    assert "--axial" in capsys.readouterr().err
    assert not (tmp_path / "o").exists()
