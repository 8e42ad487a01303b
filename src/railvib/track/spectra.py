"""Track irregularity spectra: the common interface, user tables and the registry.

Every spectrum is a small frozen object with a ``name``, a ``channel`` (one of :data:`CHANNELS`),
a valid ``band`` of spatial frequency in cycles/m, the ``standard`` (edition) it comes from and a
vectorised :meth:`TrackSpectrum.psd`.

Conventions at the interface (whatever the source's units were; each class says what they were):

- argument: spatial frequency ``n`` in cycles/m (``n = 1/λ``), must be > 0;
- value: **one-sided** PSD in m²/(cycle/m), so that the variance in a band is ``∫ S(n) dn``;
- channels ``vertical`` (vertical profile, m), ``alignment`` (lateral alignment, m),
  ``cross_level`` (height difference between the two rails, m) and ``gauge`` (gauge deviation, m).

The built-in spectra are in :mod:`railvib.track.german`, :mod:`railvib.track.fra` and
:mod:`railvib.track.china`; :func:`spectrum` picks one by name.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from railvib.errors import AnalysisError, SpecError
from railvib.track._numerics import band_integral, read_two_columns
from railvib.track.units import TWO_PI, spatial_frequency, temporal_psd

__all__ = [
    "CHANNELS",
    "SpectrumInfo",
    "TabulatedSpectrum",
    "TrackSpectrum",
    "list_spectra",
    "load_spectrum_csv",
    "spectrum",
    "spectrum_names",
]

CHANNELS: tuple[str, ...] = ("vertical", "alignment", "cross_level", "gauge")
"""Irregularity channels, in the order used everywhere in railvib."""


def check_channel(channel: str, allowed: tuple[str, ...] = CHANNELS, owner: str = "track spectrum") -> str:
    if channel not in allowed:
        raise SpecError(f"{owner}: channel={channel!r} is not one of {', '.join(allowed)}")
    return channel


def check_band(band: tuple[float, float], owner: str) -> tuple[float, float]:
    try:
        lo, hi = (float(b) for b in band)
    except (TypeError, ValueError):
        raise AnalysisError(f"{owner}: band={band!r} must be two spatial frequencies in cycles/m") from None
    if not (math.isfinite(lo) and math.isfinite(hi) and 0.0 < lo < hi):
        raise AnalysisError(f"{owner}: band=({lo}, {hi}) cycles/m must satisfy 0 < low < high")
    return lo, hi


@dataclass(frozen=True)
class TrackSpectrum:
    """Base of all track irregularity spectra (one-sided, m²/(cycle/m) over cycles/m).

    Attributes
    ----------
    name : str
        Registry name, e.g. ``"german-low"``.
    channel : str
        One of :data:`CHANNELS`.
    band : tuple of float
        Valid band ``(n_min, n_max)`` in cycles/m; see :meth:`with_band` to change it deliberately.
    standard : str
        The source and its edition.
    source_units : str
        Units of the source formula, converted to SI at the interface.
    note : str
        Caveats about the source (empty when none).
    """

    name: str
    channel: str
    band: tuple[float, float]
    standard: str
    source_units: str
    note: str = ""

    def __post_init__(self) -> None:
        check_channel(self.channel, owner=f"spectrum {self.name!r}")
        object.__setattr__(self, "band", check_band(self.band, f"spectrum {self.name!r}"))

    # -- to be provided by subclasses -------------------------------------------------------------
    def _psd(self, n: NDArray[np.float64]) -> NDArray[np.float64]:  # pragma: no cover - abstract
        raise NotImplementedError

    def breakpoints(self) -> tuple[float, ...]:
        """Spatial frequencies (cycles/m) where the formula changes (for accurate integration)."""
        return ()

    # -- public interface -------------------------------------------------------------------------
    def psd(self, spatial_frequency: ArrayLike) -> NDArray[np.float64]:
        """One-sided PSD in m²/(cycle/m) at ``spatial_frequency`` (cycles/m, > 0), vectorised.

        The formula is evaluated also outside :attr:`band`; :attr:`band` only says where the source
        is valid (synthesis and :meth:`variance` use it).
        """
        n = np.asarray(spatial_frequency, dtype=float)
        if np.any(~(n > 0)) or np.any(~np.isfinite(n)):
            raise AnalysisError(
                f"spectrum {self.name!r}: spatial_frequency must be finite and > 0 cycles/m"
                f" (got min {np.min(n) if n.size else 'empty'})"
            )
        return self._psd(n)

    def psd_angular(self, omega: ArrayLike) -> NDArray[np.float64]:
        """One-sided PSD in m²/(rad/m) at spatial angular frequency ``omega`` (rad/m)."""
        return self.psd(np.asarray(omega, dtype=float) / TWO_PI) / TWO_PI

    def psd_temporal(self, freq: ArrayLike, speed: float) -> NDArray[np.float64]:
        """One-sided temporal PSD in m²/Hz at ``freq`` (Hz) for a vehicle at ``speed`` (m/s)."""
        return temporal_psd(self.psd(spatial_frequency(freq, speed)), speed)

    @property
    def wavelength_band(self) -> tuple[float, float]:
        """Valid band as wavelengths ``(λ_min, λ_max)`` in m."""
        return 1.0 / self.band[1], 1.0 / self.band[0]

    def with_band(self, n_min: float, n_max: float) -> TrackSpectrum:
        """A copy with another valid band (cycles/m): use it to extrapolate the formula on purpose."""
        return dataclasses.replace(self, band=(n_min, n_max))

    def variance(self, band: tuple[float, float] | None = None) -> float:
        """``∫ S(n) dn`` in m² over ``band`` (cycles/m; default :attr:`band`)."""
        lo, hi = self.band if band is None else check_band(band, f"spectrum {self.name!r}")
        return band_integral(self._psd, lo, hi, self.breakpoints())

    def rms(self, band: tuple[float, float] | None = None) -> float:
        """Root-mean-square irregularity in m over ``band`` (cycles/m; default :attr:`band`)."""
        return math.sqrt(self.variance(band))


@dataclass(frozen=True)
class TabulatedSpectrum(TrackSpectrum):
    """A user spectrum from a table, interpolated linearly in log-log coordinates.

    ``frequency`` (cycles/m, strictly increasing, > 0) and ``value`` (m²/(cycle/m), > 0) are
    tuples; the valid band is the table's range and :meth:`psd` is 0 outside it.
    """

    frequency: tuple[float, ...] = ()
    value: tuple[float, ...] = ()

    def __post_init__(self) -> None:
        n = np.asarray(self.frequency, dtype=float)
        s = np.asarray(self.value, dtype=float)
        where = f"spectrum {self.name!r}"
        if n.ndim != 1 or n.shape != s.shape or n.size < 2:
            raise SpecError(f"{where}: table needs ≥ 2 rows of (frequency, value), got {n.size}")
        if np.any(~(n > 0)):
            raise SpecError(f"{where}: spatial frequency {n[~(n > 0)][0]} cycles/m must be > 0")
        bad = np.flatnonzero(np.diff(n) <= 0)
        if bad.size:
            i = int(bad[0]) + 1
            raise SpecError(
                f"{where}: spatial frequency row {i + 1} = {n[i]} cycles/m must be > previous {n[i - 1]}"
                " (strictly increasing)"
            )
        if np.any(~(s > 0)):
            i = int(np.flatnonzero(~(s > 0))[0])
            raise SpecError(f"{where}: PSD row {i + 1} = {s[i]} must be > 0 (log-log interpolation)")
        object.__setattr__(self, "frequency", tuple(float(x) for x in n))
        object.__setattr__(self, "value", tuple(float(x) for x in s))
        object.__setattr__(self, "band", (float(n[0]), float(n[-1])))
        super().__post_init__()

    def _psd(self, n: NDArray[np.float64]) -> NDArray[np.float64]:
        table_n = np.log(np.asarray(self.frequency))
        table_s = np.log(np.asarray(self.value))
        out = np.exp(np.interp(np.log(n), table_n, table_s))
        return np.where((n >= self.frequency[0]) & (n <= self.frequency[-1]), out, 0.0)

    def breakpoints(self) -> tuple[float, ...]:
        return self.frequency

    def with_band(self, n_min: float, n_max: float) -> TrackSpectrum:
        raise AnalysisError(f"spectrum {self.name!r}: a tabulated spectrum's band is its table range")


def load_spectrum_csv(
    path: str | Path,
    channel: str = "vertical",
    name: str | None = None,
    value_scale: float = 1.0,
) -> TabulatedSpectrum:
    """Read a user PSD table: column 1 spatial frequency (cycles/m), column 2 PSD.

    Parameters
    ----------
    path : path-like
        CSV file, comma or whitespace separated, one optional header line, ``#`` comments.
    channel : str
        Channel the table describes, one of :data:`CHANNELS`.
    name : str, optional
        Spectrum name; default ``"csv:<file stem>"``.
    value_scale : float
        Factor applied to column 2 to give m²/(cycle/m) (e.g. ``1e-6`` for mm²/(cycle/m)).
    """
    n, s = read_two_columns(path, "spectrum")
    label = name or f"csv:{Path(path).stem}"
    if not (math.isfinite(value_scale) and value_scale > 0):
        raise SpecError(f"spectrum {label!r}: value_scale={value_scale!r} must be > 0")
    return TabulatedSpectrum(
        name=label,
        channel=channel,
        band=(1.0, 2.0),  # replaced by the table range
        standard=f"user table {Path(path).name}",
        source_units="m²/(cycle/m)" if value_scale == 1.0 else f"{value_scale:g} × m²/(cycle/m)",
        frequency=tuple(n),
        value=tuple(s * value_scale),
    )


# -- registry ---------------------------------------------------------------------------------------


@dataclass(frozen=True)
class SpectrumInfo:
    """One registry entry: what :func:`list_spectra` reports (e.g. for a CLI)."""

    name: str
    channels: tuple[str, ...]
    standard: str
    description: str


def _registry() -> dict[str, tuple[SpectrumInfo, Any]]:
    from railvib.track import china, fra, german  # deferred: those modules import this one

    entries: dict[str, tuple[SpectrumInfo, Any]] = {}
    for level in ("low", "high"):
        info = SpectrumInfo(f"german-{level}", german.CHANNELS, german.STANDARD,
                            f"German high-speed track, {level} interference")
        entries[info.name] = (info, lambda ch, lv=level: german.german_spectrum(lv, ch))
    for cls in range(1, 7):
        info = SpectrumInfo(f"fra-{cls}", fra.CHANNELS, fra.STANDARD, f"US FRA track class {cls}")
        entries[info.name] = (info, lambda ch, c=cls: fra.fra_spectrum(c, ch))
    info = SpectrumInfo("china-hsr", china.CHANNELS, china.STANDARD,
                        "Chinese high-speed ballastless track")
    entries[info.name] = (info, china.china_spectrum)
    return entries


def spectrum_names() -> tuple[str, ...]:
    """Names accepted by :func:`spectrum`."""
    return tuple(_registry())


def list_spectra() -> tuple[SpectrumInfo, ...]:
    """All built-in spectra with their channels and sources."""
    return tuple(info for info, _ in _registry().values())


def spectrum(name: str, channel: str = "vertical") -> TrackSpectrum:
    """A built-in spectrum by ``name`` (see :func:`spectrum_names`) and ``channel``.

    Raises
    ------
    SpecError
        For an unknown name or channel; the message lists the valid ones.
    """
    entries = _registry()
    if name not in entries:
        raise SpecError(f"track spectrum: name={name!r} is not one of {', '.join(entries)}")
    info, make = entries[name]
    check_channel(channel, info.channels, owner=f"track spectrum {name!r}")
    return make(channel)
