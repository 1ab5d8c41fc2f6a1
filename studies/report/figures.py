"""The study's pictures: mode renders (PNG, GIF, ParaView PVD, the HTML viewer) and the
matplotlib figures (PNG).

Each writer returns the typed list of what it wrote, with paths relative to the output
directory (as the report links them); every file goes through :mod:`chisel.studies.report.output`'s
atomic writers or the renderers'. The figures are drawn from the same typed results as the
report's tables.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from chisel.studies.convergence.richardson import CONVERGED_REL, ConvergenceResult
from chisel.studies.report.output import save_figure, write_text

if TYPE_CHECKING:
    from chisel.fem1d import Rod
    from chisel.geometry.slicing import SlicedProfile
    from chisel.geometry.source import SolidSource
    from chisel.studies.comparison import Comparison
    from chisel.studies.convergence.certified import CertifiedFrequencies
    from chisel.studies.damping_law import DampingLaw
    from chisel.studies.measurement import Measurement3D
    from chisel.studies.paper import PaperResult
    from chisel.studies.report.render import RenderSet
    from matplotlib.figure import Figure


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

    fig6: str | None  #: the paper's Fig. 6 reproduced (None: not for this source)
    gauge_strain: str  #: the sliced rod's gauge strain after an impact
    convergence_1d: str  #: the 1D sweep's errors
    convergence_3d: str | None  #: the certified 3D levels (None: one level, no sequence)
    fig6_3d: str | None  #: Fig. 6 3D panel: 1D vs 3D gauge strain and spectra (None: none)
    area: str  #: A(z) sliced on the solid's B-rep

    def to_dict(self) -> dict[str, str | None]:
        """JSON form."""
        return {"fig6": self.fig6, "gauge_strain": self.gauge_strain,
                "convergence_1d": self.convergence_1d, "convergence_3d": self.convergence_3d,
                "fig6_3d": self.fig6_3d, "area": self.area}


def write_renders(renders: RenderSet, out: Path, *, gif: bool) -> RenderedModes:
    """PNG per mode of ``renders`` (a :class:`chisel.studies.report.render.RenderSet`), an optional
    GIF of the first axial mode, every computed mode as a ParaView PVD, the HTML viewer."""
    from chisel.studies.report.paraview import write_mode_collection
    from chisel.studies.report.render import GIF_FRAMES, ModeLabel, render_mode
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
        render_mode(renders.mesh, renders.shapes_m[first], path=out / "renders/axial.gif",
                    label=label, window_size=(640, 480), frames=GIF_FRAMES)
        animation = "renders/axial.gif"
    return RenderedModes(modes=tuple(rows), gif=animation, vtu=vtu, viewer="viewer.html")


def write_figures(source: SolidSource, *, paper: PaperResult | None,
                  conv1d: ConvergenceResult, comparison: Comparison,
                  gauge: tuple[Measurement3D, ...] | None, out: Path) -> Figures:
    """Every figure of a study, drawn from its typed results.

    ``source``: the solid (its sliced rod's gauge strain); ``paper``: a
    :class:`chisel.studies.paper.PaperResult` (None: no Fig. 6);
    ``comparison``: a :class:`chisel.studies.comparison.Comparison` (the sliced rod's gauge
    strain under its damping law, A(z), the certified levels); ``gauge``: the Fig. 6 3D
    panel's records (None: no 3D panel).
    """
    from chisel.fem1d.rods import source_sliced_rod

    rod = source_sliced_rod(source)
    save_figure(error_figure([conv1d], title=f"1D rod: {conv1d.level_labels[0]} refined"),
                out / "convergence_1d.png", dpi=110)
    certified = comparison.certified
    if certified is not None:
        save_figure(certified_figure(certified, title=f"3D ({comparison.source.label}): "
                                     "certified graded levels"),
                    out / "convergence_3d.png", dpi=110)
    return Figures(fig6=None if paper is None else _paper_figure(paper, out),
                   gauge_strain=_gauge_strain_figure(rod, comparison.damping.law, out),
                   convergence_1d="convergence_1d.png",
                   convergence_3d=None if certified is None else "convergence_3d.png",
                   fig6_3d=None if gauge is None else _gauge_3d_figure(gauge, out),
                   area=_area_figure(comparison.profile, out))


def _paper_figure(paper: PaperResult, out: Path) -> str:
    """Fig. 6 of the paper reproduced."""
    from chisel.studies.paper import PAPER
    from chisel.studies.report.plots import strain_figure

    fig6 = strain_figure(paper.fig6, [f"xi = {x}" for x in PAPER["fig6_xi"]],
                         title="Gauge strain after an impact (paper Fig. 6)")
    save_figure(fig6, out / "fig6.png", dpi=110)
    return "fig6.png"


def _gauge_strain_figure(rod: Rod, law: DampingLaw, out: Path) -> str:
    """The gauge strain of ``rod`` (a :class:`chisel.fem1d.Rod`) after an impact under
    ``law`` (a :class:`chisel.studies.damping_law.DampingLaw`)."""
    from chisel.fem1d import gauge_strain_response
    from chisel.studies.report.plots import strain_figure

    response = gauge_strain_response(rod, law.coefficients)
    fig = strain_figure([response], [f"sliced rod, {law.source}"],
                        title="Gauge strain after an impact (the sliced rod)")
    save_figure(fig, out / "gauge_strain.png", dpi=110)
    return "gauge_strain.png"


def _area_figure(sliced: SlicedProfile, out: Path) -> str:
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


def _gauge_3d_figure(records: tuple[Measurement3D, ...], out: Path) -> str:
    """The Fig. 6 3D panel of the centred and eccentric records."""
    from chisel.studies.report.measurement_figure import measurement_figure

    labels = [f"3D quarter bridge, {r.options.eccentric_mm:g} mm eccentric" for r in records]
    fig = measurement_figure(records, labels,
                             title="Gauge strain after an impact: 1D rod vs 3D solid")
    save_figure(fig, out / "fig6_3d.png", dpi=110)
    return "fig6_3d.png"


def error_figure(results: Sequence[ConvergenceResult], *, title: str) -> Figure:
    """Log-log |f − f∞|/f∞ against DOFs, one line per (sweep, mode), with the theory slope.

    The theory line for DOFs ∝ h^{-d} (d = 1 for the rod, 3 for tets) has slope −p/d.
    Returns an unsaved matplotlib figure.
    """
    import chisel.studies.report.plots  # noqa: F401  (selects the Agg backend)
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4.8))
    for res in results:
        dim = 1.0 if res.model == "1d" else 3.0
        err = np.abs(res.relative_errors)
        for k in range(res.n_modes):
            keep = err[:, k] > 0.0
            ax.loglog(res.dofs[keep], err[keep, k], "o-", ms=4,
                      label=f"{res.model} mode {k + 1}")
        slope = -res.theory_order / dim
        x = res.dofs.astype(float)
        y0 = np.nanmax(err[0]) if np.any(err[0] > 0) else 1e-3
        ax.loglog(x, y0 * (x / x[0]) ** slope, "k--", lw=0.8,
                  label=f"{res.model}: theory DOFs^{slope:.2g}")
    ax.axhline(CONVERGED_REL, color="grey", lw=0.8, ls=":", label="0.1 %")
    ax.set_xlabel("degrees of freedom")
    ax.set_ylabel("|f − f∞| / f∞")
    ax.set_title(title, fontsize=10)
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=7, ncol=2)
    fig.tight_layout()
    return fig


def certified_figure(certified: CertifiedFrequencies, *, title: str) -> Figure:
    """Each certified level's axial frequencies against the certified value, with the error
    bar as a band: f_k / f_cert − 1 against DOFs, one line per mode (``certified``: a
    :class:`chisel.studies.convergence.certified.CertifiedFrequencies`). Unsaved."""
    import chisel.studies.report.plots  # noqa: F401  (selects the Agg backend)
    import matplotlib.pyplot as plt

    dofs = np.array([lv.dofs for lv in certified.levels], float)
    f = np.array([lv.axial_hz for lv in certified.levels])
    fig, ax = plt.subplots(figsize=(7, 4.8))
    for k, (fc, eps) in enumerate(zip(certified.frequencies_hz, certified.errors_hz,
                                      strict=True)):
        line, = ax.semilogx(dofs, 100 * (f[:, k] / fc - 1.0), "o-", ms=4,
                            label=f"axial {k + 1}: {fc:.1f} ± {eps:.1f} Hz")
        ax.fill_between(dofs[-1:] * np.array([0.8, 1.25]), -100 * eps / fc, 100 * eps / fc,
                        color=line.get_color(), alpha=0.25, lw=0)
    ax.axhline(0.0, color="grey", lw=0.8)
    ax.set_xlabel("degrees of freedom")
    ax.set_ylabel("f / f_certified − 1 [%]")
    ax.set_title(title, fontsize=10)
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=7)
    fig.tight_layout()
    return fig
