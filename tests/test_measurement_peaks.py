"""Peaks and harmonic families on synthetic records with known content."""

from __future__ import annotations

import numpy as np
import pytest

from railvib.errors import AnalysisError
from railvib.measurement import (
    Record,
    Tone,
    amplitude_spectrum,
    find_harmonic_families,
    find_peaks,
    harmonic_tones,
    synthetic_record,
    welch_psd,
)

# Rotor unbalance family off the FFT lines (60 s record: lines every 1/60 Hz) plus a non-harmonic line.
ROTOR = harmonic_tones(10.03, [1.0, 0.5, 0.3, 0.2])
OTHER = Tone(23.71, 0.4)


@pytest.fixture(scope="module")
def spectrum():
    rec = synthetic_record({"eq": ROTOR + [OTHER]}, duration=60.0, sample_rate=1000.0, noise=0.05, seed=7)
    return amplitude_spectrum(rec, "eq", f_max=200.0)


def test_peaks_at_the_right_frequencies_and_amplitudes(spectrum):
    peaks = find_peaks(spectrum)
    truth = sorted(ROTOR + [OTHER], key=lambda t: t.frequency)
    assert peaks.sizes["peak"] == len(truth)  # no noise lines, no window side lobes
    np.testing.assert_allclose(peaks["frequency"].values, [t.frequency for t in truth], atol=2e-3)
    np.testing.assert_allclose(peaks["amplitude"].values, [t.amplitude for t in truth], rtol=0.01)
    assert peaks.attrs["interpolation"] == "hann" and peaks["amplitude"].attrs["units"] == "m/s^2"


@pytest.mark.parametrize("offset", [0.0, 0.25, 0.5, 0.77])
def test_hann_interpolation_is_exact_between_lines(offset):
    f = 10.0 + offset / 8.0  # 8 s record: lines every 0.125 Hz
    rec = synthetic_record({"a": [Tone(f, 0.6)]}, duration=8.0, sample_rate=256.0)
    peaks = find_peaks(amplitude_spectrum(rec, "a"))
    assert peaks.sizes["peak"] == 1
    assert peaks["frequency"].item() == pytest.approx(f, abs=1e-4)
    assert peaks["amplitude"].item() == pytest.approx(0.6, rel=1e-3)
    quad = find_peaks(amplitude_spectrum(rec, "a"), interpolation="quadratic")
    assert quad["amplitude"].item() == pytest.approx(0.6, rel=0.04)  # log-parabola: <= 3.8 % for Hann
    assert quad["frequency"].item() == pytest.approx(f, abs=0.01)


def test_clean_signal_side_lobes_are_not_peaks():
    rec = synthetic_record({"a": [Tone(10.03, 1.0), Tone(10.4, 0.01)]}, duration=60.0, sample_rate=1000.0)
    for window in ("hann", "blackmanharris", "flattop"):
        peaks = find_peaks(amplitude_spectrum(rec, "a", window=window))
        np.testing.assert_allclose(peaks["frequency"].values, [10.03, 10.4], atol=5e-3)


def test_weak_peak_rules_and_band(spectrum):
    assert find_peaks(spectrum, threshold=0.35)["frequency"].size == 3
    assert find_peaks(spectrum, max_peaks=3)["amplitude"].values.min() == pytest.approx(0.4, rel=0.01)
    in_band = find_peaks(spectrum, band=(15.0, 35.0))["frequency"].values
    np.testing.assert_allclose(in_band, [20.06, 23.71, 30.09], atol=2e-3)
    with pytest.raises(AnalysisError, match="band=.*sample_rate=1000 Hz"):
        find_peaks(spectrum, band=(10.0, 800.0))
    with pytest.raises(AnalysisError, match="above the spectrum's 200 Hz"):  # cropped at f_max=200
        find_peaks(spectrum, band=(10.0, 300.0))


def test_peaks_of_a_psd():
    rec = synthetic_record({"a": [Tone(16.0, 0.5)]}, duration=64.0, sample_rate=512.0, noise=0.2)
    psd = welch_psd(rec, "a", segment_duration=4.0)
    peaks = find_peaks(psd)
    assert peaks.sizes["peak"] == 1 and peaks["frequency"].item() == pytest.approx(16.0, abs=0.02)


