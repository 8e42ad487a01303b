"""Spectra: amplitude scaling, Welch PSD Parseval consistency, spectrogram, band checks."""

from __future__ import annotations

import numpy as np
import pytest

from railvib.errors import AnalysisError
from railvib.measurement import Tone, amplitude_spectrum, spectrogram, synthetic_record, welch_psd


def test_sine_on_a_line_reads_its_amplitude():
    rec = synthetic_record({"a": [Tone(10.0, 0.7), Tone(40.0, 0.2)]}, duration=10.0, sample_rate=1000.0)
    spec = amplitude_spectrum(rec, "a")
    assert spec.dims == ("frequency",) and spec.attrs["units"] == "m/s^2"
    assert spec.attrs["line_spacing"] == pytest.approx(0.1)
    assert spec.sel(frequency=10.0).item() == pytest.approx(0.7, rel=1e-9)
    assert spec.sel(frequency=40.0).item() == pytest.approx(0.2, rel=1e-9)


@pytest.mark.parametrize("window", ["flattop", "hann"])
def test_rms_averaged_segments_keep_the_amplitude(window):
    rec = synthetic_record({"a": [Tone(12.5, 1.3)]}, duration=20.0, sample_rate=500.0, noise=0.05)
    spec = amplitude_spectrum(rec, "a", window=window, segment_duration=2.0, f_max=100.0)
    assert spec.attrs["n_averages"] == 19 and spec["frequency"].values[-1] == 100.0
    assert spec.sel(frequency=12.5).item() == pytest.approx(1.3, rel=0.01)


def test_welch_psd_integral_is_the_variance():
    rec = synthetic_record(
        {"a": [Tone(10.0, 0.5), Tone(33.3, 0.2)]}, duration=60.0, sample_rate=1000.0, noise=0.3, seed=3
    )
    psd = welch_psd(rec, "a", segment_duration=4.0)
    assert psd.attrs["units"] == "(m/s^2)^2/Hz" and psd.attrs["kind"] == "psd"
    variance = np.var(rec.values("a"))
    integral = float(psd.sum()) * psd.attrs["line_spacing"]
    assert integral == pytest.approx(variance, rel=0.01)
    # white noise level: sigma^2 / (fs / 2) away from the tones
    level = float(psd.sel(frequency=slice(100, 400)).mean())
    assert level == pytest.approx(0.3**2 / 500.0, rel=0.05)


def test_welch_psd_matches_scipy():
    import scipy.signal as sig

    rec = synthetic_record({"a": [Tone(7.0, 1.0)]}, duration=16.0, sample_rate=256.0, noise=0.1)
    psd = welch_psd(rec, "a", segment_duration=2.0)
    f, ref = sig.welch(rec.values("a"), fs=256.0, nperseg=512, noverlap=256, window="hann")
    np.testing.assert_allclose(psd["frequency"].values, f)
    np.testing.assert_allclose(psd.values, ref, rtol=1e-10)


def test_spectrogram_follows_a_step_in_frequency():
    fs = 400.0
    t = np.arange(int(20 * fs)) / fs
    x = np.where(t < 10, np.sin(2 * np.pi * 20 * t), np.sin(2 * np.pi * 50 * t))
    from railvib.measurement import Record

    rec = Record.from_arrays({"a": x}, fs)
    sg = spectrogram(rec, "a", segment_duration=1.0, scaling="amplitude")
    assert sg.dims == ("frequency", "time")
    early = sg.sel(time=slice(0, 9)).idxmax("frequency").values
    late = sg.sel(time=slice(11, 20)).idxmax("frequency").values
    assert np.all(early == 20.0) and np.all(late == 50.0)
    assert float(sg.sel(frequency=20.0).isel(time=0)) == pytest.approx(1.0, rel=1e-6)
    psg = spectrogram(rec, "a", segment_duration=1.0)
    assert psg.attrs["units"] == "(m/s^2)^2/Hz"


def test_band_and_segment_errors():
    rec = synthetic_record({"a": [Tone(10.0, 1.0)]}, duration=2.0, sample_rate=200.0)
    with pytest.raises(AnalysisError, match="f_max=150 Hz.*expected 0 < f_max <= 100 Hz"):
        amplitude_spectrum(rec, "a", f_max=150.0)
    with pytest.raises(AnalysisError, match="segment_duration=4 s is longer than the record"):
        welch_psd(rec, "a", segment_duration=4.0)
    with pytest.raises(AnalysisError, match="overlap"):
        welch_psd(rec, "a", segment_duration=1.0, overlap=1.0)
