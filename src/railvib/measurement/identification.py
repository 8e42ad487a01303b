"""Output-only identification of one mode (frequency, damping) from measured accelerations.

The carbody's first bending mode is seen in running tests through its response to the track; no
input is measured. The method, in the order applied (:func:`identify_mode`):

1. **Tones out.** Lines of rotating equipment (unbalance orders) are not modes. They are found in
   the whole-record amplitude spectrum of every channel (:func:`find_tones`: peaks ``min_snr_db``
   above the local floor), each tone's frequency is refined to the periodogram maximum and its
   least-squares sine is subtracted from the channels used (:func:`remove_tones`); the Welch line
   under each tone is then left out of the fit.
2. **Frequency-domain decomposition (FDD) across channels.** The cross-spectral matrix ``G(f)`` of
   the channels (Welch) is decomposed line by line; its largest singular value ``s1(f)`` is the
   auto-spectrum of the dominant mode near a resonance (Brincker et al. 2001). With one channel
   ``s1`` is its PSD.
3. **Wheelset filter out (optional).** At speed ``v`` the four wheelsets at ``x_i`` feed a symmetric
   mode (such as the first bending) with the symmetric sum of their delayed inputs,
   ``|Σ_i exp(−i ω x_i / v)|² / 16``, which has zeros in the band (at 300 km/h and a 17.5 m bogie
   distance near 7.1 and 11.9 Hz). Given the speed, ``s1`` is divided by it; lines where it is below
   ``filter_floor`` are left out. A mode close to a zero is hardly excited: a warning is given when
   the filter at the mode is below :data:`FILTER_WARNING` or when the estimate without the
   correction differs by more than :data:`DISAGREEMENT` (a mode hidden at the zero, the peak taken
   from a flank).
4. **Peak picking** of the largest line in ``band``, with the half-power (−3 dB) bandwidth giving a
   first damping ratio ``ζ ≈ (f2 − f1) / (2 f_peak)``.
5. **Pole fit** on ``±fit_width`` around the peak: ``ln s1(f) = P(f) + ln K * |f_n² − f² + 2iζ f_n f|⁻²``
   with ``P`` a quadratic in ``f`` (absorbing the smooth input spectrum and neighbouring modes) and
   ``K *`` the average over the Hann window's power kernel (:func:`window_kernel`), which a Welch
   line applies to the true PSD: without it a resonance a few lines wide reads too broad (about
   +15 % damping at ζ = 0.037, 10 Hz, 4 s segments). Linear in ``P``, solved for ``(f_n, ζ)`` by
   least squares. ``f_n`` is the modulus of the pole
   (``|λ| / 2π``), the quantity :func:`railvib.analysis.modes.modal_analysis` reports as
   ``frequency_hz``.
"""

from __future__ import annotations

import warnings
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import scipy.optimize as so
import scipy.signal as sig
import xarray as xr

from railvib.errors import AnalysisError
from railvib.measurement.peaks import find_peaks
from railvib.measurement.records import Record
from railvib.measurement.spectra import amplitude_spectrum

#: Below this wheelset-filter value at the identified frequency the track hardly excites the mode: warn.
FILTER_WARNING = 0.1
#: Relative difference of the estimates with and without the wheelset filter above which to warn.
DISAGREEMENT = 0.03


@dataclass(frozen=True, eq=False)
class IdentifiedMode:
    """One mode identified from output-only data.

    ``spectrum`` holds, over ``frequency`` (Hz): ``s1`` (largest singular value of the cross-spectral
    matrix, (m/s²)²/Hz), ``corrected`` (``s1`` over the wheelset filter, or ``s1``), ``fit`` (the
    fitted model on the fit band, NaN elsewhere) and ``used`` (lines that entered the fit).
    """

    frequency_hz: float
    damping_ratio: float
    peak_frequency_hz: float
    half_power_damping: float
    channels: tuple[str, ...]
    band: tuple[float, float]
    fit_band: tuple[float, float]
    tones_hz: tuple[float, ...]
    fit_rms_db: float
    speed_kmh: float | None
    spectrum: xr.Dataset
    filter_at_mode: float | None = None

    def to_dict(self) -> dict:
        """The JSON shape used by ``railvib measure update``."""
        return {
            "frequency_hz": self.frequency_hz,
            "damping_ratio": self.damping_ratio,
            "peak_frequency_hz": self.peak_frequency_hz,
            "half_power_damping": self.half_power_damping,
            "channels": list(self.channels),
            "band_hz": list(self.band),
            "fit_band_hz": list(self.fit_band),
            "tones_hz": list(self.tones_hz),
            "fit_rms_db": self.fit_rms_db,
            "wheelset_filter_speed_kmh": self.speed_kmh,
            "wheelset_filter_at_mode": self.filter_at_mode,
            "method": "FDD (first singular value) + pole fit",
        }


