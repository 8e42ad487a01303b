"""Records: CSV/UFF58/NetCDF round trips, unit conversion, and the errors and warnings on bad input."""

from __future__ import annotations

import pickle
import warnings

import numpy as np
import pytest

from railvib.errors import AnalysisError, SpecError
from railvib.measurement import Record, read_record, synthetic_record, write_record_csv
from railvib.measurement.synth import Tone
from railvib.measurement.units import STANDARD_GRAVITY, to_si


@pytest.fixture
def record() -> Record:
    return synthetic_record(
        {"equipment_z": [Tone(10.0, 0.8), Tone(20.0, 0.3)], "carbody_z": [Tone(10.0, 0.05)]},
        duration=2.0,
        sample_rate=1000.0,
        noise=0.01,
        seed=1,
    )


def _write(path, text: str):
    path.write_text(text, encoding="utf-8")
    return path


def test_record_basics(record):
    assert record.channels == ("equipment_z", "carbody_z")
    assert record.sample_rate == 1000.0 and record.n_samples == 2000 and record.duration == 2.0
    assert record.unit("carbody_z") == "m/s^2"
    assert record.data["time"].attrs["units"] == "s"
    assert record.select(["carbody_z"]).channels == ("carbody_z",)
    assert record.window(0.5, 1.0).n_samples == 500


