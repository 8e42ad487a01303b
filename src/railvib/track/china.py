"""Chinese high-speed ballastless track irregularity spectrum, TB/T 3352-2014.

Source and edition
------------------
TB/T 3352-2014 "PSD of ballastless track irregularities of high-speed railway" (coefficients as in
railvib's reference note ``standards.md`` §3.3, cross-checked in three public implementations).
Piecewise power law ``S(f) = A_i / f^k_i`` on segment ``[n_{i-1}, n_i)`` with f the spatial
frequency in 1/m and S in mm²/(1/m); valid for 0.005 ≤ f ≤ 0.5 1/m (wavelengths 2–200 m).

railvib returns m²/(cycle/m) (``× 1e-6``). Cross level (水平) is the height difference between
the rails and gauge (轨距) the gauge deviation, both in length units, as in the standard.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from railvib.track.spectra import CHANNELS as _ALL_CHANNELS
from railvib.track.spectra import TrackSpectrum

__all__ = ["CHINA_COEFFICIENTS", "STANDARD", "ChinaSegments", "ChinaSpectrum", "china_spectrum"]

STANDARD = "TB/T 3352-2014"
CHANNELS: tuple[str, ...] = _ALL_CHANNELS
BAND: tuple[float, float] = (0.005, 0.5)
MM2 = 1e-6  # mm² → m²


@dataclass(frozen=True)
class ChinaSegments:
    """Breakpoints (1/m) and per-segment ``A_i`` (mm²·(1/m)^(k-1)) and exponents ``k_i``."""

    breakpoints: tuple[float, ...]
    a: tuple[float, ...]
    k: tuple[float, ...]


CHINA_COEFFICIENTS: dict[str, ChinaSegments] = {
    "vertical": ChinaSegments((0.0187, 0.0474, 0.1533),
                              (1.0544e-5, 3.5588e-3, 1.9784e-2, 3.9488e-4),
                              (3.3891, 1.9271, 1.3643, 3.4516)),
    "alignment": ChinaSegments((0.0450, 0.1234),
                               (3.9513e-3, 1.1047e-2, 7.5633e-4),
                               (1.8670, 1.5354, 2.8171)),
    "cross_level": ChinaSegments((0.0258, 0.1163),
                                 (3.6148e-3, 4.3685e-2, 4.5867e-3),
                                 (1.7278, 1.0461, 2.0939)),
    "gauge": ChinaSegments((0.1090, 0.2938),
                           (5.4978e-2, 5.0701e-3, 1.8778e-4),
                           (0.8282, 1.9037, 4.5948)),
}


@dataclass(frozen=True)
class ChinaSpectrum(TrackSpectrum):
    """TB/T 3352-2014 spectrum of one channel."""

    def _segments(self) -> ChinaSegments:
        return CHINA_COEFFICIENTS[self.channel]

    def _psd(self, n: NDArray[np.float64]) -> NDArray[np.float64]:
        seg = self._segments()
        i = np.searchsorted(np.asarray(seg.breakpoints), n, side="right")
        a = np.asarray(seg.a)[i]
        k = np.asarray(seg.k)[i]
        return MM2 * a / n**k

    def breakpoints(self) -> tuple[float, ...]:
        return self._segments().breakpoints


def china_spectrum(channel: str = "vertical") -> ChinaSpectrum:
    """The TB/T 3352-2014 spectrum for ``channel``."""
    return ChinaSpectrum(
        name="china-hsr",
        channel=channel,
        band=BAND,
        standard=STANDARD,
        source_units="mm²/(1/m) over 1/m",
    )