def find_tones(record: Record, channels: Sequence[str], band: tuple[float, float],
               min_snr_db: float = 25.0) -> list[float]:
    """Frequencies (Hz) of pure tones in ``band`` in any of ``channels`` (merged within one line)."""
    found: list[float] = []
    for ch in channels:
        spec = amplitude_spectrum(record, ch, f_max=min(record.nyquist, band[1] * 1.05))
        peaks = find_peaks(spec, min_snr_db=min_snr_db, band=(band[0], min(band[1], float(spec.frequency[-1]))))
        found += [float(f) for f in peaks["frequency"].values]
    df = 1.0 / record.duration
    merged: list[float] = []
    for f in sorted(found):
        if not merged or f - merged[-1] > 1.5 * df:
            merged.append(f)
    return merged


def remove_tones(record: Record, channels: Sequence[str], tones: Sequence[float]) -> Record:
    """The channels with the least-squares sines at ``tones`` (refined per channel) subtracted."""
    if not tones:
        return record.select(channels)
    t = record.time - record.time[0]
    half_line = 0.5 / record.duration
    out = {}
    for ch in channels:
        x = record.values(ch)
        cols = []
        for f0 in tones:
            res = so.minimize_scalar(lambda f, x=x: -abs(np.dot(x, np.exp(-2j * np.pi * f * t))),
                                     bounds=(f0 - half_line, f0 + half_line), method="bounded",
                                     options={"xatol": 1e-4 * half_line})
            w = 2 * np.pi * res.x * t
            cols += [np.cos(w), np.sin(w)]
        a = np.column_stack(cols)
        coef, *_ = np.linalg.lstsq(a, x - x.mean(), rcond=None)
        out[ch] = x - a @ coef
    units = {ch: record.unit(ch) for ch in channels}
    return Record.from_arrays(out, record.sample_rate, units=units, t0=float(record.time[0]))


def tone_phasors(record: Record, channel: str, tones: Sequence[float]) -> np.ndarray:
    """Complex amplitudes ``a`` (``x ≈ Re(a e^{iωt})``) of the tones in a channel, by least squares
    over the whole record (each tone's frequency refined to the periodogram maximum of the channel)."""
    t = record.time - record.time[0]
    x = record.values(channel)
    x = x - x.mean()
    half_line = 0.5 / record.duration
    cols = []
    for f0 in tones:
        res = so.minimize_scalar(lambda f: -abs(np.dot(x, np.exp(-2j * np.pi * f * t))),
                                 bounds=(f0 - half_line, f0 + half_line), method="bounded",
                                 options={"xatol": 1e-4 * half_line})
        w = 2 * np.pi * res.x * t
        cols += [np.cos(w), np.sin(w)]
    if not cols:
        return np.zeros(0, dtype=complex)
    coef, *_ = np.linalg.lstsq(np.column_stack(cols), x, rcond=None)
    return coef[0::2] - 1j * coef[1::2]


def tone_transfer(record: Record, input: str, output: str, tones: Sequence[float]) -> np.ndarray:
    """Complex ratio output/input of the tones' phasors (order-tracking transfer at each tone).

    The whole record's least-squares sine at the tone's frequency keeps broadband content (the
    track's response in both channels, correlated through the mounts) to one line of ``1/T`` Hz, so
    at a steady rotor's orders it is far less biased than Welch's H1 at the same line.
    """
    f = [float(v) for v in tones]
    return tone_phasors(record, output, f) / tone_phasors(record, input, f)


