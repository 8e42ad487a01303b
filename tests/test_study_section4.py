"""Study section4 on a coarse shell mesh: the model against closed forms, the study's data and findings."""

from __future__ import annotations

import numpy as np
import pytest

from railvib.analysis.frequency_response import frequency_response
from railvib.analysis.modes import modal_analysis
from railvib.analysis.time_response import time_response
from railvib.core.system import OutputSet
from railvib.design.isolation import two_stage_frequencies
from railvib.models.carbody_shell3d import reduced_shell, shell_rigid_properties
from railvib.spec import load_vehicle, with_values
from railvib.studies import STUDIES
from railvib.studies.section4_model import floor_output, section4_system, table2, unit_layout

COARSE = {"element_size": 1.25, "stations": 5, "n_modes": 8}
COARSE_KEYS = {"carbody3d.shell_element_size": 1.25, "carbody3d.shell_stations": 5, "carbody3d.shell_modes": 8}


@pytest.fixture(scope="module")
def spec():
    return with_values(load_vehicle("paper-3d"), COARSE_KEYS)




def test_preset_is_the_papers_case_on_the_shell_carbody(spec):
    eq = spec.unit("waste-unit")
    assert (eq.mass, eq.frame.mass, eq.frame.mount_stiffness, eq.dynamic_stiffness_ratio, spec.design_speed) == \
        (120.0, 20.0, 5e5, 1.45, 250.0)
    assert "section4" in STUDIES
    preset = load_vehicle("paper-3d")
    assert (preset.carbody3d.flexibility, preset.carbody3d.shell_reduction) == ("shell", "guyan")
    # the rigid carbody of the preset is the shell's (mass and cg do not depend on the mesh; the lumped
    # inertias change by ~3 % from the preset's 0.75 m mesh to this 1.25 m one)
    rp = shell_rigid_properties(spec)
    assert spec.carbody.mass == pytest.approx(rp["mass"], rel=1e-6)
    assert spec.carbody3d.cg_height == pytest.approx(rp["cg_height"], abs=1e-3)
    for got, want in ((spec.carbody3d.roll_inertia, rp["inertia"][0, 0]), (spec.carbody.pitch_inertia, rp["inertia"][1, 1]),
                      (spec.carbody3d.yaw_inertia, rp["inertia"][2, 2])):
        assert got == pytest.approx(want, rel=0.04)


def test_table2_reduction_is_an_upper_bound(spec):
    sh = table2(spec)
    c = sh.comparison
    assert sh.mass == pytest.approx(34846.754, rel=1e-6)
    assert np.all(c.reduced_hz >= c.original_hz * (1 - 1e-9))
    assert np.all(c.mac_diagonal[:4] > 0.9)
    # the vehicle's basis holds exactly the reduced modes
    np.testing.assert_allclose(reduced_shell(spec).frequencies_hz, c.reduced_hz[:8], rtol=1e-9)
    # the Craig-Bampton option on the same interface is closer to the original than Guyan
    cb = table2(with_values(spec, {"carbody3d.shell_reduction": "craig-bampton"})).comparison
    assert np.all(cb.reduced_hz >= cb.original_hz * (1 - 1e-9))
    assert np.all(np.abs(cb.error_percent) <= np.abs(c.error_percent) + 1e-9)


