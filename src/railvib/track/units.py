"""Spatial and temporal frequency units for track irregularity spectra.

Conventions (used by every module of :mod:`railvib.track`):

- ``n`` is the spatial frequency in cycles/m (``n = 1/λ``); ``Ω = 2π n`` is the spatial angular
  frequency in rad/m; a vehicle running at speed ``V`` (m/s) sees the temporal frequency ``f = V n``
  (Hz) and ``ω = V Ω`` (rad/s).
- PSDs are **one-sided**. Equal variance in each band gives ``S_n(n) = 2π S_Ω(Ω)``,
  ``S_t(f) = S_n(n)/V`` and ``S_t(ω) = S_Ω(Ω)/V``.
- At the package interface a spatial PSD is in m²/(cycle/m) and a temporal PSD in m²/Hz.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from railvib.errors import AnalysisError

__all__ = [
    "angular_to_cycles",
    "cycles_to_angular",
    "psd_angular_to_cycles",
    "psd_cycles_to_angular",
    "spatial_frequency",
    "spatial_psd",
    "temporal_frequency",
    "temporal_psd",
    "wavelength_to_cycles",
]

TWO_PI = 2.0 * math.pi


def _check_speed(speed: float) -> float:
    v = float(speed)
    if not math.isfinite(v) or v <= 0.0:
        raise AnalysisError(f"speed={speed!r} m/s must be a finite number > 0")
    return v


def cycles_to_angular(n: ArrayLike) -> NDArray[np.float64]:
    """Spatial frequency in cycles/m → rad/m (``Ω = 2π n``)."""
    return TWO_PI * np.asarray(n, dtype=float)


def angular_to_cycles(omega: ArrayLike) -> NDArray[np.float64]:
    """Spatial angular frequency in rad/m → cycles/m (``n = Ω/2π``)."""
    return np.asarray(omega, dtype=float) / TWO_PI


def wavelength_to_cycles(wavelength: ArrayLike) -> NDArray[np.float64]:
    """Wavelength in m → spatial frequency in cycles/m (``n = 1/λ``)."""
    lam = np.asarray(wavelength, dtype=float)
    if np.any(~(lam > 0)):
        raise AnalysisError(f"wavelength={wavelength!r} m must be > 0")
    return 1.0 / lam


def psd_angular_to_cycles(s_omega: ArrayLike) -> NDArray[np.float64]:
    """One-sided PSD per rad/m → per cycle/m (``S_n = 2π S_Ω``), keeping the variance."""
    return TWO_PI * np.asarray(s_omega, dtype=float)


def psd_cycles_to_angular(s_n: ArrayLike) -> NDArray[np.float64]:
    """One-sided PSD per cycle/m → per rad/m (``S_Ω = S_n/2π``), keeping the variance."""
    return np.asarray(s_n, dtype=float) / TWO_PI


def temporal_frequency(n: ArrayLike, speed: float) -> NDArray[np.float64]:
    """Temporal frequency (Hz) seen at ``speed`` (m/s) for spatial frequency ``n`` (cycles/m)."""
    return _check_speed(speed) * np.asarray(n, dtype=float)


def spatial_frequency(freq: ArrayLike, speed: float) -> NDArray[np.float64]:
    """Spatial frequency (cycles/m) that gives temporal frequency ``freq`` (Hz) at ``speed`` (m/s)."""
    return np.asarray(freq, dtype=float) / _check_speed(speed)


def temporal_psd(s_n: ArrayLike, speed: float) -> NDArray[np.float64]:
    """Spatial PSD in m²/(cycle/m) → temporal PSD in m²/Hz at ``speed`` (``S_t(f) = S_n(n)/V``).

    Evaluate ``s_n`` at ``n = f/V`` (see :func:`spatial_frequency`).
    """
    return np.asarray(s_n, dtype=float) / _check_speed(speed)


def spatial_psd(s_t: ArrayLike, speed: float) -> NDArray[np.float64]:
    """Temporal PSD in m²/Hz at ``speed`` → spatial PSD in m²/(cycle/m) (``S_n = V S_t``)."""
    return np.asarray(s_t, dtype=float) * _check_speed(speed)
