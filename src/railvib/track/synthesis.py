"""Track irregularity profiles: synthesis from a one-sided PSD, and measured profiles from files.

Synthesis (random phase, sum of cosines) follows railvib's reference note ``standards.md`` §3.5:

.. math::  z(x) = Σ_k a_k \\cos(2π n_k x + φ_k),   a_k = \\sqrt{2 σ_k^2},   φ_k ~ U(0, 2π)

where ``σ_k² = ∫ S(n) dn`` over line k's frequency bin clipped to the band. Using the bin integral
(instead of ``S(n_k) Δn``) makes the lines' variances add up exactly to ``∫_band S(n) dn``.

``method="ifft"`` puts the lines on the FFT grid ``n_k = k/(N Δx)`` and sums them with one inverse
FFT; the profile is then periodic with period ``N Δx`` (one spacing more than ``length``) and its
sample variance equals the band integral to rounding. ``method="harmonic"`` sums ``n_lines``
cosines on an equal-width grid over the band directly (slower; its expected variance is the band
integral and a single sample deviates from it by a few per cent).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

import numpy as np
import xarray as xr
from numpy.typing import ArrayLike, NDArray

from railvib.errors import AnalysisError, SpecError
from railvib.track._numerics import bin_integrals, read_two_columns
from railvib.track.spectra import CHANNELS, TrackSpectrum, check_band, check_channel

__all__ = ["MIN_SAMPLES", "TrackProfile", "load_profile_csv", "profile_from_samples", "synthesize_profile"]

MIN_SAMPLES = 16
"""Fewest samples accepted for a measured profile."""


@dataclass(frozen=True, eq=False)
class TrackProfile:
    """An irregularity profile sampled uniformly along the track.

    Attributes
    ----------
    position : ndarray
        Positions along the track in m, uniformly spaced and increasing.
    value : ndarray
        Irregularity in m (meaning per :attr:`channel`, see :data:`railvib.track.CHANNELS`).
    channel : str
        Irregularity channel.
    source : str
        Spectrum name or file the profile comes from.
    attrs : dict
        Metadata (band in cycles/m, method, seed, standard, expected variance in m²...).
    """

    position: NDArray[np.float64]
    value: NDArray[np.float64]
    channel: str
    source: str
    attrs: dict[str, Any] = field(default_factory=dict)

    @property
    def spacing(self) -> float:
        """Sample spacing in m."""
        return float(self.position[1] - self.position[0])

    @property
    def length(self) -> float:
        """Distance from the first to the last sample in m."""
        return float(self.position[-1] - self.position[0])

    def variance(self) -> float:
        """Sample variance in m² (about the mean)."""
        return float(np.var(self.value))

    def rms(self) -> float:
        """Sample r.m.s. in m (about the mean)."""
        return float(np.std(self.value))

    def at(self, x: ArrayLike) -> NDArray[np.float64]:
        """Linearly interpolated value at positions ``x`` (m) inside the profile."""
        xq = np.asarray(x, dtype=float)
        if np.any(xq < self.position[0]) or np.any(xq > self.position[-1]):
            raise AnalysisError(
                f"profile {self.source!r}: position outside [{self.position[0]}, {self.position[-1]}] m"
            )
        return np.interp(xq, self.position, self.value)

    def to_dataarray(self) -> xr.DataArray:
        """The profile as an :class:`xarray.DataArray` with coordinate ``position`` (m)."""
        attrs = {"units": "m", "channel": self.channel, "source": self.source}
        attrs.update({k: (list(v) if isinstance(v, tuple) else v) for k, v in self.attrs.items() if v is not None})
        return xr.DataArray(
            self.value,
            coords={"position": ("position", self.position, {"units": "m", "long_name": "position along track"})},
            dims=("position",),
            name=self.channel,
            attrs=attrs,
        )


def _grid(length: float, spacing: float, owner: str) -> tuple[int, NDArray[np.float64]]:
    for key, v in (("length", length), ("spacing", spacing)):
        if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
            raise AnalysisError(f"{owner}: {key}={v!r} m must be a finite number > 0")
    n_points = int(math.floor(length / spacing + 1e-9)) + 1
    if n_points < MIN_SAMPLES:
        raise AnalysisError(f"{owner}: length={length} m / spacing={spacing} m gives {n_points} samples, need ≥ {MIN_SAMPLES}")
    return n_points, np.arange(n_points) * spacing


def synthesize_profile(
    spectrum: TrackSpectrum,
    length: float,
    spacing: float,
    *,
    seed: int | np.random.Generator | None = None,
    band: tuple[float, float] | None = None,
    method: Literal["ifft", "harmonic"] = "ifft",
    n_lines: int = 2000,
) -> TrackProfile:
    """Random-phase profile with the one-sided PSD of ``spectrum`` in ``band``.

    Parameters
    ----------
    spectrum : TrackSpectrum
        Any track spectrum (m²/(cycle/m) over cycles/m).
    length, spacing : float
        Profile length and sample spacing in m; samples at ``0, spacing, …, ≤ length``.
    seed : int or numpy.random.Generator, optional
        Seed for the phases; the same seed gives the same profile.
    band : (float, float), optional
        Spatial-frequency band in cycles/m; default and limit: ``spectrum.band``.
    method : {"ifft", "harmonic"}
        Inverse FFT on the FFT grid (fast, periodic) or a direct sum of ``n_lines`` cosines.
    n_lines : int
        Number of cosines for ``method="harmonic"``.

    Raises
    ------
    AnalysisError
        When the band lies outside the spectrum's valid band, the length is shorter than the
        longest wavelength, the spacing exceeds half the shortest wavelength, or the settings are bad.
    """
    owner = f"profile synthesis from {spectrum.name!r}"
    lo, hi = spectrum.band if band is None else check_band(band, owner)
    vlo, vhi = spectrum.band
    if lo < vlo * (1 - 1e-12) or hi > vhi * (1 + 1e-12):
        raise AnalysisError(
            f"{owner}: band=({lo:g}, {hi:g}) cycles/m must lie inside the valid band ({vlo:g}, {vhi:g});"
            " use spectrum.with_band(...) to extrapolate on purpose"
        )
    n_points, position = _grid(length, spacing, owner)
    if hi * spacing >= 0.5:
        raise AnalysisError(
            f"{owner}: spacing={spacing} m must be < half the shortest wavelength {1 / hi:g} m"
        )
    rng = np.random.default_rng(seed)
    if method == "ifft":
        period = n_points * spacing
        if period < 1.0 / lo * (1 - 1e-9):
            raise AnalysisError(
                f"{owner}: length={length} m must be ≥ the longest wavelength {1 / lo:g} m of the band"
            )
        dn = 1.0 / period
        k = np.arange(max(1, math.floor(lo / dn + 0.5)), math.floor(hi / dn + 0.5) + 1)
        if k[-1] > (n_points - 1) // 2:
            raise AnalysisError(f"{owner}: spacing={spacing} m too coarse for the band's top {hi:g} cycles/m")
        edges = np.clip(np.append(k - 0.5, k[-1] + 0.5) * dn, lo, hi)
        var_k = bin_integrals(spectrum._psd, edges)
        spectrum_lines = np.zeros(n_points // 2 + 1, dtype=complex)
        phase = rng.uniform(0.0, 2.0 * math.pi, size=k.size)
        spectrum_lines[k] = 0.5 * n_points * np.sqrt(2.0 * var_k) * np.exp(1j * phase)
        value = np.fft.irfft(spectrum_lines, n=n_points)
    elif method == "harmonic":
        if not (isinstance(n_lines, (int, np.integer)) and n_lines >= 1):
            raise AnalysisError(f"{owner}: n_lines={n_lines!r} must be an integer ≥ 1")
        edges = np.linspace(lo, hi, n_lines + 1)
        n_k = 0.5 * (edges[1:] + edges[:-1])
        var_k = bin_integrals(spectrum._psd, edges)
        amp = np.sqrt(2.0 * var_k)
        phase = rng.uniform(0.0, 2.0 * math.pi, size=n_lines)
        value = np.zeros(n_points)
        chunk = max(1, 2_000_000 // n_points)
        for i in range(0, n_lines, chunk):
            sl = slice(i, i + chunk)
            value += np.cos(np.outer(position, 2.0 * math.pi * n_k[sl]) + phase[sl]) @ amp[sl]
    else:
        raise AnalysisError(f"{owner}: method={method!r} is not one of ifft, harmonic")
    return TrackProfile(
        position=position,
        value=value,
        channel=spectrum.channel,
        source=spectrum.name,
        attrs={
            "standard": spectrum.standard,
            "band": (lo, hi),
            "band_units": "cycles/m",
            "method": method,
            "seed": seed if isinstance(seed, int) else None,
            "expected_variance": float(var_k.sum()),
        },
    )


def profile_from_samples(
    position: ArrayLike,
    value: ArrayLike,
    channel: str = "vertical",
    source: str = "samples",
    *,
    min_length: float = 0.0,
    rtol: float = 1e-3,
) -> TrackProfile:
    """A measured profile from arrays, checked for uniform, increasing sampling.

    ``position`` in m, ``value`` in m. Steps may differ from their median by at most ``rtol``
    (relative); resample unevenly spaced data first. Raises :class:`SpecError` on bad data.
    """
    check_channel(channel, CHANNELS, owner=f"profile {source!r}")
    x = np.asarray(position, dtype=float)
    z = np.asarray(value, dtype=float)
    where = f"profile {source!r}"
    if x.ndim != 1 or x.shape != z.shape:
        raise SpecError(f"{where}: position and value must be 1-D of equal length, got {x.shape} and {z.shape}")
    if x.size < MIN_SAMPLES:
        raise SpecError(f"{where}: {x.size} samples is too short, need ≥ {MIN_SAMPLES}")
    if not (np.all(np.isfinite(x)) and np.all(np.isfinite(z))):
        raise SpecError(f"{where}: position and value must be finite numbers")
    step = np.diff(x)
    bad = np.flatnonzero(step <= 0)
    if bad.size:
        i = int(bad[0]) + 1
        raise SpecError(
            f"{where}: position row {i + 1} = {x[i]} m must be > previous {x[i - 1]} m (strictly increasing)"
        )
    h = float(np.median(step))
    uneven = np.flatnonzero(np.abs(step - h) > rtol * h)
    if uneven.size:
        i = int(uneven[0])
        raise SpecError(
            f"{where}: uneven sampling, step {step[i]:g} m after row {i + 1} vs median {h:g} m"
            f" (tolerance {rtol:g}); resample to a uniform spacing"
        )
    if x[-1] - x[0] < min_length:
        raise SpecError(f"{where}: length {x[-1] - x[0]:g} m is too short, need ≥ {min_length:g} m")
    return TrackProfile(position=x.copy(), value=z.copy(), channel=channel, source=source,
                        attrs={"method": "measured"})


def load_profile_csv(
    path: str | Path,
    channel: str = "vertical",
    *,
    value_scale: float = 1.0,
    min_length: float = 0.0,
    rtol: float = 1e-3,
) -> TrackProfile:
    """A measured profile from a CSV file: column 1 position (m), column 2 value.

    ``value_scale`` converts column 2 to m (e.g. ``1e-3`` for mm). See :func:`profile_from_samples`
    for the checks.
    """
    if not (math.isfinite(value_scale) and value_scale > 0):
        raise SpecError(f"profile file '{path}': value_scale={value_scale!r} must be > 0")
    x, z = read_two_columns(path, "profile")
    return profile_from_samples(x, z * value_scale, channel, source=str(path), min_length=min_length, rtol=rtol)
