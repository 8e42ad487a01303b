"""The design explorer without a browser: its design state, controls, computations, worker and page logic."""

from __future__ import annotations

import threading
import time
import tomllib

import numpy as np
import pytest

import railvib as rv
from railvib.app.compute import FRF_FREQ, RUNNING_FREQ, checks, responses
from railvib.app.controls import unit_controls
from railvib.app.design import load_design
from railvib.app.outputs import OUT_FOLDER, write_design
from railvib.app.worker import Latest
from railvib.errors import SpecError
from railvib.spec.files import parse_vehicle
from railvib.spec.vehicle import EquipmentSpec

K = "equipment.transformer.mount_stiffness"


@pytest.fixture
def design(tmp_path):
    return load_design("emu-trailer", tmp_path)


def _bounce_hz(spec, unit="transformer") -> float:
    m = rv.modes(rv.system(spec))
    return float(m.frequency_hz[m.find(f"{unit} bounce")])


# ---- design state --------------------------------------------------------------------------------------
def test_bad_value_keeps_the_last_good_design_with_the_cli_message(design):
    design.set(K, 2.0e6)
    good, changes = design.spec, dict(design.changes)
    with pytest.raises(SpecError) as err:
        rv.with_values(rv.load_vehicle("emu-trailer"), {"equipment.transformer.mass": -500.0})
    expected = err.value.message
    with pytest.raises(SpecError) as got:
        design.set("equipment.transformer.mass", -500.0)
    assert got.value.message == expected and "must be > 0" in expected
    assert design.spec is good and design.changes == changes
    for path, value, words in [("equipment.transformer.mass", "heavy", "expected a finite number"),
                               ("equipment.transformer.mas", 1.0, "mass"), ("name", 1.0, "not a number")]:
        with pytest.raises(SpecError, match=words):
            design.set(path, value)
    assert design.spec is good


def test_undo_and_keys_set_back_to_the_file(design):
    design.set(K, 2.0e6)
    design.set("equipment[0].mass", 5000.0)  # by index: the same key as by name
    assert design.changes == {K: 2.0e6, "equipment.transformer.mass": 5000.0}
    design.set("equipment.transformer.mass", 4000.0)  # the file's value: no longer a change
    assert design.changes == {K: 2.0e6}
    assert design.undo() and design.changes == {K: 2.0e6, "equipment.transformer.mass": 5000.0}
    assert design.undo() and design.undo() and design.changes == {} and design.spec == design.original
    assert not design.undo()
    design.set(K, 2.0e6)
    design.set(K, 2.0e6)  # the value it has: no second step to undo
    assert design.undo() and design.changes == {} and not design.can_undo


def test_toml_export_differs_from_the_file_in_the_changed_keys_only(design, tmp_path):
    design.set(K, 2.5e6)
    design.set("carbody.bending_stiffness", 3.9e9)
    design.set("equipment.cooling-unit.frame.mass", 25.0)
    text = design.toml_text()
    assert parse_vehicle(text) == design.spec

    def flat(d, prefix=""):
        """key path -> value of a TOML mapping (tables and arrays of tables walked)."""
        items = d.items() if isinstance(d, dict) else enumerate(d)
        out = {}
        for k, v in items:
            key = f"{prefix}.{k}" if prefix else str(k)
            nested = isinstance(v, dict) or (isinstance(v, list) and v and isinstance(v[0], dict))
            out.update(flat(v, key) if nested else {key: v})
        return out

    a, b = flat(design.raw), flat(tomllib.loads(text))
    differ = {k for k in a.keys() | b.keys() if a.get(k) != b.get(k)}
    assert differ == {"equipment.0.mount_stiffness", "carbody.bending_stiffness", "equipment.1.frame.mass"}
    first = write_design(design, tmp_path)
    second = write_design(design, tmp_path)
    assert first.parent == second.parent == tmp_path / OUT_FOLDER and first != second
    assert first.read_text() == text


def test_reads_only_presets_and_files_under_its_folder(tmp_path):
    inner = tmp_path / "work"
    inner.mkdir()
    import tomli_w

    from railvib.spec.schema import to_mapping

    text = rv.load_vehicle("emu-trailer")
    src = tmp_path / "outside.toml"
    src.write_text(tomli_w.dumps(to_mapping(text)))
    with pytest.raises(SpecError, match="reads only presets and files under"):
        load_design(str(src), inner)
    with pytest.raises(SpecError, match="reads only presets and files under"):
        load_design("../outside.toml", inner)
    (inner / "car.toml").write_text(src.read_text())
    assert load_design("car.toml", inner).spec == text
    data = to_mapping(text)
    data["carbody"]["modes"] = f"file:{tmp_path / 'modes.npz'}"
    (inner / "fe.toml").write_text(tomli_w.dumps(data))
    with pytest.raises(SpecError, match="names .*modes.npz"):
        load_design("fe.toml", inner)


