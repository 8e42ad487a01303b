"""Results saved by suffix (``railvib.io.results``): round trips, CSV layout, errors, whole-or-nothing."""

from __future__ import annotations

import csv
import io

import numpy as np
import pytest
import xarray as xr

from railvib.errors import OutputError, RailvibError
from railvib.io import results
from railvib.io.results import FORMATS, load_result, save_result


@pytest.fixture
def frf() -> xr.Dataset:
    """An FRF-shaped result: complex H over (output, input, frequency), a unit per (output, input), a NaN."""
    f = np.array([0.5, 2.0, 10.0, 40.0])
    rng = np.random.default_rng(1)
    h = rng.normal(size=(2, 1, 4)) + 1j * rng.normal(size=(2, 1, 4))
    h[1, 0, 2] = np.nan
    return xr.Dataset(
        {"H": (("output", "input", "frequency"), h, {"units": "output unit per input unit"}),
         "coherence": (("output", "frequency"), rng.uniform(size=(2, 4)), {"units": "1"})},
        coords={"output": ["acceleration:carbody@18", "force:transformer.mounts"], "input": ["force:transformer"],
                "frequency": ("frequency", f, {"units": "Hz"}),
                "unit": (("output", "input"), [["m/s^2/N"], ["N/N"]])},
        attrs={"analysis": "frequency response", "method": "modal", "n_modes": 16},
    )


@pytest.mark.parametrize("suffix", FORMATS)
def test_round_trip_of_each_format(frf, tmp_path, suffix):
    if suffix == ".zarr":
        pytest.importorskip("zarr")
    path = save_result(frf, tmp_path / f"frf{suffix}")
    back = load_result(path)
    xr.testing.assert_allclose(back, frf, rtol=1e-12)  # values, coordinates (order kept), complex joined
    assert back["frequency"].attrs["units"] == "Hz"
    assert str(back.attrs["method"]) == "modal"
    assert np.isnan(back["H"].values[1, 0, 2])


def test_csv_is_one_tidy_table_with_units_in_the_header(frf, tmp_path):
    path = save_result(frf, tmp_path / "frf.csv")
    lines = path.read_text().splitlines()
    comments = [line for line in lines if line.startswith("#")]
    assert comments[0] == "# dims = output,input,frequency" and "# analysis = frequency response" in comments
    rows = list(csv.reader(io.StringIO("\n".join(line for line in lines if not line.startswith("#")))))
    header, body = rows[0], rows[1:]
    assert header == ["output", "input", "frequency [Hz]", "unit", "H_magnitude [output unit per input unit]",
                      "H_phase [deg]", "coherence [1]"]
    assert len(body) == 2 * 1 * 4  # one row per (output, input, frequency), the last dimension fastest
    assert [r[2] for r in body[:4]] == ["0.5", "2.0", "10.0", "40.0"]
    assert body[5][:4] == ["force:transformer.mounts", "force:transformer", "2.0", "N/N"]
    h = frf["H"].values[0, 0, 1]
    assert float(body[1][4]) == pytest.approx(abs(h), rel=1e-15)
    assert float(body[1][5]) == pytest.approx(np.degrees(np.angle(h)), rel=1e-14)
    assert body[6][4] == "" and body[6][5] == ""  # NaN is an empty cell


def test_csv_reads_with_pandas(frf, tmp_path):
    pd = pytest.importorskip("pandas")
    table = pd.read_csv(save_result(frf, tmp_path / "frf.csv"), comment="#")
    assert table.shape == (8, 7) and table["frequency [Hz]"].tolist()[:4] == [0.5, 2.0, 10.0, 40.0]


def test_real_and_scalar_results(tmp_path):
    ds = xr.Dataset({"y": (("time", "output"), np.arange(6.0).reshape(3, 2), {"units": "m/s^2"})},
                    coords={"time": ("time", [0.0, 0.1, 0.2], {"units": "s"}), "output": ["a", "b"]})
    text = (save_result(ds, tmp_path / "sim.csv")).read_text()
    assert "time [s],output,y [m/s^2]\n0.0,a,0.0\n0.0,b,1.0\n0.1,a,2.0" in text
    scalar = xr.Dataset({"a_w": ((), 0.31, {"units": "m/s^2"})})
    assert "a_w [m/s^2]\n0.31\n" in save_result(scalar, tmp_path / "s.csv").read_text()
    for suffix in (".csv", ".json"):
        xr.testing.assert_allclose(load_result(save_result(scalar, tmp_path / f"s{suffix}")), scalar)


def test_several_tables_cannot_be_one_csv(tmp_path):
    ds = xr.Dataset({"frequency_hz": ("mode", [1.0, 2.0]), "shape": (("mode", "dof"), np.eye(2))})
    with pytest.raises(OutputError, match=r"'shape' spans \('mode', 'dof'\).*expected .nc, .zarr or .json"):
        save_result(ds, tmp_path / "modes.csv")
    assert not list(tmp_path.iterdir())
    save_result(ds, tmp_path / "modes.json")  # the other formats hold it


