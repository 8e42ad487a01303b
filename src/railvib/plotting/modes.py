"""Mode shape figures."""

from __future__ import annotations

import numpy as np


def figure(*args, **kwargs):
    """A matplotlib Figure on the Agg backend (no screen needed)."""
    import matplotlib

    matplotlib.use("Agg", force=False)
    from matplotlib.figure import Figure

    return Figure(*args, **kwargs)


def plot_mode_shapes(modes, system, length: float, max_modes: int = 8, points: int = 101):
    """Carbody vertical mode shapes of the modes with most carbody energy; returns the Figure."""
    x = np.linspace(0.0, length, points)
    shapes = modes.along(system, x)
    share = modes.data["energy"].sel(body="carbody").values
    pick = np.argsort(-share)[:max_modes]
    pick = np.sort(pick)
    fig = figure(figsize=(8, 4.5))
    ax = fig.add_subplot()
    for i in pick:
        y = shapes.values[i]
        peak = np.max(np.abs(y)) or 1.0
        ax.plot(x, y / peak, label=f"{modes.labels[i]} {modes.frequency_hz[i]:.2f} Hz")
    ax.axhline(0, color="k", lw=0.5)
    ax.set_xlabel("x from the front end (m)")
    ax.set_ylabel("vertical displacement (normalised)")
    ax.set_title("Carbody mode shapes")
    ax.legend(fontsize=7, ncol=2)
    fig.tight_layout()
    return fig

