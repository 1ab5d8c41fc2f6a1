"""The Fig. 6 3D panel: 1D vs 3D gauge strain and their spectra, lateral peaks labelled by mode."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from chisel.studies.measurement import Measurement3D
from matplotlib.figure import Figure

#: A bending or torsion mode is labelled when its amplitude at the gauge exceeds this fraction
#: of the largest axial amplitude (1 %: the floor a centred blow stays below, see README).
LABEL_FLOOR = 1e-2
_SHORT = {"bending": "B", "torsional": "T", "mixed": "M"}


def spectrum_db(strain: np.ndarray, sample_rate: float) -> tuple[np.ndarray, np.ndarray]:
    """(f [Hz], |FFT| [dB re its max]) of a record, Hann-windowed."""
    window = np.hanning(len(strain))
    mag = np.abs(np.fft.rfft(strain * window))
    return np.fft.rfftfreq(len(strain), 1.0 / sample_rate), 20 * np.log10(mag / mag.max() + 1e-12)


def lateral_peaks(m: Measurement3D) -> list[tuple[float, str]]:
    """(f [Hz], label) of the bending/torsion/mixed modes the gauge sees above the floor."""
    axial = max((abs(c.amplitude) for c in m.modes if c.kind == "axial"), default=0.0)
    return [(c.frequency_hz, f"{_SHORT[c.kind]}{i + 1}") for i, c in enumerate(m.modes)
            if c.kind in _SHORT and abs(c.amplitude) > LABEL_FLOOR * axial]


def measurement_figure(records: Sequence[Measurement3D], labels: Sequence[str], *,
                       title: str) -> Figure:
    """Gauge strain vs time (top) and spectra (bottom): the 1D rod of the first record, then
    each 3D record; lateral modes above :data:`LABEL_FLOOR` marked ``B``/``T``/``M`` + index."""
    import matplotlib.pyplot as plt

    fig, (top, bottom) = plt.subplots(2, 1, figsize=(9, 7))
    first = records[0]
    fs = first.options.sample_rate
    series = [("1D rod", first.strain_1d)] + [(lab, r.strain) for r, lab in
                                              zip(records, labels, strict=True)]
    for name, y in series:
        top.plot(first.time * 1e3, y * 1e6, lw=0.8, label=name)
        f, db = spectrum_db(y, fs)
        bottom.plot(f / 1e3, db, lw=0.8, label=name)
    for r in records:
        for f_hz, text in lateral_peaks(r):
            bottom.axvline(f_hz / 1e3, color="0.6", lw=0.5, ls=":")
            bottom.text(f_hz / 1e3, 2, text, rotation=90, fontsize=7, ha="center", va="bottom")
    top.set(xlabel="time [ms]", ylabel="strain [µε]")
    bottom.set(xlabel="frequency [kHz]", ylabel="|FFT| [dB]", ylim=(-80, 12),
               xlim=(0, first.options.cutoff_hz / 1e3))
    for ax, where in ((top, "upper right"), (bottom, "lower left")):
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8, loc=where)
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    return fig