def test_harmonic_family_with_fundamental_and_orders(spectrum):
    result = find_harmonic_families(find_peaks(spectrum))
    assert len(result.families) == 1
    family = result.families[0]
    assert family.fundamental == pytest.approx(10.03, abs=2e-3)
    assert family.orders == (1, 2, 3, 4)
    assert max(abs(m) for m in family.mismatch) < 5e-3
    # the 23.71 Hz line is not a multiple of 10.03 Hz: it stays on its own
    np.testing.assert_allclose(result.unassigned["frequency"].values, [23.71], atol=2e-3)
    assert result.peaks["family"].values.tolist() == [0, 0, -1, 0, 0]
    assert result.peaks["order"].values.tolist() == [1, 2, 0, 3, 4]


def test_two_sources_and_a_stray_subharmonic():
    fan = harmonic_tones(24.5, [0.3, 0.15])  # 24.5 and 49 Hz
    rotor = harmonic_tones(10.0, [1.0, 0.6, 0.4, 0.25])
    stray = Tone(5.0, 0.05)  # 5 Hz would "explain" 10, 20, 30, 40 as orders 2, 4, 6, 8
    rec = synthetic_record({"eq": rotor + fan + [stray]}, duration=30.0, sample_rate=1000.0, noise=0.02)
    result = find_harmonic_families(find_peaks(amplitude_spectrum(rec, "eq", f_max=100.0)))
    found = {round(f.fundamental, 2): f.orders for f in result.families}
    assert found == {10.0: (1, 2, 3, 4), 24.5: (1, 2)}
    np.testing.assert_allclose(result.unassigned["frequency"].values, [5.0], atol=1e-3)


def test_tolerance_follows_rotor_speed_drift():
    # order n off by n * 0.6 % (a rotor 0.6 % faster at high orders' dominant moments)
    tones = [Tone(10.0 * n * (1 + 0.006 * (n > 1)), a) for n, a in zip(range(1, 5), [1.0, 0.5, 0.3, 0.2])]
    rec = synthetic_record({"eq": tones}, duration=30.0, sample_rate=1000.0, noise=0.01)
    peaks = find_peaks(amplitude_spectrum(rec, "eq", f_max=100.0))
    assert find_harmonic_families(peaks).families[0].orders == (1, 2, 3, 4)
    strict = find_harmonic_families(peaks, tolerance=0.001)
    assert all(f.orders != (1, 2, 3, 4) for f in strict.families)


def test_family_argument_errors(spectrum):
    peaks = find_peaks(spectrum)
    with pytest.raises(AnalysisError, match="tolerance"):
        find_harmonic_families(peaks, tolerance=0.0)
    with pytest.raises(AnalysisError, match="min_peaks"):
        find_harmonic_families(peaks, min_peaks=1)


def test_wandering_rotor_speed_gives_one_family():
    """Field-like record: the rotor speed wanders by 0.3 %, smearing each order over many lines."""
    fs, n = 1000.0, 120_000
    t = np.arange(n) / fs
    f0 = 10.0 * (1 + 0.003 * np.sin(2 * np.pi * t / 60.0))
    phase = 2 * np.pi * np.cumsum(f0) / fs
    x = sum(a * np.sin(k * phase) for k, a in zip(range(1, 5), [0.8, 0.4, 0.25, 0.15]))
    x = x + np.random.default_rng(3).normal(0, 0.05, n)
    rec = Record.from_arrays({"eq": x}, fs)
    whole = find_peaks(amplitude_spectrum(rec, "eq", f_max=100.0))
    assert whole.sizes["peak"] > 8  # the whole-record spectrum resolves the frequency modulation
    for peaks in (
        find_peaks(amplitude_spectrum(rec, "eq", f_max=100.0), min_separation=2.0),
        find_peaks(amplitude_spectrum(rec, "eq", f_max=100.0, segment_duration=4.0)),
    ):
        result = find_harmonic_families(peaks)
        assert [f.orders for f in result.families] == [(1, 2, 3, 4)]
        assert result.families[0].fundamental == pytest.approx(10.0, rel=0.005)
    averaged = find_peaks(amplitude_spectrum(rec, "eq", f_max=100.0, segment_duration=4.0))
    np.testing.assert_allclose(averaged["amplitude"].values, [0.8, 0.4, 0.25, 0.15], rtol=0.1)
