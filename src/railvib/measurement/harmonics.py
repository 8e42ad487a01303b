"""Harmonic families: peaks at whole multiples of one fundamental reported as one source.

A rotor with unbalance shows lines at ``n · f0`` (the paper's cooling unit: 10, 20, 30, 40 Hz). The
search works on a peak table from :func:`railvib.measurement.peaks.find_peaks`:

1. every unassigned peak frequency is tried as a fundamental ``f0`` (the first order must be among
   the peaks);
2. a peak matches order ``n`` when ``|f − n f0| <= max(tolerance · n f0, abs_tolerance)``; each order
   takes the closest unassigned peak, each peak joins at most one family; orders run to ``max_order``;
3. a candidate scores ``matched − 0.5 · missing`` (missing: orders below the highest matched one that
   found no peak), which prefers 10 Hz × [1, 2, 3, 4] to 5 Hz × [1, 2, 4, 6, 8] when a stray 5 Hz peak
   exists; ties go to the higher fundamental;
4. the best candidate with at least ``min_peaks`` matches and a score > 0 becomes a family; its
   fundamental is refitted by least squares (``f0 = Σ n f_n / Σ n²``), the orders are matched once more
   with it, and the search repeats on the remaining peaks.

Tolerances: ``tolerance`` (relative, default 1 %) covers a drifting rotor speed, which smears order
``n`` by ``n`` times the drift; ``abs_tolerance`` (default one spectral line) covers the frequency
resolution at low orders. A peak off every ``n · f0`` by more than that stays unassigned.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import xarray as xr

from railvib.errors import AnalysisError


@dataclass(frozen=True)
class HarmonicFamily:
    """Peaks at orders ``n`` of one fundamental (Hz); ``peaks`` index the peak table."""

    fundamental: float
    orders: tuple[int, ...]
    frequencies: tuple[float, ...]
    amplitudes: tuple[float, ...]
    peaks: tuple[int, ...]

    @property
    def mismatch(self) -> tuple[float, ...]:
        """``f_n − n · f0`` for each order, in Hz."""
        return tuple(f - n * self.fundamental for f, n in zip(self.frequencies, self.orders))

    @property
    def label(self) -> str:
        return f"{self.fundamental:.4g} Hz × {list(self.orders)}"


@dataclass(frozen=True, eq=False)
class HarmonicAnalysis:
    """Families found in a peak table.

    ``peaks`` is the table with two added variables: ``family`` (index into ``families``, −1 for
    none) and ``order`` (0 for none).
    """

    families: tuple[HarmonicFamily, ...]
    peaks: xr.Dataset
    tolerance: float
    abs_tolerance: float

    @property
    def unassigned(self) -> xr.Dataset:
        """The peaks that belong to no family."""
        return self.peaks.isel(peak=np.flatnonzero(self.peaks["family"].values < 0))

    def plot(self, spectrum: xr.DataArray, **kwargs):
        """Spectrum with peaks marked by family; see :func:`railvib.plotting.measurement.plot_spectrum`."""
        from railvib.plotting.measurement import plot_spectrum

        return plot_spectrum(spectrum, harmonics=self, **kwargs)


def _match(
    f0: float, freqs: np.ndarray, free: np.ndarray, tol: float, abs_tol: float, max_order: int
) -> dict:
    """Order → peak index for one fundamental, among the free peaks."""
    matched: dict[int, int] = {}
    idx = np.flatnonzero(free)
    for n in range(1, max_order + 1):
        target = n * f0
        if idx.size == 0 or target > freqs[idx].max() + max(tol * target, abs_tol):
            break
        err = np.abs(freqs[idx] - target)
        j = int(np.argmin(err))
        if err[j] <= max(tol * target, abs_tol) and idx[j] not in matched.values():
            matched[n] = int(idx[j])
    return matched


def _score(matched: dict) -> float:
    top = max(matched)
    return len(matched) - 0.5 * (top - len(matched))


def find_harmonic_families(
    peaks: xr.Dataset,
    *,
    tolerance: float = 0.01,
    abs_tolerance: float | None = None,
    min_peaks: int = 2,
    max_order: int = 10,
) -> HarmonicAnalysis:
    """Group peaks into harmonic families (see the module docstring for the rule).

    Parameters
    ----------
    peaks
        A peak table (``frequency`` and ``amplitude`` over dimension ``peak``).
    tolerance
        Relative frequency mismatch allowed at order ``n`` (of ``n · f0``).
    abs_tolerance
        Hz; the mismatch always allowed. Default: the table's ``line_spacing`` attribute.
    min_peaks
        Fewest peaks that make a family (>= 2).
    max_order
        Highest order searched.
    """
    if not 0 < tolerance < 0.5:
        raise AnalysisError(f"tolerance={tolerance}; expected a relative mismatch 0 < tolerance < 0.5")
    if min_peaks < 2:
        raise AnalysisError(f"min_peaks={min_peaks}; expected >= 2")
    if max_order < 2:
        raise AnalysisError(f"max_order={max_order}; expected >= 2")
    if abs_tolerance is None:
        abs_tolerance = float(peaks.attrs.get("line_spacing", 0.0))
    freqs = np.asarray(peaks["frequency"].values, dtype=float)
    amps = np.asarray(peaks["amplitude"].values, dtype=float)
    family = np.full(freqs.size, -1)
    order = np.zeros(freqs.size, dtype=int)
    families: list[HarmonicFamily] = []
    free = freqs > 0
    while np.count_nonzero(free) >= min_peaks:
        best, best_key = None, None
        for i in np.flatnonzero(free):
            matched = _match(freqs[i], freqs, free, tolerance, abs_tolerance, max_order)
            if 1 not in matched or len(matched) < min_peaks:
                continue
            key = (_score(matched), freqs[i])
            if best_key is None or key > best_key:
                best, best_key = matched, key
        if best is None or best_key[0] <= 0:
            break
        for _ in range(2):  # refit the fundamental, then match again with it
            n = np.array(sorted(best))
            f0 = float(np.sum(n * freqs[[best[k] for k in n]]) / np.sum(n**2))
            again = _match(f0, freqs, free, tolerance, abs_tolerance, max_order)
            if len(again) >= len(best) and 1 in again:
                best = again
        n = np.array(sorted(best))
        members = [best[k] for k in n]
        f0 = float(np.sum(n * freqs[members]) / np.sum(n**2))
        fam_id = len(families)
        families.append(
            HarmonicFamily(
                fundamental=f0,
                orders=tuple(int(k) for k in n),
                frequencies=tuple(float(freqs[m]) for m in members),
                amplitudes=tuple(float(amps[m]) for m in members),
                peaks=tuple(int(m) for m in members),
            )
        )
        family[members], order[members] = fam_id, n
        free[members] = False
    table = peaks.assign(family=("peak", family), order=("peak", order))
    table.attrs.update(tolerance=tolerance, abs_tolerance=abs_tolerance)
    return HarmonicAnalysis(tuple(families), table, tolerance, abs_tolerance)