# ---- controls ------------------------------------------------------------------------------------------
def test_controls_cover_units_and_frames_within_valid_ranges():
    spec = rv.load_vehicle("emu-trailer")
    cool = unit_controls(spec, spec.unit("cooling-unit"))
    paths = [c.path for c in cool]
    assert "equipment.cooling-unit.frame.mount_stiffness" in paths and "equipment.cooling-unit.position" in paths
    for c in cool:
        value = rv.spec.get_value(spec, c.path)
        assert c.start <= value <= c.end
        assert c.log == c.path.endswith("mount_stiffness")
        for end in (c.start, c.end):
            if end > 0 or not c.path.endswith("mass"):
                rv.with_values(spec, {c.path: end})  # both ends are valid designs


# ---- computations --------------------------------------------------------------------------------------
def test_vertical_responses_are_the_reports_definitions():
    from railvib.analysis.vehicle_response import transmissibility, unbalance_response, vehicle_frf

    spec = rv.load_vehicle("emu-trailer")
    r = responses(spec, "cooling-unit")
    tr = transmissibility(spec, "cooling-unit", FRF_FREQ)
    np.testing.assert_allclose(r.transmissibility["acceleration (mounts / unit)"], tr["acceleration"].values,
                               rtol=1e-9)
    np.testing.assert_allclose(r.transmissibility["force (mounts / applied)"], tr["force"].values, rtol=1e-9)
    frf = vehicle_frf(spec, ["force:cooling-unit"], ["acceleration:carbody@18"], FRF_FREQ)
    np.testing.assert_allclose(r.frf["floor above the unit"], frf["H"].values[0, 0], rtol=1e-9)
    unb = unbalance_response(spec, "cooling-unit", 0.005, RUNNING_FREQ, ["acceleration:carbody@12.5"])
    np.testing.assert_allclose(r.unbalance["carbody centre"], unb["amplitude"].values[0], rtol=1e-9)
    assert r.unbalance_kgm == 0.005 and r.running_orders == (25.0, 50.0, 75.0, 100.0)
    assert [lab for lab, _ in r.carbody_modes][:2] == ["carbody bending 1", "carbody bending 2"]


def test_the_force_transmissibility_peaks_at_the_units_bounce_and_follows_the_stiffness():
    spec = rv.load_vehicle("emu-trailer")
    step = FRF_FREQ[1] / FRF_FREQ[0] - 1
    peaks = []
    for k in (4.0e6, 1.2e6):
        s = rv.with_values(spec, {K: k})
        t = np.abs(responses(s, "transformer").transmissibility["force (mounts / applied)"])
        peaks.append(FRF_FREQ[np.argmax(t)])
        assert abs(peaks[-1] / _bounce_hz(s) - 1) < step + 0.01
    assert peaks[1] < 0.7 * peaks[0]


def test_checks_are_the_reports_warnings_and_follow_the_design():
    from railvib.models.unit_layout import unit_on_rigid_base
    from railvib.report.vehicle import all_modes, reference_bending, static_section, unit_warnings

    spec = rv.load_vehicle("emu-trailer")
    for k in (4.0e6, 1.5e6, 1.0e6):  # softer: the transformer's mounts pass 10 mm; the cache must follow
        s = rv.with_values(spec, {K: k, "equipment.cooling-unit.frame.mount_stiffness": 0.6e6})
        modes = rv.modes(rv.system(s))
        c = checks(s, modes, "german-low", 300.0, "transformer")
        expected = [w for eq in s.equipment  # the report's rules (report.vehicle.unit_section)
                    for w in unit_warnings(eq, reference_bending(s, eq.name), all_modes(modes),
                                           frequencies=unit_on_rigid_base(s, eq.name, "vertical"))]
        assert list(c.warnings) == expected + list(static_section(s).warnings)
        mount = {m.element: m for m in c.mounts}["transformer.mount1"]
        assert mount.deflection == pytest.approx(4000 * 9.80665 / (2 * k), rel=0.05)
        assert mount.ok == (mount.deflection <= 0.01)
        assert any("transformer.mount1: static deflection" in w for w in c.warnings) == (not mount.ok)
    positions = {row[0] for row in c.ride}
    assert positions == {"carbody centre"} and all(np.isfinite(row[2]) for row in c.ride)
    from railvib.ride import ride as ride_of

    ride = ride_of(s, "german-low", 300.0, ["carbody@12.5"], points_per_decade=200).indices["carbody@12.5"]
    assert {r[1]: r[2] for r in c.ride}["Sperling"] == pytest.approx(ride.sperling)