def test_vehicle_units_equal_units_attached_to_the_vehicle(spec):
    # the vehicle's own six-DOF units (models/unit_layout via vehicle3d) against the same units attached to
    # the vehicle without equipment (tests/oracles/coupling.attach): one system, the same modes
    from oracles.coupling import attach
    from railvib.core.elements import PointRef
    from railvib.models.unit_layout import units_for_vehicle
    from railvib.models.vehicle3d import vehicle3d

    # the same axle loads and no preload gravity stiffness: the attached units' 140 kg then change nothing else
    loads = spec.axle_loads()
    spec = with_values(spec, {"gravity_stiffness": False, "wheelsets.axle_load": float(np.mean(loads))})
    own = modal_analysis(section4_system(spec))
    bare = vehicle3d(spec.replace(equipment=()))
    assert bare.n < vehicle3d(spec).n
    # without equipment the interface lacks the units' nodes: give them back through shell_points
    pts = [16.0, 0.6, 16.5, 1.0, 16.5, 0.2, 15.5, 1.0, 15.5, 0.2]
    bare = vehicle3d(with_values(spec, {"carbody3d.shell_points": pts}).replace(equipment=()))
    cg_h = spec.carbody3d.cg_height
    parts = units_for_vehicle(spec, lambda x, y, h: PointRef("carbody", (x, y, h - cg_h)), unit_layout(spec),
                              spec.carbody3d.floor_height)
    system = attach(bare.system(spec.design_speed / 3.6), lambda p: bare.model.point_map(p) @ bare.t, parts.bodies,
                    parts.elements, parts.branches, parts.forces, parts.points)
    other = modal_analysis(system)
    for label in ("waste-unit bounce", "waste-unit lateral", "waste-unit pitch", "waste-unit.frame bounce"):
        assert other.frequency_hz[other.find(label)] == pytest.approx(own.frequency_hz[own.find(label)], rel=1e-9)
    np.testing.assert_allclose(np.sort(other.frequency_hz), np.sort(own.frequency_hz), rtol=1e-9, atol=1e-9)


def test_vehicle_unit_frequency_against_two_stage_series(spec):
    # with a very stiff carbody attachment scale the unit's bounce tends to the two-stage series answer
    spec60 = with_values(spec, {"equipment.waste-unit.mount_stiffness": 60e3})
    system = section4_system(spec60)
    assert system.n_internal == 6  # 4 yaw dampers, 2 lateral dampers
    assert any(d.startswith("wheelset1.") for d in system.dofs)  # the contact vehicle
    modes = modal_analysis(system)
    f_bounce = modes.frequency_hz[modes.find("waste-unit bounce")]
    series = two_stage_frequencies(120.0, 20.0, 4 * 60e3 * 1.45, 4 * 5e5 * 1.45)[0]
    assert f_bounce == pytest.approx(series, rel=0.02)  # carbody 250x heavier: its mobility shifts it little
    assert f_bounce == pytest.approx(8.0, rel=0.05)  # the paper's 8 Hz
    # modal and direct FRF agree, and the time response of a 25 Hz unbalance reaches the FRF's steady state
    floor = floor_output(spec)
    assert floor == "carbody@16,0.6,1.25"
    out = system.output_set([f"acceleration.y:{floor}", "acceleration.z:waste-unit", "force.y:waste-unit.mounts"])
    f = np.linspace(1.0, 40.0, 60)
    hm = frequency_response(system, ["force.y:waste-unit"], out, f)
    hd = frequency_response(system, ["force.y:waste-unit"], out, f, method="direct")["H"].values
    assert hm.attrs["method"] == "modal"
    assert np.max(np.abs(hm["H"].values - hd) / np.abs(hd).max(axis=-1, keepdims=True)) < 1e-8
    # start on the steady state (q, q' from the direct solve) so no slow rigid-body transient remains
    dof_out = OutputSet.stack([system.dof_output(d) for d in system.dofs])
    q = frequency_response(system, ["force.y:waste-unit"], dof_out, [25.0], method="direct")["H"].values[:, 0, 0]
    w25 = 2 * np.pi * 25.0
    x0 = np.concatenate([q.imag, (w25 * q.real)[: system.n_second]])  # q(t) = Im(Q e^{iwt})
    t = np.arange(0.0, 0.4, 2.5e-4)
    y = time_response(system, out, t, np.sin(w25 * t)[:, None], x0=x0, inputs=["force.y:waste-unit"])["y"].values
    h = frequency_response(system, ["force.y:waste-unit"], out, [25.0], method="direct")["H"].values[:, 0, 0]
    steady = (h[None, :] * np.exp(1j * w25 * t)[:, None]).imag
    err = np.abs(y - steady).max(axis=0) / np.abs(steady).max(axis=0)
    assert np.all(err < 5e-3)  # first-order-hold error of a sampled sine, (w dt)^2 ~ 1.5e-3 (3e-3 on the small
    # vertical cross-response, 2e-4 on the lateral ones)


