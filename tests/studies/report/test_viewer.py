"""The report's mode viewer: page structure, decimation, and a real headless browser.

The browser tests drive Debian's ``chromium`` through playwright (never ``playwright
install``) and skip cleanly where either is missing. WebGL runs headless here on SwiftShader;
``--disable-webgl`` exercises the page's 2D-canvas fallback.
"""

from __future__ import annotations

import base64
import json
import re
from pathlib import Path

import numpy as np
import pytest
import tolerances as tol
from chisel.fem3d.mesh import box_tet_mesh
from chisel.geometry.tetmesh import boundary_faces
from chisel.studies.report.viewer import surface, viewer_html, viewer_page

CHROMIUM = "/usr/bin/chromium"
ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
        "--disable-component-update", "--disable-sync", "--no-first-run",
        "--use-angle=swiftshader", "--enable-unsafe-swiftshader"]


def _prism_modes():
    """A 15 x 15 x 200 mm prism with a bending-like and an axial-like field."""
    mesh = box_tet_mesh(width_mm=15.0, depth_mm=15.0, length_mm=200.0, cells=(2, 2, 16))
    z = mesh.points_mm[:, 2] / 200.0
    bend, axial = np.zeros_like(mesh.points_mm), np.zeros_like(mesh.points_mm)
    bend[:, 0] = 1.0 - np.cos(0.5 * np.pi * z)
    axial[:, 2] = np.sin(0.5 * np.pi * z)
    return mesh, [("mode 1: bending, 100.0 Hz", bend), ("mode 2: axial, 900.0 Hz", axial)]


def _data(fragment: str) -> dict:
    block = re.search(r'<script type="application/json" id="[^"]+-data">(.*?)</script>',
                      fragment, flags=re.S)
    return json.loads(block.group(1))


def _array(b64: str, dtype: str) -> np.ndarray:
    return np.frombuffer(base64.b64decode(b64), dtype=dtype)


def test_fragment_is_self_contained_and_consistent():
    mesh, modes = _prism_modes()
    fragment = viewer_html(mesh, modes)
    assert fragment.count("<option") == 2 and "<canvas" in fragment
    assert not re.search(r"(src|href)=|https?://|@import", fragment), "no external resource"
    data = _data(fragment)
    points = _array(data["points"], "<f4").reshape(-1, 3)
    tris = _array(data["triangles"], "<u4").reshape(-1, 3)
    assert len(tris) == len(boundary_faces(mesh.tets)) and tris.max() == len(points) - 1
    for mode in data["modes"]:
        u = _array(mode["u"], "<f4").reshape(-1, 3)
        assert u.shape == points.shape
        assert np.linalg.norm(u, axis=1).max() == pytest.approx(1.0, rel=1e-6)
    assert data["length"] == pytest.approx(200.0)


def test_decimation_keeps_vertices_and_their_displacements():
    mesh = box_tet_mesh(width_mm=15.0, depth_mm=15.0, length_mm=200.0, cells=(4, 4, 40))
    full = len(boundary_faces(mesh.tets))
    ids, tris = surface(mesh, max_triangles=full // 4)
    assert len(tris) <= full // 4 * 1.1 and tris.max() == len(ids) - 1
    # the kept vertices are mesh vertices: their displacement is read at the same index
    u = mesh.points_mm * np.array([0.0, 0.0, 1.0])
    data = _data(viewer_html(mesh, [("z", u)], max_triangles=full // 4))
    shown = _array(data["modes"][0]["u"], "<f4").reshape(-1, 3)
    np.testing.assert_allclose(shown, u[ids] / np.abs(u[ids]).max(), atol=1e-6)


def test_bad_viewer_input_is_refused():
    mesh, modes = _prism_modes()
    with pytest.raises(ValueError, match="at least one mode"):
        viewer_html(mesh, [])
    with pytest.raises(ValueError, match="zero on the surface"):
        viewer_html(mesh, [("still", 0.0 * modes[0][1])])
    with pytest.raises(ValueError, match="element_id"):
        viewer_html(mesh, modes, element_id="a b")


def _browser():
    sync_api = pytest.importorskip("playwright.sync_api", reason="playwright not installed")
    if not Path(CHROMIUM).exists():
        pytest.skip(f"{CHROMIUM} not installed (apt-get install chromium)")
    return sync_api


def _canvas_pixels(root) -> np.ndarray:
    from io import BytesIO

    from PIL import Image

    png = root.locator("canvas").screenshot()
    return np.asarray(Image.open(BytesIO(png)).convert("RGB"), dtype=np.int16)


def _not_blank(pixels: np.ndarray) -> None:
    drawn = np.any(pixels < 240, axis=2)  # the background is white
    assert drawn.mean() > tol.VIEWER_DRAWN_FRACTION and pixels.std() > tol.VIEWER_PIXEL_STD


def _pages(tmp_path: Path) -> dict[str, Path]:
    """The standalone viewer page, and a report page embedding it (report_html's hook)."""
    from chisel.studies.report.html import render_html

    mesh, modes = _prism_modes()
    (tmp_path / "viewer.html").write_text(viewer_page(viewer_html(mesh, modes)))
    report = render_html("# Report\n\n[Turn the modes](viewer.html)\n\nAfter.\n", tmp_path)
    (tmp_path / "report.html").write_text(report)
    return {"viewer": tmp_path / "viewer.html", "report": tmp_path / "report.html"}


@pytest.mark.slow
@pytest.mark.parametrize(("page_name", "extra", "renderer"), [
    ("viewer", [], "webgl"), ("viewer", ["--disable-webgl"], "2d"), ("report", [], "webgl")])
def test_browser_draws_rotates_and_switches_modes(tmp_path, page_name, extra, renderer):
    sync_api = _browser()
    page_path = _pages(tmp_path)[page_name]
    with sync_api.sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, args=ARGS + extra)
        try:
            page = browser.new_page(viewport={"width": 1000, "height": 800})
            errors = []
            page.on("pageerror", lambda err: errors.append(str(err)))
            page.goto(page_path.as_uri())
            root = page.frame_locator("iframe") if page_name == "report" else page
            root.locator("input.animate").uncheck()  # a still picture at full deflection
            page.wait_for_timeout(400)
            assert root.locator("section").evaluate("s => s.dataset.renderer") == renderer
            first = _canvas_pixels(root)
            _not_blank(first)
            root.locator("select").select_option("1")
            page.wait_for_timeout(400)
            second = _canvas_pixels(root)
            _not_blank(second)
            assert np.abs(second - first).mean() > tol.VIEWER_CHANGED_MEAN
            box = root.locator("canvas").bounding_box()
            page.mouse.move(box["x"] + 300, box["y"] + 200)
            page.mouse.down()
            page.mouse.move(box["x"] + 420, box["y"] + 260, steps=5)
            page.mouse.up()
            page.wait_for_timeout(400)
            assert np.abs(_canvas_pixels(root) - second).mean() > tol.VIEWER_CHANGED_MEAN
            assert "mode 2: axial" in root.locator(".caption").inner_text() and not errors
        finally:
            browser.close()
