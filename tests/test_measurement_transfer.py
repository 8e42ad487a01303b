"""Transfer functions: H1/H2 of a known SDOF system against its analytic FRF; coherence."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.signal as sig

from railvib.errors import AnalysisError, SpecError
from railvib.measurement import Record, transfer_function

FS = 1000.0
M, FN, ZETA = 50.0, 8.0, 0.05  # kg, Hz, damping ratio
K = M * (2 * np.pi * FN) ** 2
C = 2 * ZETA * np.sqrt(K * M)


def accelerance(f: np.ndarray) -> np.ndarray:
    """Analytic a/F of m x'' + c x' + k x = F, in (m/s^2)/N."""
    w = 2 * np.pi * f
    return -(w**2) / (K - M * w**2 + 1j * C * w)


def sdof_record(duration: float = 160.0, output_noise: float = 0.0, seed: int = 0) -> Record:
    """White-noise force through the SDOF, discretised exactly for a first-order-hold input."""
    a = np.array([[0.0, 1.0], [-K / M, -C / M]])
    b = np.array([[0.0], [1.0 / M]])
    c = np.array([[-K / M, -C / M]])  # acceleration = (F - c v - k x) / m
    d = np.array([[1.0 / M]])
    num, den = sig.ss2tf(*sig.cont2discrete((a, b, c, d), 1.0 / FS, method="foh")[:4])
    rng = np.random.default_rng(seed)
    force = rng.normal(0.0, 100.0, int(duration * FS))
    acc = sig.lfilter(num[0], den, force)
    if output_noise:
        acc = acc + rng.normal(0.0, output_noise * acc.std(), acc.size)
    return Record.from_arrays({"force": force, "acc": acc}, FS, units={"force": "N", "acc": "m/s^2"})


@pytest.fixture(scope="module")
def clean():
    return transfer_function(sdof_record(), "force", "acc", segment_duration=16.0, f_max=100.0)


def test_h1_matches_the_analytic_sdof_near_and_away_from_resonance(clean):
    assert clean["H1"].attrs["units"] == "(m/s^2)/(N)"
    for f, tol in [(2.0, 0.03), (FN, 0.03), (7.5, 0.03), (30.0, 0.03), (80.0, 0.03)]:
        h = clean["H1"].sel(frequency=f, method="nearest")
        ref = accelerance(np.array([float(h["frequency"])]))[0]
        assert abs(h.item()) == pytest.approx(abs(ref), rel=tol), f
    band = clean.sel(frequency=slice(1.0, 60.0))
    ratio = np.abs(band["H1"].values) / np.abs(accelerance(band["frequency"].values))
    assert np.max(np.abs(ratio - 1)) < 0.05
    phase_err = np.angle(band["H1"].values / accelerance(band["frequency"].values))
    assert np.max(np.abs(phase_err)) < 0.05  # rad


def test_coherence_is_one_without_noise(clean):
    band = clean.sel(frequency=slice(1.0, 100.0))
    assert band["coherence"].min().item() > 0.98  # leakage of the resonance where |H| is small
    assert np.median(band["coherence"].values) > 0.999
    np.testing.assert_allclose(np.abs(band["H2"].values), np.abs(band["H1"].values), rtol=0.025)
    np.testing.assert_allclose(band["H1"].values / band["H2"].values, band["coherence"].values, rtol=1e-9)


def test_output_noise_lowers_coherence_and_h1_stays_unbiased():
    noisy = transfer_function(
        sdof_record(output_noise=0.5, seed=2), "force", "acc", segment_duration=16.0, f_max=100.0
    )
    band = noisy.sel(frequency=slice(20.0, 100.0))  # where |H| is flat, the SNR is constant
    coh = band["coherence"].values
    assert coh.mean() < 0.9 and coh.mean() > 0.6  # 1 / (1 + 0.25) = 0.8 expected
    ratio = np.abs(band["H1"].values) / np.abs(accelerance(band["frequency"].values))
    assert np.median(ratio) == pytest.approx(1.0, rel=0.03)
    h2 = np.abs(band["H2"].values) / np.abs(accelerance(band["frequency"].values))
    assert np.median(h2) > 1.15  # H2 is biased high by output noise


def test_transfer_errors():
    rec = sdof_record(duration=5.0)
    with pytest.raises(SpecError, match="not found"):
        transfer_function(rec, "force", "velocity", segment_duration=1.0)
    with pytest.raises(AnalysisError, match="two different channels"):
        transfer_function(rec, "acc", "acc", segment_duration=1.0)
    with pytest.raises(AnalysisError, match="f_max=900 Hz"):
        transfer_function(rec, "force", "acc", segment_duration=1.0, f_max=900.0)
