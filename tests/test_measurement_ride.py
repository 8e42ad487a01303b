"""Ride indices from measured records: sines against the closed forms of the comfort package."""

import numpy as np
import pytest

from railvib.comfort import sperling_sine, weighting
from railvib.errors import AnalysisError, SpecError
from railvib.measurement import Tone, synthetic_record
from railvib.measurement.ride import ride_indices


def test_vertical_sine_indices():
    a, f = 0.4, 4.0
    rec = synthetic_record({"carbody@12.5": [Tone(f, a)]}, duration=60.0, sample_rate=500.0)
    r = ride_indices(rec, {"carbody@12.5": "z"})
    ch = r.channels["carbody@12.5"]
    rms = a / np.sqrt(2)
    assert ch["rms"] == pytest.approx(rms, rel=1e-3)
    assert ch["iso2631"]["a_w"] == pytest.approx(rms * weighting("Wk").magnitude(np.array([f]))[0], rel=0.01)
    assert ch["en12299"]["C_C_max"] == pytest.approx(rms * weighting("Wb").magnitude(np.array([f]))[0], rel=0.01)
    # GB/T 5599 sums cubed line amplitudes: a Hann-windowed sine on a line gives lines a, a/2, a/2,
    # so the record reads (1 + 2/8)^0.1 above the single-sine formula
    assert ch["sperling"]["Wz"] == pytest.approx(sperling_sine(a, f).value * 1.25**0.1, rel=0.002)
    # vertical only: the EN 12299 lower bound 6 a_ZP95 and what is missing
    assert r.en12299["N_MV_lower_bound"] == pytest.approx(6 * ch["en12299"]["C_C_max"], rel=0.01)
    assert "N_MV" in r.en12299["missing"]


def test_three_directions_give_n_mv():
    rec = synthetic_record({"ax": [Tone(1.0, 0.2)], "ay": [Tone(1.5, 0.3)], "az": [Tone(5.0, 0.5)]},
                           duration=60.0, sample_rate=400.0)
    r = ride_indices(rec, {"ax": "x", "ay": "y", "az": "z"})
    parts = [r.channels[c]["en12299"]["C_C_max"] for c in ("ax", "ay", "az")]
    assert r.en12299["N_MV"] == pytest.approx(6 * np.sqrt(np.sum(np.square(parts))), rel=0.01)
    assert "sperling" not in r.channels["ax"] and "sperling" in r.channels["ay"]
    assert r.channels["ax"]["iso2631"]["weighting"] == "Wd"


def test_bad_input():
    rec = synthetic_record({"az": [Tone(5.0, 0.5)]}, duration=4.0, sample_rate=400.0)
    with pytest.raises(SpecError, match="az"):
        ride_indices(rec, {"nope": "z"})
    with pytest.raises(AnalysisError, match="directions"):
        ride_indices(rec, {"az": "up"})
    with pytest.raises(AnalysisError, match="5 s"):
        ride_indices(rec, {"az": "z"})
