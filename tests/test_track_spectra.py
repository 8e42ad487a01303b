"""Track irregularity spectra against the reference test vectors (standards.md §3)."""

from __future__ import annotations

import dataclasses
import math
import pickle

import numpy as np
import pytest
from scipy import integrate

from railvib.errors import AnalysisError, RailvibError, SpecError
from railvib.track import (
    CHANNELS,
    china_spectrum,
    fra_spectrum,
    german_spectrum,
    list_spectra,
    load_spectrum_csv,
    spectrum,
    spectrum_names,
    units,
)

WAVELENGTH_1_120 = (1 / 120.0, 1.0)


@pytest.mark.parametrize("omega, expected", [(0.1, 3.8118e-5), (1.0, 1.6313e-7)])
def test_german_low_vertical_values_in_source_units(omega, expected):
    assert german_spectrum("low").psd_angular(omega) == pytest.approx(expected, rel=1e-4)


@pytest.mark.parametrize(
    "level, channel, rms_mm",
    [("low", "vertical", 2.570), ("low", "alignment", 1.863), ("low", "gauge", 0.329),
     ("high", "vertical", 4.206), ("high", "alignment", 3.167), ("high", "gauge", 0.459)],
)
def test_german_rms_over_1_to_120_m(level, channel, rms_mm):
    s = german_spectrum(level, channel)
    assert s.band == pytest.approx(WAVELENGTH_1_120)
    assert s.rms() * 1e3 == pytest.approx(rms_mm, abs=6e-4)


def test_german_cross_level_is_rail_height_difference():
    """Cross level = (2b)² × the source's angle PSD (A_v/b² form), b = 0.75 m."""
    omega = np.array([0.05, 0.3, 2.0])
    av, wc, wr, ws, b = 4.032e-7, 0.8246, 0.0206, 0.4380, 0.75
    angle = (av / b**2) * wc**2 * omega**2 / ((omega**2 + wr**2) * (omega**2 + wc**2) * (omega**2 + ws**2))
    s = german_spectrum("low", "cross_level")
    np.testing.assert_allclose(s.psd_angular(omega), (2 * b) ** 2 * angle, rtol=1e-12)
    assert "2bθ" in s.note


@pytest.mark.parametrize("cls, expected", [(1, 0.12249), (6, 3.4298e-3)])
def test_fra_vertical_at_one_rad_per_m_in_cm2(cls, expected):
    assert fra_spectrum(cls).psd_angular(1.0) * 1e4 == pytest.approx(expected, rel=1e-4)


@pytest.mark.parametrize(
    "cls, channel, rms_cm",
    [(1, "vertical", 3.757), (1, "alignment", 6.262), (6, "vertical", 0.629), (6, "alignment", 0.629),
     (5, "vertical", 1.563)],
)
def test_fra_rms_over_1524_to_3048_m(cls, channel, rms_cm):
    s = fra_spectrum(cls, channel)
    assert s.wavelength_band == pytest.approx((1.524, 304.8))
    assert s.rms() * 100 == pytest.approx(rms_cm, abs=6e-4)


def test_fra_recalled_channels_say_so():
    assert "recalled" in fra_spectrum(3, "gauge").note
    assert fra_spectrum(3, "vertical").note == ""


@pytest.mark.parametrize("n, expected_mm2", [(0.01, 63.27), (0.1, 0.4577)])
def test_china_vertical_values(n, expected_mm2):
    assert china_spectrum().psd(n) * 1e6 == pytest.approx(expected_mm2, rel=2e-4)


@pytest.mark.parametrize(
    "channel, rms_mm", [("vertical", 1.220), ("alignment", 0.668), ("cross_level", 0.524), ("gauge", 0.344)]
)
def test_china_rms_over_2_to_200_m(channel, rms_mm):
    s = china_spectrum(channel)
    assert s.standard == "TB/T 3352-2014"
    assert s.rms() * 1e3 == pytest.approx(rms_mm, abs=6e-4)


@pytest.mark.parametrize("channel", CHANNELS)
def test_china_segments_continuous_at_breakpoints(channel):
    s = china_spectrum(channel)
    for nb in s.breakpoints():
        below, above = s.psd([nb * (1 - 1e-9), nb * (1 + 1e-9)])
        assert above / below == pytest.approx(1.0, abs=4e-3)


def test_variance_matches_closed_form_for_china():
    s = china_spectrum("vertical")
    edges = (0.005, *s.breakpoints(), 0.5)
    from railvib.track.china import CHINA_COEFFICIENTS

    c = CHINA_COEFFICIENTS["vertical"]
    closed = sum(a * (f2 ** (1 - k) - f1 ** (1 - k)) / (1 - k)
                 for a, k, f1, f2 in zip(c.a, c.k, edges[:-1], edges[1:]))
    assert s.variance() == pytest.approx(closed * 1e-6, rel=1e-9)


