"""Ride indices against speed, along the carbody, with and without flexible modes; the report section."""

import numpy as np
import pytest

from railvib.errors import AnalysisError
from railvib.ride.sweeps import (
    along_carbody,
    flexibility_variants,
    parse_speeds,
    ride_against_speed,
    with_and_without_flexible_modes,
)
from railvib.ride.vehicle import ride

POS = ["carbody@12.5", "carbody@3.75"]


def test_parse_speeds():
    np.testing.assert_allclose(parse_speeds("100:350:50"), [100, 150, 200, 250, 300, 350])
    np.testing.assert_allclose(parse_speeds("120,300"), [120, 300])
    for bad in ("100:50:10", "a:b:c", "100:200", "0,100", "100:200:0"):
        with pytest.raises(AnalysisError, match="speeds"):
            parse_speeds(bad)


def test_shared_grid_sweep_equals_single_runs(emu):
    ds = ride_against_speed(emu, "german-low", [160.0, 300.0], POS)
    assert ds["rms_wb"].dims == ("speed", "position")
    for s in (160.0, 300.0):
        single = ride(emu, "german-low", s, POS)
        for p in POS:
            assert float(ds["rms_wb"].sel(speed=s, position=p)) == pytest.approx(single.indices[p].rms_wb, rel=1e-4)
            assert float(ds["sperling"].sel(speed=s, position=p)) == pytest.approx(single.indices[p].sperling,
                                                                                  rel=1e-5)
        assert float(ds["band_hi_hz"].sel(speed=s)) == pytest.approx(s / 3.6)
    # faster is rougher on this track
    assert np.all(ds["sperling"].sel(speed=300.0).values > ds["sperling"].sel(speed=160.0).values)


def test_flexible_modes_matter_at_the_carbody_centre(emu):
    variants = flexibility_variants(emu)
    assert list(variants) == ["flexible", "rigid"] and variants["rigid"].carbody.flexible_modes == 0
    assert list(flexibility_variants(variants["rigid"])) == ["rigid"]
    ds = with_and_without_flexible_modes(along_carbody, emu, "german-low", 300.0, [2.5, 12.5, 22.5])
    assert ds["rms_wb"].dims == ("carbody", "x")
    assert ds["flexible_modes"].values.tolist() == [emu.carbody.flexible_modes, 0]
    centre = ds["rms_wb"].sel(x=12.5)
    # the first bending mode (≈ 9.8 Hz, where Wb is near its peak) shows at the centre, hardly over the bogies
    assert float(centre.sel(carbody="flexible")) > 1.2 * float(centre.sel(carbody="rigid"))
    end = ds["rms_wb"].sel(x=2.5)
    assert float(end.sel(carbody="flexible")) == pytest.approx(float(end.sel(carbody="rigid")), rel=0.15)


def test_time_route_sweep(emu):
    ds = ride_against_speed(emu, "german-low", [200.0], POS[:1], method="time", seed=2, duration=10.0)
    ref = ride(emu, "german-low", 200.0, POS[:1])
    assert float(ds["rms_wb"].values[0, 0]) == pytest.approx(ref.indices[POS[0]].rms_wb, rel=0.02)


def test_report_section(emu):
    from railvib.report.ride import section

    s = section(emu)
    assert s.key == "ride"
    assert set(s.figures) == {"ride_along_carbody", "ride_against_speed", "ride_psd"}
    assert s.datasets["ride_against_speed"]["carbody"].values.tolist() == ["flexible", "rigid"]
    assert 300.0 in s.datasets["ride_against_speed"]["speed"].values
    text = " ".join(s.paragraphs)
    assert "Sperling" in text and "N<sub>MV</sub>" in text and "x and y" in text
    assert "Equipment suspension" in text and "1 (as designed)" in text
    fig = s.figures["ride_along_carbody"]()
    assert len(fig.axes) == 3
