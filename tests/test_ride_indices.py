"""Ride indices from a PSD and from a time series: sines, lines, and the two forms against each other."""

import numpy as np
import pytest

from railvib.comfort import sperling_from_psd, sperling_sine, weighted_rms_from_psd, weighting
from railvib.errors import AnalysisError
from railvib.ride.indices import HarmonicLine, band_integral, psd_indices, series_indices


def test_band_integral_interpolates_the_ends():
    f = np.linspace(0.0, 10.0, 11)
    assert band_integral(f, 2.0 * f, 2.5, 7.5) == pytest.approx(7.5**2 - 2.5**2)
    assert band_integral(f, np.ones(11), 20.0, 30.0) == 0.0


def test_sine_series_gives_the_analytic_indices():
    fs, f0, amp = 500.0, 4.0, 0.3
    t = np.arange(int(60 * fs)) / fs
    ix = series_indices(amp * np.sin(2 * np.pi * f0 * t), fs, discard_s=10.0)
    assert ix.rms == pytest.approx(amp / np.sqrt(2), rel=1e-6)
    assert ix.rms_wb == pytest.approx(float(weighting("Wb").magnitude(f0)) * amp / np.sqrt(2), rel=5e-3)
    assert ix.sperling == pytest.approx(sperling_sine(amp, f0, method="weighting").value, rel=1e-6)
    assert ix.sperling_rating == sperling_sine(amp, f0, method="weighting").rating
    assert ix.cc_z == pytest.approx(ix.rms_wb, rel=1e-2)
    assert ix.n_mv_lower_bound == pytest.approx(6 * ix.rms_wb, rel=1e-2)
    assert 0.9 < ix.extra["sperling_gb5599_mean"] / sperling_sine(amp, f0).value < 1.05


def test_lines_add_to_the_psd_as_amplitude_squared_over_two():
    f = np.linspace(0.5, 40.0, 400)
    zero = np.zeros_like(f)
    line = HarmonicLine(6.3, 0.2)
    ix = psd_indices(f, zero, [line])
    assert ix.rms == pytest.approx(0.2 / np.sqrt(2))
    assert ix.rms_wb == pytest.approx(float(weighting("Wb").magnitude(6.3)) * 0.2 / np.sqrt(2))
    assert ix.sperling == pytest.approx(sperling_sine(0.2, 6.3, method="weighting").value, rel=1e-12)
    assert psd_indices(f, zero, [HarmonicLine(60.0, 0.2)]).rms == 0.0  # outside the band: left out
    random_part = psd_indices(f, np.full_like(f, 1e-3))
    both = psd_indices(f, np.full_like(f, 1e-3), [line])
    assert both.rms**2 == pytest.approx(random_part.rms**2 + 0.02)


def test_psd_indices_agree_with_the_comfort_package():
    f = np.geomspace(0.5, 30.0, 3000)
    g = 1e-3 / (1 + (f / 8.0) ** 4)
    ix = psd_indices(f, g)
    assert ix.rms_wb == pytest.approx(weighted_rms_from_psd(f, g, "Wb").value, rel=1e-12)
    assert ix.sperling == pytest.approx(sperling_from_psd(f, g).value, rel=1e-12)
    assert ix.rms == pytest.approx(np.sqrt(np.trapezoid(g, f)), rel=1e-12)


def test_series_and_psd_routes_agree_on_filtered_noise():
    """Noise shaped by a known filter: the series indices against the PSD indices of the same filter."""
    fs, n = 400.0, 2**17
    rng = np.random.default_rng(3)
    spec = np.fft.rfft(rng.normal(size=n))
    f = np.fft.rfftfreq(n, 1 / fs)
    shape = 1.0 / (1 + 1j * f / 5.0) ** 2
    x = np.fft.irfft(spec * shape, n=n)
    g = 2.0 * np.abs(shape) ** 2 / fs  # one-sided PSD of the filtered unit-variance white noise
    band = (0.5, 60.0)
    ts = series_indices(x, fs, band_hz=band, filter_method="fft")
    ps = psd_indices(f[1:], g[1:], band_hz=band)
    assert ts.rms == pytest.approx(ps.rms, rel=0.03)
    assert ts.rms_wb == pytest.approx(ps.rms_wb, rel=0.03)
    assert ts.sperling == pytest.approx(ps.sperling, rel=0.01)


def test_bad_series_input():
    with pytest.raises(AnalysisError, match="fs"):
        series_indices(np.ones(100), 0.0)
    with pytest.raises(AnalysisError, match="discard_s"):
        series_indices(np.ones(100), 100.0, discard_s=5.0)
    with pytest.raises(AnalysisError, match="PSD"):
        psd_indices([1.0, 0.5], [1.0, 1.0])