def test_unit_conversion_example():
    """German low vertical, λ = 20 m, V = 300 km/h (standards.md §3.4)."""
    s = german_spectrum("low")
    v = 300 / 3.6
    n = units.wavelength_to_cycles(20.0)
    omega = units.cycles_to_angular(n)
    assert omega == pytest.approx(0.3142, abs=1e-4)
    assert s.psd_angular(omega) == pytest.approx(3.5522e-6, rel=1e-4)
    assert s.psd(n) == pytest.approx(2.2319e-5, rel=1e-4)
    f = units.temporal_frequency(n, v)
    assert f == pytest.approx(4.167, abs=1e-3)
    assert s.psd_temporal(f, v) == pytest.approx(2.6783e-7, rel=1e-4)
    assert units.spatial_psd(units.temporal_psd(s.psd(n), v), v) == pytest.approx(s.psd(n))
    assert units.psd_cycles_to_angular(units.psd_angular_to_cycles(1.5)) == pytest.approx(1.5)


def test_conversions_keep_variance():
    s = fra_spectrum(4)
    lo, hi = s.band
    var_n = s.variance()
    var_omega = integrate.quad(s.psd_angular, 2 * math.pi * lo, 2 * math.pi * hi, limit=200)[0]
    v = 50.0
    var_t = integrate.quad(lambda f: s.psd_temporal(f, v), v * lo, v * hi, limit=200)[0]
    assert var_omega == pytest.approx(var_n, rel=1e-6)
    assert var_t == pytest.approx(var_n, rel=1e-6)


@pytest.mark.parametrize("speed", [0.0, -10.0, float("nan")])
def test_speed_must_be_positive(speed):
    with pytest.raises(AnalysisError, match="speed"):
        german_spectrum("low").psd_temporal(1.0, speed)


def test_psd_needs_positive_frequency():
    with pytest.raises(AnalysisError, match="spatial_frequency"):
        fra_spectrum(1).psd([0.0, 0.1])


def test_registry_names_and_errors():
    names = spectrum_names()
    assert names == ("german-low", "german-high", *(f"fra-{i}" for i in range(1, 7)), "china-hsr")
    assert [i.name for i in list_spectra()] == list(names)
    assert all(set(i.channels) == set(CHANNELS) for i in list_spectra())
    assert spectrum("fra-3", "alignment").psd(0.1) == fra_spectrum(3, "alignment").psd(0.1)
    with pytest.raises(SpecError, match="german-low") as err:
        spectrum("german-medium")
    assert "'german-medium'" in str(err.value) and "\n" not in str(err.value)
    with pytest.raises(SpecError, match="cross_level"):
        spectrum("china-hsr", "twist")


def test_spectra_are_frozen_and_band_is_changed_explicitly():
    s = german_spectrum("high")
    with pytest.raises(dataclasses.FrozenInstanceError):
        s.band = (0.001, 1.0)  # type: ignore[misc]
    wide = s.with_band(1 / 200, 2.0)
    assert wide.band == (1 / 200, 2.0) and s.band == pytest.approx(WAVELENGTH_1_120)
    assert wide.variance() > s.variance()
    with pytest.raises(AnalysisError, match="band"):
        s.with_band(1.0, 0.5)


def test_csv_spectrum_log_log_interpolation(tmp_path):
    ref = german_spectrum("low")
    n = np.geomspace(0.01, 1.0, 60)
    path = tmp_path / "user.csv"
    lines = ["spatial_frequency,psd"] + [f"{a:.10e},{b * 1e6:.10e}" for a, b in zip(n, ref.psd(n))]
    path.write_text("\n".join(lines) + "\n")
    s = load_spectrum_csv(path, channel="vertical", value_scale=1e-6)
    assert s.band == pytest.approx((0.01, 1.0))
    np.testing.assert_allclose(s.psd(n), ref.psd(n), rtol=1e-9)
    mid = np.sqrt(n[1:] * n[:-1])
    np.testing.assert_allclose(s.psd(mid), ref.psd(mid), rtol=5e-3)  # smooth spectrum, 60 points
    assert s.psd(2.0) == 0.0
    assert s.variance() == pytest.approx(ref.variance((0.01, 1.0)), rel=5e-3)
    # a power law is exact in log-log interpolation
    path.write_text("0.01,1e-4\n1.0,1e-10\n")
    pl = load_spectrum_csv(path)
    assert pl.psd(0.1) == pytest.approx(1e-7, rel=1e-12)


@pytest.mark.parametrize(
    "text, match",
    [("0.1,1e-6\n0.05,1e-7\n0.2,1e-8\n", "row 2.*strictly increasing"),
     ("0.1,1e-6\n0.2,-1e-7\n", "row 2.*> 0"),
     ("0.1,1e-6\n", "≥ 2 rows"),
     ("f,s\n0.1,1e-6\nabc,1\n", "line 3"),
     ("0.1,1e-6,3\n0.2,1e-7,3\n", "columns")],
)
def test_csv_spectrum_bad_tables(tmp_path, text, match):
    path = tmp_path / "bad.csv"
    path.write_text(text)
    with pytest.raises(SpecError, match=match):
        load_spectrum_csv(path)


def test_errors_pickle():
    try:
        spectrum("nope")
    except RailvibError as exc:
        again = pickle.loads(pickle.dumps(exc))
        assert type(again) is SpecError and str(again) == str(exc)