def test_three_d_vehicle_gives_vertical_and_lateral_floor_responses():
    from railvib.analysis.frequency_response import frequency_response

    base = rv.load_vehicle("crh380a")
    box = EquipmentSpec(name="box", mass=800.0, pitch_inertia=200.0, position=9.0, mount_spacing=1.2,
                        mount_stiffness=1.0e6, mount_damping=3.0e3)
    spec = base.replace(equipment=(box,))
    r = responses(spec, "box")
    assert {"floor above z / Fz", "floor above y / Fy"} <= set(r.frf)
    sys_ = rv.system(spec)
    h = frequency_response(sys_, ["force.y:box"], sys_.output_set(["acceleration.y:carbody@9,0,1.25"]), FRF_FREQ)
    np.testing.assert_allclose(r.frf["floor above y / Fy"], h["H"].values[0, 0], rtol=1e-8)
    lat = FRF_FREQ[np.argmax(np.abs(r.transmissibility["force y (mounts / applied)"]))]
    m = r.modes
    assert abs(lat / m.frequency_hz[m.find("box lateral")] - 1) < 0.03
    c = checks(spec, r.modes, "german-low", 300.0, "box")
    assert len(c.mounts) == 4 and any(row[1] == "Sperling lateral" for row in c.ride)
    none = responses(base)  # no unit: the floor's response to the track
    assert none.source is None and set(none.frf) == {"carbody centre z / wheelset 1", "carbody centre y / alignment 1"}


# ---- worker --------------------------------------------------------------------------------------------
def test_worker_runs_one_at_a_time_and_skips_to_the_latest():
    running, most, seen = [0], [0], []
    lock = threading.Lock()

    def work(x):
        with lock:
            running[0] += 1
            most[0] = max(most[0], running[0])
        time.sleep(0.02)
        with lock:
            running[0] -= 1
        if x == 3:
            raise SpecError("three")
        return x * 10

    w = Latest(work, lambda req, res, err: seen.append((req, res, err)))
    for i in range(30):
        w.submit(i)
        time.sleep(0.002)
    assert w.wait(10)
    assert most[0] == 1 and w.runs < 30 and seen[-1] == (29, 290, None)
    assert [s[0] for s in seen] == sorted(s[0] for s in seen)
    w.submit(3)
    assert w.wait(10) and isinstance(seen[-1][2], SpecError) and not w.busy

    quiet, waiting = [], threading.Event()

    def second_step(x):  # a run that goes on only when no newer request came within 0.3 s
        waiting.set()
        quiet.append((x, w2.quiet(0.3 if x != "drag" else 30.0)))

    w2 = Latest(second_step, lambda req, res, err: None)
    w2.submit("rest")
    assert w2.wait(10)
    waiting.clear()
    w2.submit("drag")
    assert waiting.wait(10)  # "drag" waits for quiet (up to 30 s) ...
    t0 = time.perf_counter()
    w2.submit("newest")  # ... and stops at once for the newer request, which then rests
    assert w2.wait(10) and time.perf_counter() - t0 < 5.0
    assert quiet == [("rest", True), ("drag", False), ("newest", True)]


def test_checks_process_gives_this_process_checks_and_stops_for_a_newer_design():
    """A served page's checks run in a spawned process: the same warnings, deflections and ride as here; a
    newer design asked for stops them; their errors come back as the same exception."""
    from railvib.app.checker import CheckProcess

    spec = rv.with_values(rv.load_vehicle("emu-trailer"), {K: 1.5e6})
    here = checks(spec, rv.modes(rv.system(spec)), "german-low", 300.0, "transformer")
    proc = CheckProcess()
    try:
        there = proc.run(1, spec, "german-low", 300.0, "transformer")
        assert there.warnings == here.warnings and any("static deflection" in w for w in there.warnings)
        assert [m.element for m in there.mounts] == [m.element for m in here.mounts]
        np.testing.assert_allclose([m.deflection for m in there.mounts], [m.deflection for m in here.mounts],
                                   rtol=1e-12)
        assert [r[:2] + r[3:] for r in there.ride] == [r[:2] + r[3:] for r in here.ride]
        np.testing.assert_allclose([r[2] for r in there.ride], [r[2] for r in here.ride], rtol=1e-12)
        proc.newest(3)
        assert proc.run(2, spec, "german-low", 300.0, "transformer") is None  # design 3 was asked for since
        with pytest.raises(SpecError, match="not a known spectrum"):
            proc.run(3, spec, "no-such-track", 300.0, "transformer")
    finally:
        proc.close()
    assert not proc._proc.is_alive()