def _texts_outside(fig, tolerance_px: float = 1.0) -> list[str]:
    """The axes of ``fig`` whose drawn extent (tick labels, axis labels, titles, texts, legends) leaves the figure."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    canvas = FigureCanvasAgg(fig)
    canvas.draw()
    renderer = canvas.get_renderer()
    w, h = canvas.get_width_height()
    out = []
    for k, ax in enumerate(fig.axes):
        e = ax.get_tightbbox(renderer)
        if e.x0 < -tolerance_px or e.y0 < -tolerance_px or e.x1 > w + tolerance_px or e.y1 > h + tolerance_px:
            out.append(f"axes {k} ({ax.get_title()!r}) spans {e.bounds} of {w} x {h} px")
    return out


def test_welch_psd_is_scipys_welch():
    import scipy.signal

    from railvib.studies.common import welch_psd

    x = np.random.default_rng(3).normal(size=(2, 4001, 2))
    for n in (1000, 999):
        f, p = welch_psd(x, 500.0, n, axis=1)
        f0, p0 = scipy.signal.welch(x, fs=500.0, nperseg=n, axis=1)
        assert np.array_equal(f, f0) and np.max(np.abs(p - p0)) < 1e-13 * p0.max()


def test_study_runs_coarse_and_findings_come_from_data(monkeypatch, capsys):
    from railvib import progress
    from railvib.studies import section4

    monkeypatch.setattr(progress, "LOG_INTERVAL_S", 0.0)  # a line per stage on the (non-terminal) stderr
    r = section4.run(**COARSE, stiffnesses=(60e3, 150e3, 500e3), time_stiffnesses=(60e3, 150e3, 500e3),
                     duration=3.0, dt=2e-3)
    ds = r.data["fig13_14_unbalance"]
    assert set(r.data) == {"fig13_14_unbalance", "fig15_16_track", "table2_carbody_modes"}
    assert ds["frequency_bounce_rigid_base"].values == pytest.approx(
        [two_stage_frequencies(120.0, 20.0, 4 * k * 1.45, 4 * 5e5 * 1.45)[0] for k in (60e3, 150e3, 500e3)], rel=2e-3)  # |lambda| of the damped modes
    # 25 Hz unbalance: the unit's lateral amplitude on soft mounts approaches U w^2 / m_unit-ish scale
    a_unit = ds["acceleration_unit_y"].values[0]
    assert 0.5 * 0.02 * (2 * np.pi * 25) ** 2 / 120 < a_unit < 3 * 0.02 * (2 * np.pi * 25) ** 2 / 120
    # static deflection of the unit mounts: weight over four static springs
    assert ds["static_deflection_stage1"].values[0] == pytest.approx(120 * 9.80665 / 4 / 60e3, rel=1e-6)
    texts = [f.claim for f in r.findings]
    assert any("8 Hz" in t for t in texts) and any("Table 2" in t for t in texts)
    assert r.findings[0].holds  # 8 Hz at 60 kN/m within 5 %
    # the cross-check with the analytic beam carbody sees the same suspension frequency at 60 kN/m
    assert ds["frequency_bounce_beam"].values[0] == pytest.approx(ds["frequency_bounce"].values[0], rel=0.02)
    assert ds.attrs["rotations"] == 1 and ds.attrs["method"] == "guyan"
    # findings follow the data: move the bounce frequency and the verdict changes
    fake = {**r.data, "fig13_14_unbalance": ds.assign(frequency_bounce=ds["frequency_bounce"] * 1.2,
                                                       frequency_bounce_rigid_base=ds["frequency_bounce_rigid_base"] * 1.2)}
    assert not section4.findings(fake)[0].holds
    ts = r.data["fig15_16_track"]
    assert ts["floor_acceleration_z"].shape == (3, 1500) and np.all(np.isfinite(ts["psd_y"].values))
    for name, build in r.figures.items():  # laid out by fixed margins: nothing may leave the figure
        assert _texts_outside(build()) == [], name
    err = capsys.readouterr().err
    for text in ("section4 0/4 steps (FE carbody, guyan and craig-bampton (Table 2)",
                 "section4 1/4 steps (k1 60 kN/m, time run)", "section4 3/4 steps (k1 500 kN/m, time run)",
                 "section4 4/4 steps,"):
        assert f"railvib: {text}" in err



def test_table2_figure_names_the_modes_on_its_axis_not_over_the_curves():
    import xarray as xr

    from railvib.plotting import section4 as figs
    from railvib.plotting.layout import texts_outside

    labels = ["carbody 1st rhombus", "carbody 1st vertical bending", "carbody 1st torsion"]
    tab = xr.Dataset({"original_hz": ("mode", [10.9, 11.0, 14.9]), "reduced_hz": ("mode", [10.95, 11.1, 15.0]),
                      "label": ("mode", labels)}, coords={"mode": [1, 2, 3]},
                     attrs={"method": "guyan", "paper_original_hz": [9.6, 11.5], "paper_substructure_hz": [9.7, 11.6]})
    fig = figs.table2(tab)
    ax = fig.axes[0]
    assert not ax.texts  # nothing written over the curves
    fig.canvas.draw()
    assert [t.get_text() for t in ax.get_xticklabels()] == ["1 1st rhombus", "2 1st vertical bending", "3 1st torsion"]
    assert texts_outside(fig) == []


def test_study_datasets_and_netcdf_need_no_dask_and_dask_arrays_still_work(tmp_path):
    # a fresh interpreter: xarray's dask probes answer "no dask" without importing it, and once dask is
    # imported a dask-backed DataArray is still chunked and computes
    import subprocess
    import sys

    code = f"""