@pytest.mark.parametrize("name", ["frf.h5", "frf.txt", "frf"])
def test_bad_suffix_names_the_choices(frf, tmp_path, name):
    with pytest.raises(RailvibError) as err:
        save_result(frf, tmp_path / name)
    message = str(err.value)
    assert "\n" not in message and all(s in message for s in FORMATS)
    assert not list(tmp_path.iterdir())


def test_missing_zarr_names_the_extra(frf, tmp_path, monkeypatch):
    import builtins

    real_import = builtins.__import__

    def no_zarr(name, *args, **kwargs):
        if name == "zarr" or name.startswith("zarr."):
            raise ImportError("No module named 'zarr'")
        return real_import(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", no_zarr)
    with pytest.raises(OutputError, match=r"pip install 'railvib\[dask\]'"):
        save_result(frf, tmp_path / "frf.zarr")
    assert not list(tmp_path.iterdir())


@pytest.mark.parametrize("suffix", [".csv", ".json"])
def test_a_failing_writer_leaves_no_file_and_the_old_one_intact(frf, tmp_path, monkeypatch, suffix):
    target = tmp_path / f"frf{suffix}"
    save_result(frf, target)
    before = target.read_bytes()

    def broken(ds):
        raise RuntimeError("disk full half-way")

    monkeypatch.setattr(results, "to_csv" if suffix == ".csv" else "to_json_dict", broken)
    with pytest.raises(RuntimeError):
        save_result(frf.isel(frequency=slice(0, 2)), target)
    assert target.read_bytes() == before
    assert [p.name for p in tmp_path.iterdir()] == [target.name]  # no temporary file left
    with pytest.raises(RuntimeError):
        save_result(frf, tmp_path / f"new{suffix}")
    assert not (tmp_path / f"new{suffix}").exists()


def test_a_failing_zarr_write_keeps_the_old_store(frf, tmp_path, monkeypatch):
    pytest.importorskip("zarr")
    target = save_result(frf, tmp_path / "frf.zarr")

    def broken(ds):
        raise RuntimeError("interrupted")

    monkeypatch.setattr(results, "encode", broken)
    with pytest.raises(RuntimeError):
        save_result(frf.isel(frequency=slice(0, 2)), target)
    assert load_result(target).sizes["frequency"] == 4
    assert [p.name for p in tmp_path.iterdir()] == ["frf.zarr"]
    (tmp_path / "notes.zarr").mkdir()
    (tmp_path / "notes.zarr" / "mine.txt").write_text("x")
    with pytest.raises(OutputError, match="not a Zarr store"):
        save_result(frf, tmp_path / "notes.zarr")  # a folder railvib did not write is never replaced
    assert (tmp_path / "notes.zarr" / "mine.txt").read_text() == "x"


def test_netcdf_is_classic_where_it_fits_and_reads_back_whole(tmp_path):
    ds = xr.Dataset({"f": ("mode", [1.5, np.nan], {"units": "Hz"}), "flag": ("mode", np.array([True, False])),
                     "label": ("mode", ["carbody bending 1", "zeta ± 1 Hz"]), "h": ("mode", [1 + 2j, -0.5j])},
                    coords={"mode": ("mode", np.array([1, 2], dtype=np.int64))},
                    attrs={"n": 16, "band_hz": [0.5, 40.0], "note": "Wb-weighted, ±", "empty": ""})
    path = save_result(ds, tmp_path / "m.nc")
    assert path.read_bytes()[:3] == b"CDF"  # NetCDF3: int64 within the int32 range is noted and restored
    back = load_result(path)
    xr.testing.assert_identical(back, ds)
    assert back["mode"].dtype == np.int64 and back["flag"].dtype == bool and "int64_variables" not in back.attrs
    path = save_result(ds.assign_attrs(names=["a", "b"]), tmp_path / "a.nc")  # text lists: NetCDF4
    assert path.read_bytes()[:4] == b"\x89HDF"
    assert list(load_result(path).attrs["names"]) == ["a", "b"]
    for named in (ds.assign_attrs(mode="bogies yaw"), ds.assign(f=ds["f"].assign_attrs(shape="log"))):
        path = save_result(named, tmp_path / "n.nc")  # names scipy's writer keeps for itself: NetCDF4
        assert path.read_bytes()[:4] == b"\x89HDF"
        xr.testing.assert_identical(load_result(path), named)
    wide = ds.assign(count=("mode", np.array([2**40, 1])))
    path = save_result(wide, tmp_path / "w.nc")
    assert path.read_bytes()[:4] == b"\x89HDF"
    xr.testing.assert_identical(load_result(path), wide)
    assert load_result(path)["count"].values[0] == 2**40


def test_netcdf_writer_leaves_distributed_unimported(tmp_path):
    # xarray's writer asks dask for its scheduler, which imports distributed (0.5 s) unless held off
    import subprocess
    import sys

    code = ("import sys, dask, xarray as xr; from railvib.io.results import save_result; "
            f"save_result(xr.Dataset({{'a': ('x', [1.0, 2.0])}}), {str(tmp_path / 'a.nc')!r}); "
            "print('distributed' in sys.modules, sys.modules.get('distributed', 0))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.split()
    assert out == ["False", "0"]
