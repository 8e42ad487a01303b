"""Profile synthesis (variance and spectrum shape vs the PSD) and measured profiles."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import integrate

from railvib.errors import AnalysisError, SpecError
from railvib.track import (
    TrackProfile,
    china_spectrum,
    german_spectrum,
    load_profile_csv,
    profile_from_samples,
    synthesize_profile,
)


def _quad_variance(spec, lo, hi):
    """Independent reference: adaptive quadrature of the PSD over the band, in log n."""
    pts = [np.log(b) for b in spec.breakpoints() if lo < b < hi]
    val, _ = integrate.quad(lambda u: spec.psd(np.exp(u)) * np.exp(u), np.log(lo), np.log(hi),
                            points=pts or None, limit=400)
    return val


def test_ifft_variance_equals_psd_integral_china():
    s = china_spectrum("vertical")
    p = synthesize_profile(s, length=2000.0, spacing=0.25, seed=3)
    target = _quad_variance(s, *s.band)
    assert target * 1e6 == pytest.approx(1.4889, rel=5e-4)  # reference value (mm²), given to 5 digits
    assert p.variance() == pytest.approx(target, rel=2e-3)
    assert p.attrs["expected_variance"] == pytest.approx(target, rel=1e-4)


def test_ifft_variance_per_sub_band_follows_the_psd():
    """The periodic profile's FFT lines carry exactly the PSD's variance in each octave band."""
    s = german_spectrum("low")
    p = synthesize_profile(s, length=1200.0, spacing=0.1, seed=11)
    n_pts = p.value.size
    x = np.fft.rfft(p.value)
    n = np.fft.rfftfreq(n_pts, p.spacing)
    line_var = 2 * np.abs(x) ** 2 / n_pts**2
    for lo, hi in [(0.02, 0.04), (0.08, 0.16), (0.4, 0.8)]:
        sel = (n >= lo) & (n < hi)
        edges_lo = n[sel][0] - 0.5 * (n[1] - n[0])
        edges_hi = n[sel][-1] + 0.5 * (n[1] - n[0])
        assert line_var[sel].sum() == pytest.approx(_quad_variance(s, edges_lo, edges_hi), rel=1e-3)


def test_harmonic_variance_close_to_integral():
    s = german_spectrum("low").with_band(1 / 50, 1.0)
    target = _quad_variance(s, *s.band)
    variances = [synthesize_profile(s, 4000.0, 0.25, seed=k, method="harmonic", n_lines=800).variance()
                 for k in range(4)]
    # single realisations scatter by a few per cent; their mean must be within 2 %
    assert all(abs(v / target - 1) < 0.08 for v in variances)
    assert np.mean(variances) == pytest.approx(target, rel=0.02)


def test_seed_reproducible_and_result_labelled():
    s = china_spectrum("alignment")
    a = synthesize_profile(s, 500.0, 0.5, seed=42, band=(0.005, 0.2))
    b = synthesize_profile(s, 500.0, 0.5, seed=42, band=(0.005, 0.2))
    c = synthesize_profile(s, 500.0, 0.5, seed=43, band=(0.005, 0.2))
    np.testing.assert_array_equal(a.value, b.value)
    assert not np.allclose(a.value, c.value)
    assert a.position[0] == 0.0 and a.position[-1] == pytest.approx(500.0) and a.spacing == 0.5
    da = a.to_dataarray()
    assert da.dims == ("position",) and da.attrs["units"] == "m"
    assert da["position"].attrs["units"] == "m"
    assert da.attrs["channel"] == "alignment" and da.attrs["standard"] == "TB/T 3352-2014"
    assert a.at([0.25]) == pytest.approx(0.5 * (a.value[0] + a.value[1]))


def test_band_limited_profile_has_no_variance_outside_band():
    s = german_spectrum("high")
    p = synthesize_profile(s, 600.0, 0.1, seed=0, band=(0.05, 0.2))
    x = np.fft.rfft(p.value)
    n = np.fft.rfftfreq(p.value.size, p.spacing)
    dn = n[1]
    outside = (n < 0.05 - dn) | (n > 0.2 + dn)
    assert np.max(np.abs(x[outside])) < 1e-12 * np.max(np.abs(x))


@pytest.mark.parametrize(
    "kwargs, match",
    [({"length": 100.0, "spacing": 0.25}, "longest wavelength"),
     ({"length": 2000.0, "spacing": 1.5}, "spacing"),
     ({"length": 2000.0, "spacing": 0.25, "band": (0.001, 0.5)}, "valid band"),
     ({"length": -1.0, "spacing": 0.25}, "length"),
     ({"length": 2000.0, "spacing": 0.25, "method": "magic"}, "method")],
)
def test_synthesis_bad_settings(kwargs, match):
    with pytest.raises(AnalysisError, match=match):
        synthesize_profile(china_spectrum(), **kwargs)


def test_measured_profile_roundtrip_csv(tmp_path):
    x = np.arange(200) * 0.25
    z_mm = np.sin(x / 3.0)
    path = tmp_path / "profile.csv"
    path.write_text("position_m,value_mm\n" + "\n".join(f"{a},{b}" for a, b in zip(x, z_mm)))
    p = load_profile_csv(path, channel="vertical", value_scale=1e-3)
    assert isinstance(p, TrackProfile)
    np.testing.assert_allclose(p.value, z_mm * 1e-3)
    assert p.spacing == 0.25 and p.channel == "vertical"


@pytest.mark.parametrize(
    "position, match",
    [(np.arange(10) * 0.25, "too short"),
     (np.r_[np.arange(50) * 0.25, 12.6, np.arange(52, 100) * 0.25], "uneven sampling"),
     (np.r_[np.arange(50) * 0.25, 12.0, np.arange(51, 100) * 0.25], "strictly increasing")],
)
def test_measured_profile_checks(position, match):
    with pytest.raises(SpecError, match=match):
        profile_from_samples(position, np.zeros_like(position))


def test_measured_profile_min_length_and_channel():
    x = np.arange(100) * 0.25
    with pytest.raises(SpecError, match="too short"):
        profile_from_samples(x, np.zeros_like(x), min_length=100.0)
    with pytest.raises(SpecError, match="channel"):
        profile_from_samples(x, np.zeros_like(x), channel="twist")
