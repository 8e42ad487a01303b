"""German high-speed track irregularity spectra (low and high interference).

Source and edition
------------------
The "German high-speed" spectra (commonly attributed to the ORE B176 studies of the DB), in the
form and with the coefficients of railvib's reference note ``standards.md`` §3.1:

.. math::

   S_v(Ω) = A_v Ω_c² / ((Ω² + Ω_r²)(Ω² + Ω_c²))                       vertical profile
   S_a(Ω) = A_a Ω_c² / ((Ω² + Ω_r²)(Ω² + Ω_c²))                       alignment
   S_θ(Ω) = (A_v/b²) Ω_c² Ω² / ((Ω² + Ω_r²)(Ω² + Ω_c²)(Ω² + Ω_s²))    cross-level angle
   S_g(Ω) = A_g Ω_c² Ω² / ((Ω² + Ω_r²)(Ω² + Ω_c²)(Ω² + Ω_s²))         gauge

Source units: Ω in rad/m, S in m²/(rad/m) (rad²/(rad/m) for the cross-level angle).

railvib conventions
-------------------
- Values are returned in m²/(cycle/m) over cycles/m: ``S_n(n) = 2π S_Ω(2πn)``.
- Cross level is the **height difference between the rails** (m), not the angle: the source's
  angle θ is converted with ``Δh = 2b θ``, i.e. ``S_Δh = (2b)² S_θ = 4 A_v Ω_c² Ω² / (...)``,
  b = 0.75 m (half the distance between the rails' contact points).
- Valid band: wavelengths 1–120 m (the band of the reference r.m.s. values); widen it on purpose
  with :meth:`~railvib.track.spectra.TrackSpectrum.with_band`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from railvib.errors import SpecError
from railvib.track.spectra import CHANNELS as _ALL_CHANNELS
from railvib.track.spectra import TrackSpectrum
from railvib.track.units import TWO_PI

__all__ = ["GERMAN_PARAMETERS", "STANDARD", "GermanParameters", "GermanSpectrum", "german_spectrum"]

STANDARD = "German high-speed track spectra (ORE B176 form), low/high interference; railvib standards.md §3.1"
CHANNELS: tuple[str, ...] = _ALL_CHANNELS
WAVELENGTH_BAND_M: tuple[float, float] = (1.0, 120.0)


@dataclass(frozen=True)
class GermanParameters:
    """Coefficients of one interference level (A in m²·rad/m, Ω in rad/m, b in m)."""

    a_v: float
    a_a: float
    a_g: float
    omega_c: float = 0.8246
    omega_r: float = 0.0206
    omega_s: float = 0.4380
    b: float = 0.75


GERMAN_PARAMETERS: dict[str, GermanParameters] = {
    "low": GermanParameters(a_v=4.032e-7, a_a=2.119e-7, a_g=5.32e-8),
    "high": GermanParameters(a_v=1.080e-6, a_a=6.125e-7, a_g=1.032e-7),
}


@dataclass(frozen=True)
class GermanSpectrum(TrackSpectrum):
    """German high-speed spectrum of one interference ``level`` (``"low"`` or ``"high"``)."""

    level: str = "low"

    def __post_init__(self) -> None:
        if self.level not in GERMAN_PARAMETERS:
            raise SpecError(f"German spectrum: level={self.level!r} is not one of low, high")
        super().__post_init__()

    def _psd(self, n: NDArray[np.float64]) -> NDArray[np.float64]:
        p = GERMAN_PARAMETERS[self.level]
        w2 = (TWO_PI * n) ** 2
        base = p.omega_c**2 / ((w2 + p.omega_r**2) * (w2 + p.omega_c**2))
        if self.channel == "vertical":
            s_omega = p.a_v * base
        elif self.channel == "alignment":
            s_omega = p.a_a * base
        elif self.channel == "cross_level":
            s_omega = (2.0 * p.b) ** 2 * (p.a_v / p.b**2) * base * w2 / (w2 + p.omega_s**2)
        else:  # gauge
            s_omega = p.a_g * base * w2 / (w2 + p.omega_s**2)
        return TWO_PI * s_omega


def german_spectrum(level: str, channel: str = "vertical") -> GermanSpectrum:
    """The German high-speed spectrum for ``level`` (``"low"``/``"high"``) and ``channel``."""
    units = "rad²/(rad/m) (angle) over rad/m" if channel == "cross_level" else "m²/(rad/m) over rad/m"
    return GermanSpectrum(
        name=f"german-{level}",
        channel=channel,
        band=(1.0 / WAVELENGTH_BAND_M[1], 1.0 / WAVELENGTH_BAND_M[0]),
        standard=STANDARD,
        source_units=units,
        note="cross level converted from the source's angle to rail height difference with Δh = 2bθ, b = 0.75 m"
        if channel == "cross_level"
        else "",
        level=level,
    )
