"""ISO 8041 / ISO 2631 weightings: reference magnitudes, analogue/digital agreement."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import signal as sps

from railvib.comfort import WEIGHTINGS, apply_weighting, weighting, weighting_names
from railvib.errors import AnalysisError, SpecError

# |W| at 100 rad/s (ISO 8041 calibration point), computed values of standards.md §2.3
AT_100_RAD_S = {"Wb": 0.81256, "Wc": 0.51445, "Wd": 0.12608, "We": 0.06287, "Wj": 1.01851, "Wk": 0.77182}

FREQS = [0.5, 1, 2, 4, 5, 6.3, 8, 10, 16, 20, 80]
TABLE_X1000 = {
    "Wb": [334.2, 385.3, 417.3, 889.1, 1025.3, 1054.6, 1025.1, 974.5, 810.3, 707.6, 171.5],
    "Wd": [852.8, 1011.0, 890.2, 511.9, 409.1, 323.1, 253.1, 201.7, 125.4, 100.2, 21.1],
    "Wk": [418.2, 482.5, 531.4, 967.2, 1038.8, 1054.4, 1036.4, 988.4, 768.7, 635.9, 132.4],
    "Wc": [843.1, 991.0, 1011.7, 1023.8, 1012.8, 974.3, 890.9, 776.2, 511.8, 408.8, 84.4],
}


@pytest.mark.parametrize("name, expected", AT_100_RAD_S.items())
def test_magnitude_at_100_rad_per_s(name, expected):
    assert weighting(name).magnitude(100 / (2 * math.pi)) == pytest.approx(expected, abs=6e-6)


@pytest.mark.parametrize("name", TABLE_X1000)
def test_magnitude_at_third_octave_nominal_frequencies(name):
    got = 1000 * weighting(name).magnitude(FREQS)
    np.testing.assert_allclose(got, TABLE_X1000[name], atol=0.051)


def test_recalled_iso2631_table_entries():
    wk, wd = weighting("Wk"), weighting("Wd")
    # ISO 2631-1 Table 3 lists integers (x 1000); the computed values must be within one unit
    np.testing.assert_allclose(1000 * wk.magnitude([1, 4, 16]), [482, 967, 768], atol=1.0)
    np.testing.assert_allclose(1000 * wd.magnitude([1, 2]), [1011, 890], atol=1.0)


def test_upward_step_not_normalised():
    """Wj tends to the step's DC gain (f5/f6)² between the band limits, and to 1 above the step."""
    wj = weighting("Wj")
    assert wj.magnitude(1.2) == pytest.approx((3.75 / 5.32) ** 2, rel=0.05)
    assert wj.magnitude(30.0) == pytest.approx(1.0, rel=0.06)


def test_response_is_complex_vectorised_and_matches_zpk():
    f = np.geomspace(0.05, 200, 50)
    for w in WEIGHTINGS.values():
        h = w.response(f)
        assert h.dtype == complex and h.shape == f.shape
        z, p, k = w.zpk()
        _, h_zpk = sps.freqs_zpk(z, p, k, worN=2 * np.pi * f)
        np.testing.assert_allclose(h_zpk, h, rtol=1e-9)


def _sine_gain(w, fs, f, duration=None):
    settle = 12.0 / min(f, 0.4) if w.name != "Wf" else 80.0
    n_cycles = max(20, int(math.ceil(4 * f)))
    t = np.arange(int(round((settle + n_cycles / f) * fs))) / fs
    y = w.apply(np.sin(2 * np.pi * f * t), fs, "sos")
    tail = y[-int(round(n_cycles / f * fs)):]
    return math.sqrt(2) * np.sqrt(np.mean(tail**2))


@pytest.mark.parametrize("fs", [200.0, 500.0, 1000.0])
@pytest.mark.parametrize("name", ["Wb", "Wc", "Wd", "Wk", "Wj"])
def test_digital_filter_sine_matches_analogue_below_fs_over_10(name, fs):
    """A sine through the digital filter has amplitude |W(f)| within 1 % up to fs/10."""
    w = weighting(name)
    for f in (0.5, 2.0, 5.0, fs / 40, fs / 10):
        assert _sine_gain(w, fs, f) == pytest.approx(float(w.magnitude(f)), rel=0.01), f


def test_digital_filter_dense_frequency_check():
    """sosfreqz of every weighting within 0.5 % of |W| where |W| > 1 % of its peak, f ≤ fs/10."""
    for fs in (100.0, 256.0, 1000.0, 4096.0):
        f = np.geomspace(0.01, fs / 10, 600)
        for w in WEIGHTINGS.values():
            _, hd = sps.sosfreqz(w.sos(fs), worN=f, fs=fs)
            ha = w.magnitude(f)
            keep = ha > 0.01 * ha.max()
            assert np.max(np.abs(np.abs(hd[keep]) / ha[keep] - 1)) < 5e-3, (w.name, fs)


def test_wf_motion_sickness_sine():
    w = weighting("Wf")
    assert _sine_gain(w, 20.0, 0.2) == pytest.approx(float(w.magnitude(0.2)), rel=0.01)


def test_fft_method_exact_for_bin_sine():
    fs, n = 200.0, 4000
    t = np.arange(n) / fs
    f = 3.0  # integer number of cycles
    y = apply_weighting(np.sin(2 * np.pi * f * t), fs, "Wk", method="fft")
    assert math.sqrt(2) * np.sqrt(np.mean(y**2)) == pytest.approx(float(weighting("Wk").magnitude(f)), rel=1e-9)


def test_weighting_errors():
    with pytest.raises(SpecError, match="Wb, Wc, Wd, We, Wf, Wj, Wk"):
        weighting("Wp")
    with pytest.raises(AnalysisError, match="fs"):
        weighting("Wk").sos(0.0)
    with pytest.raises(AnalysisError, match="method"):
        apply_weighting(np.zeros(10), 100.0, "Wk", method="iir")
    assert weighting_names() == ("Wb", "Wc", "Wd", "We", "Wf", "Wj", "Wk")