def first_singular_value(record: Record, channels: Sequence[str], segment_duration: float = 4.0,
                         overlap: float = 0.5) -> tuple[np.ndarray, np.ndarray]:
    """Frequencies (Hz) and the largest singular value of the channels' cross-spectral matrix."""
    fs = record.sample_rate
    n = round(segment_duration * fs)
    if not 8 <= n <= record.n_samples:
        raise AnalysisError(f"segment_duration={segment_duration:g} s; expected between {8 / fs:g} s and "
                            f"the record's {record.duration:g} s")
    kw = {"fs": fs, "window": "hann", "nperseg": n, "noverlap": round(overlap * n), "detrend": "constant"}
    x = [record.values(c) for c in channels]
    m = len(x)
    f, _ = sig.welch(x[0], **kw)
    g = np.zeros((f.size, m, m), dtype=complex)
    for i in range(m):
        for j in range(i, m):
            _, g[:, i, j] = sig.csd(x[i], x[j], **kw)
            g[:, j, i] = np.conj(g[:, i, j])
    return f, np.linalg.eigvalsh(g)[:, -1]


def wheelset_filter(freq: np.ndarray, positions: Sequence[float], speed: float) -> np.ndarray:
    """``|Σ_i exp(−2πi f x_i / v)|² / n²``: how a symmetric mode feels the wheelsets' delayed inputs."""
    x = np.asarray(positions, dtype=float)
    phase = np.exp(-2j * np.pi * np.asarray(freq, float)[:, None] * x[None, :] / speed)
    return np.abs(phase.sum(axis=1)) ** 2 / x.size**2


def _half_power(f: np.ndarray, g: np.ndarray, k: int) -> float:
    """Half-power bandwidth (Hz) around line ``k`` of a spectrum (NaN lines interpolated)."""
    ok = np.isfinite(g)
    gi = np.interp(f, f[ok], g[ok])
    half = 0.5 * gi[k]
    lo, hi = k, k
    while lo > 0 and gi[lo] > half:
        lo -= 1
    while hi < f.size - 1 and gi[hi] > half:
        hi += 1
    if gi[lo] > half or gi[hi] > half:
        return float("nan")
    f1 = np.interp(half, [gi[lo], gi[lo + 1]], [f[lo], f[lo + 1]])
    f2 = np.interp(half, [gi[hi], gi[hi - 1]], [f[hi], f[hi - 1]])
    return float(f2 - f1)


def window_kernel(n_taps_per_line: int = 8, half_width: int = 4) -> tuple[np.ndarray, np.ndarray]:
    """Offsets (lines) and weights of the Hann window's power kernel ``|W(δ)|²`` (weights sum to 1).

    A Welch PSD line is the true PSD averaged with these weights about its frequency; a resonance
    only a few lines wide is broadened by it (its damping read too high) unless the fit includes it.
    """
    n = 256
    w = sig.get_window("hann", n)
    pad = n * n_taps_per_line
    kernel = np.abs(np.fft.fft(w, pad)) ** 2
    delta = np.fft.fftfreq(pad, 1.0 / n)  # in lines
    keep = np.abs(delta) <= half_width
    order = np.argsort(delta[keep])
    weights = kernel[keep][order]
    return delta[keep][order], weights / weights.sum()


def _smoothed_pole(f: np.ndarray, fn: float, z: float, df: float, kernel) -> np.ndarray:
    """``1 / |f_n² − f² + 2iζ f_n f|²`` averaged over the window kernel at each line ``f``."""
    delta, weights = kernel
    ff = f[:, None] + delta[None, :] * df
    return (weights[None, :] / ((fn**2 - ff**2) ** 2 + (2 * z * fn * ff) ** 2)).sum(axis=1)