def test_csv_round_trip(record, tmp_path):
    path = write_record_csv(record, tmp_path / "rec.csv")
    assert not list(tmp_path.glob(".*tmp"))  # the temporary file was moved onto the target
    back = read_record(path)
    assert back.channels == record.channels
    assert back.sample_rate == record.sample_rate
    assert back.unit("equipment_z") == "m/s^2"
    for c in record.channels:
        np.testing.assert_allclose(back.values(c), record.values(c), rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(back.time, record.time, atol=1e-12)


def test_csv_units_in_brackets_converted_to_si(tmp_path):
    t = np.arange(200) / 500.0
    a = 0.1 * np.sin(2 * np.pi * 12 * t)
    rows = "\n".join(f"{ti:.6f},{ai:.9f},{1000 * ai:.9f},{ai:.9f}" for ti, ai in zip(t, a))
    path = _write(
        tmp_path / "g.csv", "# cooling unit test\ntime [s],eq [g],cb [mm/s^2],raw [m/s²]\n" + rows + "\n"
    )
    rec = read_record(path)
    assert rec.sample_rate == 500.0
    np.testing.assert_allclose(rec.values("eq"), a * STANDARD_GRAVITY, atol=1e-8)
    np.testing.assert_allclose(rec.values("cb"), a, atol=1e-11)
    assert {rec.unit(c) for c in rec.channels} == {"m/s^2"}
    notes = rec.data.attrs["conversions"]
    assert "eq: g -> m/s^2" in notes and "cb: mm/s^2 -> m/s^2" in notes


def test_csv_second_header_row_units_and_semicolons(tmp_path):
    rows = "\n".join(f"{i * 2.0};{np.sin(i):.6f}" for i in range(100))  # time in ms
    path = _write(tmp_path / "ms.csv", "Time;acc\nms;g\n" + rows + "\n")
    rec = read_record(path)
    assert rec.sample_rate == 500.0
    assert rec.unit("acc") == "m/s^2"
    assert rec.values("acc")[1] == pytest.approx(np.sin(1) * STANDARD_GRAVITY, rel=1e-5)


def test_csv_without_time_column_needs_sample_rate(tmp_path):
    rows = "\n".join(f"{np.sin(i):.6f},{np.cos(i):.6f}" for i in range(50))
    path = _write(tmp_path / "nt.csv", "a [m/s^2],b [m/s^2]\n" + rows + "\n")
    rec = read_record(path, sample_rate=200.0)
    assert rec.sample_rate == 200.0 and rec.n_samples == 50
    with pytest.raises(SpecError, match="sample_rate=None"):
        read_record(path)


def test_to_si_table():
    assert to_si("g")[:2] == (STANDARD_GRAVITY, "m/s^2")
    assert to_si("m s^-2")[:2] == (1.0, "m/s^2")
    assert to_si("mm/s")[:2] == (1e-3, "m/s")
    assert to_si("furlong")[2] is False


def test_netcdf_round_trip(record, tmp_path):
    path = record.to_netcdf(tmp_path / "rec.nc")
    back = read_record(path)
    assert back.channels == record.channels and back.sample_rate == record.sample_rate
    np.testing.assert_array_equal(back.values("equipment_z"), record.values("equipment_z"))


def test_uff58_written_by_pyuff_is_read(tmp_path):
    pyuff = pytest.importorskip("pyuff")
    fs, n = 1024.0, 2048
    t = np.arange(n) / fs
    x = 0.5 * np.sin(2 * np.pi * 16 * t)
    path = tmp_path / "acc.uff"
    uff = pyuff.UFF(str(path))
    uff.write_sets(
        [
            pyuff.prepare_58(
                func_type=1,
                id1=name,
                rsp_node=i + 1,
                rsp_dir=3,
                ref_node=0,
                ref_dir=0,
                data=scale * x,
                x=t,
                abscissa_spacing=1,
                abscissa_spec_data_type=17,
                ordinate_spec_data_type=12,
                orddenom_spec_data_type=0,
                z_axis_spec_data_type=0,
                abscissa_axis_units_lab="s",
                ordinate_axis_units_lab=unit,
            )
            for i, (name, unit, scale) in enumerate(
                [("eq_z", "m/s^2", 1.0), ("cb_z", "g", 1 / STANDARD_GRAVITY)]
            )
        ],
        mode="add",
    )
    rec = read_record(path)
    assert rec.channels == ("eq_z", "cb_z")
    assert rec.sample_rate == 1024.0  # snapped from the 6-digit time step
    np.testing.assert_allclose(rec.values("eq_z"), x, atol=1e-9)
    np.testing.assert_allclose(rec.values("cb_z"), x, atol=1e-9)  # g converted back to m/s^2
    assert "cb_z: g -> m/s^2" in rec.data.attrs["conversions"]


def test_uff58_round_trip(record, tmp_path):
    pytest.importorskip("pyuff")
    from railvib.measurement.uff_format import write_uff58

    back = read_record(write_uff58(record, tmp_path / "rec.unv"))
    assert back.channels == record.channels and back.sample_rate == record.sample_rate
    np.testing.assert_allclose(back.values("carbody_z"), record.values("carbody_z"), rtol=1e-9, atol=1e-12)


# -- bad input ---------------------------------------------------------------------------------------
def test_no_numeric_data(tmp_path):
    path = _write(tmp_path / "empty.csv", "time,a\nnot,numbers\n")
    with pytest.raises(SpecError, match="no numeric data"):
        read_record(path)


def test_non_numeric_value_inside_data(tmp_path):
    path = _write(tmp_path / "bad.csv", "time,a\n0,1\n0.001,oops\n0.002,3\n")
    with pytest.raises(SpecError, match="oops"):
        read_record(path)


def test_uneven_time_steps_report_worst_gap(tmp_path):
    t = np.arange(100) / 100.0
    t[40:] += 0.03  # three samples missing after t = 0.39 s
    rows = "\n".join(f"{ti:.4f},{np.sin(ti):.5f}" for ti in t)
    path = _write(tmp_path / "gap.csv", "time,a\n" + rows + "\n")
    with pytest.raises(SpecError) as err:
        read_record(path)
    msg = str(err.value)
    assert "uneven steps" in msg and "0.04 s after t=0.39 s" in msg and "line 42" in msg
    assert "\n" not in msg


def test_unknown_channel_lists_the_known_ones(record, tmp_path):
    path = write_record_csv(record, tmp_path / "rec.csv")
    with pytest.raises(SpecError) as err:
        read_record(path, channels=["equipment_z", "bogie_z"])
    assert "['bogie_z']" in str(err.value) and "carbody_z" in str(err.value)
    with pytest.raises(SpecError):
        record["axlebox"]


def test_band_above_nyquist(record):
    with pytest.raises(AnalysisError, match="f_max=600 Hz.*sample_rate=1000 Hz.*500 Hz"):
        record.require_band(600.0)
    record.require_band(500.0)


def test_unknown_suffix_and_sample_rate_mismatch(record, tmp_path):
    with pytest.raises(SpecError, match="suffix"):
        read_record(tmp_path / "rec.xlsx")
    path = write_record_csv(record, tmp_path / "rec.csv")
    with pytest.raises(SpecError, match="sample_rate=2000 Hz"):
        read_record(path, sample_rate=2000.0)


def test_clipped_and_constant_channels_warn(tmp_path):
    t = np.arange(1000) / 1000.0
    clipped = np.clip(2 * np.sin(2 * np.pi * 5 * t), -1.5, 1.5)
    rows = "\n".join(f"{ti:.3f},{c:.6f},1.25,{np.sin(2 * np.pi * 10 * ti):.6f}" for ti, c in zip(t, clipped))
    path = _write(tmp_path / "clip.csv", "time,clipped,flat,ok\n" + rows + "\n")
    with pytest.warns(UserWarning) as caught:
        rec = read_record(path)
    messages = [str(w.message) for w in caught]
    assert any("'clipped' looks clipped" in m and "1.5" in m for m in messages)
    assert any("'flat' is constant" in m for m in messages)
    assert not any("'ok'" in m for m in messages)  # a sine touching its peak is not clipping
    assert rec.channels == ("clipped", "flat", "ok")


def test_clean_record_does_not_warn(record, tmp_path):
    path = write_record_csv(record, tmp_path / "rec.csv")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        read_record(path)


def test_errors_pickle():
    err = SpecError("record: channels=['x'] not found; expected one of ['a']")
    assert str(pickle.loads(pickle.dumps(err))) == str(err)
