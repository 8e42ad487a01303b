"""US FRA track classes 1–6 irregularity spectra.

Source and edition
------------------
The FRA track-class spectra (fits to FRA measurements, as tabulated with k = 0.25 in the railway
dynamics literature; railvib's reference note ``standards.md`` §3.2):

.. math::

   S_v(Ω) = k A_v Ω_c² / (Ω² (Ω² + Ω_c²))                     vertical profile
   S_a(Ω) = k A_a Ω_c² / (Ω² (Ω² + Ω_c²))                     alignment
   S_c(Ω) = 4 k A_v Ω_c² / ((Ω² + Ω_c²)(Ω² + Ω_s²))          cross level (height difference)
   S_g(Ω) = 4 k A_v Ω_c² / ((Ω² + Ω_c²)(Ω² + Ω_s²))          gauge

Source units: Ω in rad/m, A in cm²·rad/m, S in cm²/(rad/m). Valid for wavelengths
1.524–304.8 m (5–1000 ft).

The vertical and alignment forms are verified in several sources; the cross-level and gauge forms
were **recalled, not read in a primary text** (reference note, open item 2): their objects carry a
``note`` saying so.

railvib returns m²/(cycle/m) over cycles/m: ``S_n(n) = 2π · 1e-4 · S_Ω(2πn)``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from railvib.errors import SpecError
from railvib.track.spectra import CHANNELS as _ALL_CHANNELS
from railvib.track.spectra import TrackSpectrum
from railvib.track.units import TWO_PI

__all__ = ["FRA_K", "FRA_PARAMETERS", "STANDARD", "FraParameters", "FraSpectrum", "fra_spectrum"]

STANDARD = "US FRA track classes 1-6 spectra, k = 0.25 (railvib standards.md §3.2)"
CHANNELS: tuple[str, ...] = _ALL_CHANNELS
WAVELENGTH_BAND_M: tuple[float, float] = (1.524, 304.8)
FRA_K = 0.25
CM2 = 1e-4  # cm² → m²


@dataclass(frozen=True)
class FraParameters:
    """Coefficients of one FRA class (A in cm²·rad/m, Ω in rad/m)."""

    a_v: float
    a_a: float
    omega_s: float
    omega_c: float = 0.8245


FRA_PARAMETERS: dict[int, FraParameters] = {
    1: FraParameters(1.2107, 3.3634, 0.6046),
    2: FraParameters(1.0181, 1.2107, 0.9308),
    3: FraParameters(0.6816, 0.4128, 0.8520),
    4: FraParameters(0.5376, 0.3027, 1.1312),
    5: FraParameters(0.2095, 0.0762, 0.8209),
    6: FraParameters(0.0339, 0.0339, 0.4380),
}


@dataclass(frozen=True)
class FraSpectrum(TrackSpectrum):
    """FRA spectrum of one track ``track_class`` (1 worst … 6 best)."""

    track_class: int = 6

    def __post_init__(self) -> None:
        if self.track_class not in FRA_PARAMETERS:
            raise SpecError(f"FRA spectrum: track_class={self.track_class!r} is not one of 1..6")
        super().__post_init__()

    def _psd(self, n: NDArray[np.float64]) -> NDArray[np.float64]:
        p = FRA_PARAMETERS[self.track_class]
        w2 = (TWO_PI * n) ** 2
        wc2 = p.omega_c**2
        if self.channel == "vertical":
            s_omega = FRA_K * p.a_v * wc2 / (w2 * (w2 + wc2))
        elif self.channel == "alignment":
            s_omega = FRA_K * p.a_a * wc2 / (w2 * (w2 + wc2))
        else:  # cross_level and gauge share the recalled form
            s_omega = 4.0 * FRA_K * p.a_v * wc2 / ((w2 + wc2) * (w2 + p.omega_s**2))
        return TWO_PI * CM2 * s_omega


def fra_spectrum(track_class: int, channel: str = "vertical") -> FraSpectrum:
    """The FRA spectrum for ``track_class`` (1–6) and ``channel``."""
    recalled = channel in ("cross_level", "gauge")
    return FraSpectrum(
        name=f"fra-{track_class}",
        channel=channel,
        band=(1.0 / WAVELENGTH_BAND_M[1], 1.0 / WAVELENGTH_BAND_M[0]),
        standard=STANDARD,
        source_units="cm²/(rad/m) over rad/m",
        note="form recalled, not read in a primary text; verify before relying on it" if recalled else "",
        track_class=track_class,
    )
