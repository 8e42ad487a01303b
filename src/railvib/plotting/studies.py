"""Figures of the paper's studies."""

from __future__ import annotations

import numpy as np

from railvib.plotting.modes import figure


def _k_label(k: float) -> str:
    return "rigid" if k >= 1e9 else f"k = {k / 1e3:.0f} kN/m"


def family(ds, var: str, ylabel: str):
    """One panel per unit mass, one curve per mount stiffness, against frequency (log y)."""
    masses = ds["unit_mass"].values
    fig = figure(figsize=(10, 4))
    axes = fig.subplots(1, len(masses), sharey=True)
    f = ds["frequency"].values
    for ax, m in zip(np.atleast_1d(axes), masses):
        for k in ds["mount_stiffness"].values:
            ax.semilogy(f, ds[var].sel(unit_mass=m, mount_stiffness=k).values, lw=1, label=_k_label(k))
        if "bending_frequency" in ds:
            for fb in ds["bending_frequency"].sel(unit_mass=m).values:
                ax.axvline(fb, color="grey", ls=":", lw=0.8)
        ax.set_title(f"unit {m:.0f} kg")
        ax.set_xlabel("frequency (Hz)")
        ax.grid(True, which="both", alpha=0.3)
    np.atleast_1d(axes)[0].set_ylabel(ylabel)
    np.atleast_1d(axes)[-1].legend(fontsize=7)
    fig.tight_layout()
    return fig


def against_stiffness(ds, vars_labels, title: str, bending_hz: float | None = None):
    """Peak and r.m.s. metrics against mount stiffness, with the suspension frequency on a second axis."""
    k = ds["mount_stiffness"].values
    fig = figure(figsize=(8, 4.5))
    ax = fig.add_subplot()
    for var, label in vars_labels:
        ax.loglog(k, ds[var].values, marker="o", ms=3, label=label)
    ax.set_xlabel("mount stiffness per mount, static (N/m)")
    ax.set_ylabel("acceleration (m/s²)")
    ax.grid(True, which="both", alpha=0.3)
    ax2 = ax.twinx()
    ax2.loglog(k, ds["suspension_frequency"].values, color="k", ls="--", lw=1, label="unit suspension frequency")
    if bending_hz is not None:
        ax2.axhline(bending_hz, color="r", ls=":", lw=1, label=f"carbody bending 1 ({bending_hz:.2f} Hz)")
    ax2.set_ylabel("frequency (Hz)")
    h1, l1 = ax.get_legend_handles_labels()
    h2, l2 = ax2.get_legend_handles_labels()
    ax.legend(h1 + h2, l1 + l2, fontsize=7, loc="upper left")
    ax.set_title(title)
    fig.tight_layout()
    return fig


def time_histories(ds, var: str, ylabel: str, title: str):
    """One curve per case against time."""
    fig = figure(figsize=(9, 4))
    ax = fig.add_subplot()
    t = ds["time"].values
    for k in ds["case_stiffness"].values:
        ax.plot(t, ds[var].sel(case_stiffness=k).values, lw=0.8, label=_k_label(k))
    ax.set_xlabel("time (s)")
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    return fig


def curves(x, ys: dict, xlabel: str, ylabel: str, title: str, logy: bool = True, logx: bool = False, vlines=()):
    """Generic family of curves."""
    fig = figure(figsize=(8, 4.5))
    ax = fig.add_subplot()
    for label, y in ys.items():
        ax.plot(x, y, lw=1, label=label)
    if logy:
        ax.set_yscale("log")
    if logx:
        ax.set_xscale("log")
    for v in vlines:
        ax.axvline(v, color="grey", ls=":", lw=0.8)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    return fig