import sys
import numpy as np
import xarray as xr
from railvib.studies.common import StudyResult
ds = xr.Dataset({{"a": ("k", np.arange(3.0))}}, coords={{"k": [1, 2, 3]}})
StudyResult("s", "t", {{"d": ds}}, ()).write({str(tmp_path / "out")!r}, figures=False)
assert "dask" not in sys.modules, "dask imported"
back = xr.open_dataset({str(tmp_path / "out" / "d.nc")!r}).load()
assert back["a"].values.tolist() == [0.0, 1.0, 2.0] and "dask" not in sys.modules
import dask.array as da
x = xr.DataArray(da.ones((4, 4), chunks=2), dims=("i", "j"))
assert x.chunks == ((2, 2), (2, 2)) and float((x + 1).sum().compute()) == 32.0
print("ok")
"""
    out = subprocess.run([sys.executable, "-c", code], check=False, capture_output=True, text=True, timeout=120)
    assert out.returncode == 0 and out.stdout.strip() == "ok", out.stderr


def test_work_aside_gives_the_callers_values_and_falls_back_to_the_caller():
    import os

    from railvib.fe.aside import Aside

    side = Aside(lambda: os.getpid(), lambda: np.arange(4.0) ** 2)
    pids = side.result(0)
    np.testing.assert_array_equal(side.result(1), [0.0, 1.0, 4.0, 9.0])
    assert (pids != os.getpid()) == side.forked  # computed in the forked process where there is one
    assert side.result(0) == pids  # asked again: the same answer, not recomputed

    parent = os.getpid()

    def fails_in_the_child():
        if os.getpid() != parent:
            raise RuntimeError("only in the child")
        return "computed by the caller"

    side = Aside(fails_in_the_child, lambda: 2)
    assert side.result(1) == 2 and side.result(0) == "computed by the caller"
    side = Aside(lambda: 1 / 0)
    with pytest.raises(ZeroDivisionError):  # an error of the work itself is the caller's error
        side.result(0)
    side.close()


def test_work_aside_in_a_daemonic_process_runs_in_it():
    # a pool or cluster worker may not fork children: the work is then done in the worker itself
    import multiprocessing as mp

    ctx = mp.get_context("fork")
    with ctx.Pool(1) as pool:
        assert pool.apply(_aside_in_worker) == (False, 42)


def _aside_in_worker():
    from railvib.fe.aside import Aside

    side = Aside(lambda: 42)
    return side.forked, side.result(0)
