"""The study's pictures: mode renders (PNG, GIF, ParaView PVD, the HTML viewer) and the
matplotlib figures (PNG).

Each writer returns the typed list of what it wrote, with paths relative to the output
directory (as the report links them); every file goes through :mod:`chisel.studies.report.output`'s
atomic writers or the renderers'. The figures are drawn from the same typed results as the
report's tables.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from chisel.fem1d import PAPER_ELEMENTS
from chisel.studies.convergence.richardson import ConvergenceResult, error_figure
from chisel.studies.report.output import save_figure, write_text


@dataclass(frozen=True, kw_only=True)
class RenderedMode:
    """One rendered 3D mode."""

    mode: int  #: 3D mode number (1-based)
    kind: str  #: its kind
    f_hz: float  #: its frequency [Hz]
    png: str  #: picture, relative to the output directory

    def to_dict(self) -> dict[str, Any]:
        """JSON form."""
        return {"mode": self.mode, "kind": self.kind, "f_hz": self.f_hz, "png": self.png}


@dataclass(frozen=True, kw_only=True)
class RenderedModes:
    """The mode pictures of a study."""

    modes: tuple[RenderedMode, ...]  #: one PNG per mode
    gif: str | None  #: animation of the first axial mode (None: not made)
    vtu: str  #: every computed mode, a ParaView collection (``.pvd``)
    viewer: str  #: the interactive viewer of the drawn modes (standalone ``.html``)

    def to_dict(self) -> dict[str, Any]:
        """JSON form."""
        return {"modes": [m.to_dict() for m in self.modes], "gif": self.gif, "vtu": self.vtu,
                "viewer": self.viewer}


@dataclass(frozen=True, kw_only=True)
class Figures:
    """The matplotlib figures of a study, relative to the output directory."""

    fig6: str  #: the paper's Fig. 6 reproduced
    convergence_1d: str  #: the 1D sweep's errors
    convergence_3d: str  #: the 3D sweeps' errors
    fig6_3d: str | None = None  #: Fig. 6 3D panel: 1D vs 3D gauge strain and spectra
    area: str | None = None  #: A(z) sliced on a STEP chisel's B-rep (None: not a STEP study)

    def to_dict(self) -> dict[str, str | None]:
        """JSON form."""
        return {"fig6": self.fig6, "convergence_1d": self.convergence_1d,
                "convergence_3d": self.convergence_3d, "fig6_3d": self.fig6_3d,
                "area": self.area}


def write_renders(renders: Any, out: Path, *, gif: bool) -> RenderedModes:
    """PNG per mode of ``renders`` (a :class:`chisel.studies.report.render.RenderSet`), an optional
    GIF of the first axial mode, every computed mode as a ParaView PVD, the HTML viewer."""
    from chisel.studies.report.paraview import write_mode_collection
    from chisel.studies.report.render import ModeLabel, render_mode, render_mode_gif
    from chisel.studies.report.viewer import render_set_viewer, viewer_page

    rows = []
    for n, kind, f, u in zip(renders.numbers, renders.kinds, renders.frequencies_hz,
                             renders.shapes_m, strict=True):
        name = f"renders/mode_{n:02d}_{kind}.png"
        render_mode(renders.mesh, u, path=out / name,
                    label=ModeLabel(number=n, kind=kind, frequency_hz=float(f)))
        rows.append(RenderedMode(mode=n, kind=kind, f_hz=float(f), png=name))
    vtu = str(write_mode_collection(renders.modes, out / "paraview").relative_to(out))
    write_text(out / "viewer.html", viewer_page(render_set_viewer(renders)))
    first = next((i for i, k in enumerate(renders.kinds) if k == "axial"), None)
    animation = None
    if gif and first is not None:
        label = ModeLabel(number=renders.numbers[first], kind="axial",
                          frequency_hz=float(renders.frequencies_hz[first]))
        render_mode_gif(renders.mesh, renders.shapes_m[first], path=out / "renders/axial.gif",
                        label=label)
        animation = "renders/axial.gif"
    return RenderedModes(modes=tuple(rows), gif=animation, vtu=vtu, viewer="viewer.html")


def _convergence_figures(conv1d: ConvergenceResult, conv3d: Any, out: Path,
                         title_1d: str) -> None:
    save_figure(error_figure([conv1d], title=title_1d), out / "convergence_1d.png", dpi=110)
    save_figure(error_figure(list(conv3d.sweeps),
                             title=f"3D ({conv3d.solid}): nested refinement"),
                out / "convergence_3d.png", dpi=110)


def write_figures(paper: Any, conv1d: ConvergenceResult, conv3d: Any, out: Path) -> Figures:
    """Fig. 6 of the paper (``paper``: a :class:`chisel.studies.paper.PaperResult`) and the 1D
    and 3D convergence plots (``conv3d``: a
    :class:`chisel.studies.convergence.nested.Convergence3DResult`, the analyses its table
    shows)."""
    from chisel.studies.paper import PAPER
    from chisel.studies.report.plots import strain_figure

    fig6 = strain_figure(paper.fig6, [f"xi = {x}" for x in PAPER["fig6_xi"]],
                         title="Gauge strain after an impact (paper Fig. 6)")
    save_figure(fig6, out / "fig6.png", dpi=110)
    base = "/".join(str(n) for n in PAPER_ELEMENTS)
    _convergence_figures(conv1d, conv3d, out, f"1D rod: {base} elements doubled")
    return Figures(fig6="fig6.png", convergence_1d="convergence_1d.png",
                   convergence_3d="convergence_3d.png")


def write_cad_figures(rod: Any, law: Any, conv1d: ConvergenceResult, conv3d: Any,
                      out: Path) -> Figures:
    """A STEP chisel's figures: the gauge strain of its rod (``rod``: a
    :class:`chisel.fem1d.Rod`) after an impact under ``law`` (a
    :class:`chisel.studies.damping_law.DampingLaw`), and the convergence plots."""
    from chisel.fem1d import gauge_strain_response
    from chisel.studies.report.plots import strain_figure

    response = gauge_strain_response(rod, law.coefficients)
    fig = strain_figure([response], [f"converged rod, {law.source}"],
                        title="Gauge strain after an impact (this chisel's rod)")
    save_figure(fig, out / "gauge_strain.png", dpi=110)
    _convergence_figures(conv1d, conv3d, out, "1D rod: elements halved")
    return Figures(fig6="gauge_strain.png", convergence_1d="convergence_1d.png",
                   convergence_3d="convergence_3d.png")


def write_area_figure(sliced: Any, out: Path) -> str:
    """A(z) of a :class:`chisel.geometry.slicing.SlicedProfile`, its sections shaded."""
    import chisel.studies.report.plots  # noqa: F401  (selects the Agg backend)
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(8, 3.6))
    p = sliced.profile  # each piece's two ends, in order: a jump draws as a vertical step
    ax.plot(1e3 * np.column_stack([p.z[:-1], p.z[1:]]).ravel(),
            1e6 * np.column_stack([p.area_lo, p.area_hi]).ravel(), "C0-", lw=1.2)
    for i, s in enumerate(sliced.sections):
        ax.axvspan(1e3 * s.z_bottom_m, 1e3 * s.z_top_m, color=f"C{i % 2 + 1}", alpha=0.12,
                   lw=0)
        ax.text(1e3 * (s.z_bottom_m + s.z_top_m) / 2, 0.02, s.name.removeprefix("section"),
                ha="center", va="bottom", fontsize=8, transform=ax.get_xaxis_transform())
    ax.set_xlabel("z above the clamp face [mm]")
    ax.set_ylabel("A(z) [mm²]")
    ax.set_title(f"Sliced on the B-rep ({sliced.samples} slices); shaded and numbered: the "
                 "sections found",
                 fontsize=9)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    save_figure(fig, out / "area.png", dpi=110)
    return "area.png"


def write_gauge_figure(records: Any, out: Path) -> str | None:
    """The Fig. 6 3D panel of the centred and eccentric records (None: no records)."""
    from chisel.studies.report.measurement_figure import measurement_figure

    if not records:
        return None
    labels = [f"3D quarter bridge, {r.options.eccentric_mm:g} mm eccentric" for r in records]
    fig = measurement_figure(records, labels,
                             title="Gauge strain after an impact: 1D rod vs 3D solid")
    save_figure(fig, out / "fig6_3d.png", dpi=110)
    return "fig6_3d.png"
