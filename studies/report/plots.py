"""Matplotlib figures (Agg backend, no display), each returned unsaved to the caller."""

from __future__ import annotations

from collections.abc import Sequence

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
from chisel.fem1d import StrainResponse
from matplotlib.figure import Figure


def strain_figure(
    responses: Sequence[StrainResponse], labels: Sequence[str], *, title: str
) -> Figure:
    """Gauge strain vs time, one panel per response (the paper's Fig. 6 layout)."""
    fig, axes = plt.subplots(len(responses), 1, figsize=(8, 2.2 * len(responses) + 0.8),
                             sharex=True, squeeze=False)
    for ax, r, label in zip(axes[:, 0], responses, labels, strict=True):
        ax.plot(r.time * 1e3, r.strain * 1e6, lw=0.8)
        ax.set_ylabel("strain [µε]")
        ax.set_title(label, fontsize=9, loc="left")
        ax.grid(alpha=0.3)
    axes[-1, 0].set_xlabel("time [ms]")
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    return fig