def _pole_fit(f: np.ndarray, g: np.ndarray, f_peak: float, zeta0: float, lo: float, hi: float, df: float):
    lg = np.log(g)
    u = (f - f_peak) / f_peak
    basis = np.column_stack([np.ones_like(u), u, u**2])
    kernel = window_kernel()

    def parts(p):
        r = lg - np.log(_smoothed_pole(f, p[0], p[1], df, kernel))
        c, *_ = np.linalg.lstsq(basis, r, rcond=None)
        return r - basis @ c, c

    sol = so.least_squares(lambda p: parts(p)[0], [f_peak, zeta0], bounds=([lo, 1e-4], [hi, 0.5]),
                           x_scale=[f_peak, 0.01])
    fn, z = sol.x
    res, c = parts(sol.x)
    return float(fn), float(z), res, c


def _peak_and_fit(f, spectrum, usable, band, fit_width, df):
    """Peak picking in ``band`` then the pole fit around the peak (steps 4 and 5)."""
    lo, hi = band
    search = usable & (f >= lo) & (f <= hi)
    if np.count_nonzero(search) < 3:
        raise AnalysisError(f"band=({lo:g}, {hi:g}) Hz holds {np.count_nonzero(search)} usable lines at "
                            f"{df:g} Hz spacing; expected at least 3 (widen the band or lengthen segments)")
    k = int(np.flatnonzero(search)[np.argmax(spectrum[search])])
    f_peak = float(f[k])
    bw = _half_power(f, np.where(usable, spectrum, np.nan), k)
    zeta_hp = bw / (2 * f_peak) if np.isfinite(bw) else float("nan")
    f_lo, f_hi = f_peak * (1 - fit_width), f_peak * (1 + fit_width)
    sel = usable & (f >= f_lo) & (f <= f_hi)
    if np.count_nonzero(sel) < 6:
        raise AnalysisError(f"fit band ({f_lo:.3g}, {f_hi:.3g}) Hz holds {np.count_nonzero(sel)} usable lines; "
                            "expected at least 6 (use longer segments or a wider fit_width)")
    zeta0 = float(np.clip(zeta_hp, 0.005, 0.2)) if np.isfinite(zeta_hp) else 0.03
    fn, zeta, res, coef = _pole_fit(f[sel], spectrum[sel], f_peak, zeta0, f_lo, f_hi, df)
    if fn <= f_lo * (1 + 1e-6) or fn >= f_hi * (1 - 1e-6):
        raise AnalysisError(f"pole fit: f_n={fn:.4g} Hz ran to the edge of the fit band ({f_lo:.4g}, {f_hi:.4g}) Hz; "
                            "expected a resonance inside it (check the band and the channels)")
    return fn, zeta, res, coef, f_peak, zeta_hp, sel, (f_lo, f_hi)


