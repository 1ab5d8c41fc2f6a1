"""The stabilisation diagram of ``chisel identify --plot-stab`` (matplotlib, lazily)."""

from __future__ import annotations

MODE_MATCH = 0.005  #: a stable pole within this relative distance of a mode is drawn as it


def stabilisation_figure(result, *, title: str):
    """Poles per model order over the damped frequency: stable ones of identified modes
    (red), stable ones the significance test rejected (hollow), the rest (x); the record's
    spectrum (dB, scaled to the order axis) behind.

    ``result`` is a :class:`chisel.damping.identify.Identification`; returns the figure.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np
    from chisel.damping.spectrum import spectrum

    st, rec = result.stabilisation, result.record
    fig, ax = plt.subplots(figsize=(8, 4.5))
    spec = spectrum(rec.signal[rec.fit_start:], rec.sample_rate)
    band = (spec.frequency_hz > st.f_range_hz[0]) & (spec.frequency_hz < st.f_range_hz[1])
    db = 20 * np.log10(np.maximum(spec.magnitude[band], 1e-300))
    top = st.orders[-1].order if st.orders else 1
    ax.plot(spec.frequency_hz[band] / 1e3, (db - db.min()) / max(np.ptp(db), 1e-9) * top,
            color="0.8", lw=0.8, label="spectrum (dB, scaled)")
    found = np.array([m.f_hz for m in result.modes])
    for o in st.orders:
        near = (np.abs(o.damped_hz[:, None] - found[None, :]) < MODE_MATCH * found).any(axis=1)
        for sel, style in ((~o.stable, {"s": 6, "marker": "x", "color": "0.6", "lw": 0.6}),
                           (o.stable & ~near, {"s": 9, "facecolors": "none",
                                               "edgecolors": "C0", "lw": 0.6}),
                           (o.stable & near, {"s": 12, "color": "C3"})):
            ax.scatter(o.damped_hz[sel] / 1e3, np.full(int(sel.sum()), o.order), **style)
    ax.scatter([], [], s=12, color="C3", label="stable, identified mode")
    ax.scatter([], [], s=9, facecolors="none", edgecolors="C0", lw=0.6,
               label="stable, not significant (noise)")
    ax.scatter([], [], s=6, marker="x", color="0.6", lw=0.6, label="not stable")
    ax.set_xlabel("damped frequency [kHz]")
    ax.set_ylabel("model order")
    ax.set_title(f"{title}: {len(result.modes)} mode(s) identified", fontsize=9, loc="left")
    ax.legend(fontsize=7, loc="lower right")
    fig.tight_layout()
    return fig