# ---- the page, served nowhere --------------------------------------------------------------------------
def test_page_keeps_the_last_good_design_and_shows_the_message(tmp_path):
    pytest.importorskip("panel")
    from railvib.app.page import Explorer

    ex = Explorer("emu-trailer", tmp_path)
    ex.view()
    assert ex.wait(60)
    row = ex._rows[K]
    row.slider.value = np.log10(1.5e6)  # as a slider drag
    assert ex.wait(60) and ex.design.changes == {K: 1.5e6} and row.field.value == "1.5e+06"
    # magnitude and phase (drawn once the slider rests) are those of the design now shown
    r = responses(ex.design.spec, "transformer")
    for plot, curves in ((ex.frf_plot, r.frf), (ex.tr_plot, r.transmissibility)):
        for c, h in curves.items():
            np.testing.assert_allclose(plot.magnitude.source.data[c], np.abs(h), rtol=1e-12)
            np.testing.assert_allclose(plot.phase.source.data[c], np.angle(h, deg=True), rtol=1e-12, atol=1e-9)
    assert "transformer bounce" in ex.modes_view.object and "1.5e+06" in ex.changed_view.object
    before = ex.frf_plot.magnitude.source.data["unit"]
    ex._rows["equipment.transformer.mass"].field.value = "-500"
    assert ex.error.object.startswith("railvib: error: equipment") and "must be &gt; 0" in ex.error.object
    assert not ex.worker.busy and ex.design.changes == {K: 1.5e6}
    assert ex.frf_plot.magnitude.source.data["unit"] is before
    assert "ready" in ex.status.object
    ex._on_undo(None)
    assert ex.wait(60) and ex.design.changes == {} and row.field.value == "4e+06" and ex.error.object == ""


# ---- the command ---------------------------------------------------------------------------------------
def test_explore_command_refuses_bad_vehicles_in_one_line_before_serving(tmp_path, monkeypatch, capsys):
    pytest.importorskip("panel")
    from railvib.cli.main import main

    inner = tmp_path / "work"
    inner.mkdir()
    (tmp_path / "car.toml").write_text("name = 'x'\n")
    monkeypatch.chdir(inner)
    for argv, words in [(["explore", "../car.toml", "--no-browser"], "reads only presets and files under"),
                        (["explore", "emu-trailer", "--no-browser", "--set", "equipment.transformer.mass=-5"],
                         "must be > 0"),
                        (["explore", "emu-trailer", "--no-browser", "--port", "70000"], "--port 70000")]:
        assert main(argv) == 2
        err = capsys.readouterr().err
        assert err.startswith("railvib: error: ") and words in err and err.count("\n") == 1


def test_three_d_checks_are_the_reports_warnings():
    """A 3D vehicle's checks give every warning its report gives by the report's rules and settings, in the
    order :func:`railvib.report.build.build_sections` puts them: the vertical plane's statics, the 3D
    section's ride and units (its unit sections leave their coincidences to it; hunting stability, a sweep
    over speeds, is left to the report)."""
    from railvib.models.build import model as build_model
    from railvib.report.build import available_sections
    from railvib.report.settings import resolve
    from railvib.report.units3d import unit_results
    from railvib.report.vehicle import static_section, unit_section
    from railvib.ride.ride3d import ride3d

    spec = rv.load_vehicle("paper-3d")
    assert "vehicle3d" in available_sections(spec)  # so the report's unit sections do not warn
    for k in (2.5e4, 3.0e5):  # soft: the 3D mounts pass 10 mm (11.8 mm); the file's: coincidences only
        s = rv.with_values(spec, {"equipment.waste-unit.mount_stiffness": k})
        v = build_model(s)
        modes = rv.modes(v.system(s.design_speed / 3.6))
        settings = resolve(s)
        expected = [w for eq in s.equipment
                    for w in unit_section(s, eq.name, modes, points=50, settings=settings, warn=False).warnings]
        expected += static_section(s, settings).warnings
        expected += ride3d(s, "german-low", s.design_speed).warnings
        expected += [w for eq in s.equipment for w in unit_results(s, eq.name, v, modes, settings).warnings]
        c = checks(s, modes, "german-low", s.design_speed, "waste-unit")
        assert list(c.warnings) == expected and len(expected) > 5
        deflected = [m for m in c.mounts if not m.ok]
        assert len(deflected) == (4 if k < 1e5 else 0)  # the unit's four: 120 kg g / (4 k) = 11.8 mm at 2.5e4 N/m
        for m in c.mounts:  # unit on its 4 mounts; the frame (20 kg) carries both on 4 of 5e5 N/m
            load, stiff = (140.0, 5.0e5) if ".frame." in m.element else (120.0, k)
            assert m.deflection == pytest.approx(load * 9.80665 / (4 * stiff), rel=0.02)
            assert any(f"{m.element}: static deflection" in w and "(3D mounts)" in w for w in c.warnings) == (not m.ok)
    stopped = checks(s, modes, "german-low", s.design_speed, "waste-unit", stop=lambda: True)
    assert stopped is None  # a newer design waits: the checks give up