def identify_mode(
    record: Record,
    channels: Sequence[str],
    band: tuple[float, float],
    *,
    segment_duration: float = 4.0,
    tones: Sequence[float] | str = "auto",
    tone_channels: Sequence[str] | None = None,
    speed_kmh: float | None = None,
    wheelset_x: Sequence[float] | None = None,
    filter_floor: float = 0.05,
    fit_width: float = 0.15,
) -> IdentifiedMode:
    """Identify the dominant mode in ``band`` from output-only channels (see the module docstring).

    Parameters
    ----------
    record, channels
        The record and the response channels used (one or more, e.g. carbody accelerometers).
    band
        ``(f_low, f_high)`` Hz searched for the peak; ``f_high`` above the Nyquist frequency raises
        AnalysisError.
    segment_duration
        Welch segment length (s); the line spacing is its inverse.
    tones
        ``"auto"`` (:func:`find_tones` on ``tone_channels``, default all channels of the record), a
        list of frequencies (Hz) to remove, or ``()`` for none.
    speed_kmh, wheelset_x
        Running speed and wheelset positions (m from the front end): divide out the wheelset filter
        of a symmetric mode. Both or neither.
    filter_floor
        Lines where the wheelset filter is below this are left out.
    fit_width
        Half-width of the fit band relative to the peak frequency.
    """
    record.require_channels(list(channels))
    if not channels:
        raise AnalysisError("identify_mode: channels=[]; expected at least one response channel")
    lo, hi = (float(b) for b in band)
    if not 0 < lo < hi:
        raise AnalysisError(f"band=({lo:g}, {hi:g}) Hz; expected 0 < f_low < f_high")
    record.require_band(hi * (1 + fit_width), key="band upper edge (with the fit margin)")
    if isinstance(tones, str):
        if tones != "auto":
            raise AnalysisError(f"tones={tones!r}; expected 'auto' or a list of frequencies in Hz")
        tones = find_tones(record, list(tone_channels or record.channels), (0.5 * lo, hi * (1 + fit_width)))
    tones = tuple(float(t) for t in tones)
    clean = remove_tones(record, channels, tones)
    f, s1 = first_singular_value(clean, channels, segment_duration)
    df = f[1] - f[0]
    usable = np.ones(f.size, dtype=bool)
    for ft in tones:  # the line under a subtracted tone lost the tone's projection: leave it out
        usable &= np.abs(f - ft) > 0.5 * df
    corrected, tone_usable = s1.copy(), usable.copy()
    if (speed_kmh is None) != (wheelset_x is None):
        raise AnalysisError("identify_mode: speed_kmh and wheelset_x go together; expected both or neither")
    if speed_kmh is not None:
        if not (np.isfinite(speed_kmh) and speed_kmh > 0):
            raise AnalysisError(f"speed={speed_kmh!r} km/h; expected a finite speed > 0")
        h = wheelset_filter(f, wheelset_x, speed_kmh / 3.6)
        usable &= h >= filter_floor
        corrected = s1 / np.maximum(h, filter_floor)
    fn, zeta, res, coef, f_peak, zeta_hp, sel, (f_lo, f_hi) = _peak_and_fit(
        f, corrected, usable & (corrected > 0), (lo, hi), fit_width, df)
    h_mode = None
    if speed_kmh is not None:
        h_mode = float(wheelset_filter(np.array([fn]), wheelset_x, speed_kmh / 3.6)[0])
        if h_mode < FILTER_WARNING:
            warnings.warn(f"mode at {fn:.4g} Hz lies near a zero of the wheelset filter at {speed_kmh:g} km/h "
                          f"(filter {h_mode:.2g} < {FILTER_WARNING:g}): the track barely excites it and the estimate "
                          "may be biased by a few per cent; a record at another speed is better", UserWarning,
                          stacklevel=2)
        try:  # a second estimate without the correction: a gross disagreement means a hidden mode
            fn_raw = _peak_and_fit(f, s1, tone_usable & (s1 > 0), (lo, hi), fit_width, df)[0]
        except AnalysisError:
            fn_raw = float("nan")
        if not abs(fn_raw / fn - 1) <= DISAGREEMENT:
            warnings.warn(f"mode estimates with and without the wheelset filter at {speed_kmh:g} km/h disagree "
                          f"({fn:.4g} vs {fn_raw:.4g} Hz): the mode may sit at a filter zero, hidden from the "
                          "track; a record at another speed is better", UserWarning, stacklevel=2)
    fit = np.full(f.size, np.nan)
    inside = (f >= f_lo) & (f <= f_hi)
    u = (f[inside] - f_peak) / f_peak
    fit[inside] = np.exp(coef[0] + coef[1] * u + coef[2] * u**2) * _smoothed_pole(
        f[inside], fn, zeta, df, window_kernel())
    ds = xr.Dataset(
        {"s1": ("frequency", s1, {"units": "(m/s^2)^2/Hz", "long_name": "first singular value"}),
         "corrected": ("frequency", corrected, {"units": "(m/s^2)^2/Hz"}),
         "fit": ("frequency", fit, {"units": "(m/s^2)^2/Hz"}),
         "used": ("frequency", sel)},
        coords={"frequency": ("frequency", f, {"units": "Hz"})},
        attrs={"channels": ", ".join(channels), "line_spacing": df},
    )
    return IdentifiedMode(
        frequency_hz=fn, damping_ratio=zeta, peak_frequency_hz=f_peak, half_power_damping=float(zeta_hp),
        channels=tuple(channels), band=(lo, hi), fit_band=(float(f_lo), float(f_hi)), tones_hz=tones,
        fit_rms_db=float(10 / np.log(10) * np.sqrt(np.mean(res**2))),
        speed_kmh=None if speed_kmh is None else float(speed_kmh), spectrum=ds, filter_at_mode=h_mode,
    )
