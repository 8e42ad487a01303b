"""The report's figures: magnitude and phase of every FRF, axes that show the data, nothing cut off,
numbered captions, and figures drawn in workers written whole or not at all."""

from __future__ import annotations

import re

import numpy as np
import pytest

from railvib.errors import AnalysisError
from railvib.plotting.layout import texts_outside
from railvib.report.build import build_sections, write_report
from railvib.report.section import Section
from railvib.spec import load_vehicle


@pytest.fixture(scope="module")
def emu_sections():
    return {s.key: s for s in build_sections(load_vehicle("emu-trailer"), skip=("design",))}


@pytest.fixture(scope="module")
def emu_figures(emu_sections):
    """Every figure of emu-trailer's report but the advisor's, built once."""
    return {name: build() for s in emu_sections.values() for name, build in s.figures.items()}


@pytest.fixture(scope="module")
def unit3d():
    from railvib.report.units3d import unit_results

    return unit_results(load_vehicle("paper-3d"), "waste-unit")


def _phase_axis_ok(ax):
    lo, hi = ax.get_ylim()
    assert -190 <= lo <= -170 and 170 <= hi <= 190  # degrees, one turn
    assert "phase" in ax.get_ylabel() and "°" in ax.get_ylabel()
    for line in ax.get_lines():
        y = np.asarray(line.get_ydata(), float)
        y = y[np.isfinite(y)]
        if y.size > 10:
            assert np.all(np.abs(y) <= 180.0 + 1e-9)


def test_unit_frf_figure_is_magnitude_over_phase_of_the_dataset(emu_sections, emu_figures):
    frf = emu_sections["unit-transformer"].datasets["transformer_frf"]
    fig = emu_figures["transformer_frf"]
    assert len(fig.axes) == 2
    mag, ph = fig.axes
    assert mag.get_yscale() == "log" and mag.get_shared_x_axes().joined(mag, ph)
    _phase_axis_ok(ph)
    h = frf["H"].isel(input=0).sel(output="acceleration:transformer").values
    got = next(ln for ln in mag.get_lines() if ln.get_label() == "acceleration:transformer")
    np.testing.assert_allclose(got.get_ydata(), np.abs(h), rtol=1e-12)
    phase = [np.asarray(ln.get_ydata(), float) for ln in ph.get_lines() if len(ln.get_ydata()) >= h.size]
    want = np.degrees(np.angle(h))
    assert any(np.allclose(p[np.isfinite(p)], want, atol=1e-9) for p in phase)  # NaN only where it wraps


@pytest.mark.parametrize("name", ["transformer_transmissibility", "cooling-unit_frf", "base_airspring"])
def test_other_frf_figures_have_phase(emu_figures, name):
    fig = emu_figures[name]
    assert len(fig.axes) == 2
    _phase_axis_ok(fig.axes[1])


def test_3d_frf_figures_have_phase(unit3d):
    for name in ("waste-unit_3d_frf", "waste-unit_3d_transmissibility"):
        fig = unit3d.figures[name]()
        assert len(fig.axes) == 2
        _phase_axis_ok(fig.axes[1])
        assert not texts_outside(fig), name
    assert set(unit3d.captions) == set(unit3d.figures)


def test_compare_overlays_have_phase():
    from railvib.report.compare import Design, unit_section
    from railvib.spec import with_values

    emu = load_vehicle("paper-500kg")
    soft = with_values(emu, {"equipment.unit.mount_stiffness": emu.unit("unit").mount_stiffness / 4})
    sec = unit_section([Design("as given", emu), Design("soft", soft)], "unit")
    for name in ("compare_unit_frf", "compare_unit_transmissibility"):
        fig = sec.figures[name]()
        assert len(fig.axes) == 2 and len(fig.axes[1].get_lines()) == 2
        _phase_axis_ok(fig.axes[1])
        np.testing.assert_allclose(fig.axes[0].get_lines()[1].get_ydata(),
                                   sec.datasets["compare_unit"][name.split("_")[-1]].sel(design="soft").values,
                                   rtol=1e-12)


def test_ride_psd_axis_shows_at_most_ten_decades(emu_figures):
    ax = emu_figures["ride_psd"].axes[0]
    lo, hi = ax.get_ylim()
    peak = max(np.nanmax(ln.get_ydata()) for ln in ax.get_lines())
    assert np.log10(hi / lo) <= 10.0
    assert lo < 1e-5 * peak and hi >= peak  # the upper five decades and the peak are shown


def test_impact_figure_gives_the_carbody_its_own_axes(emu_sections, emu_figures):
    imp = emu_sections["unit-cooling-unit"].datasets["cooling-unit_impact"]
    fig = emu_figures["cooling-unit_impact"]
    assert len(fig.axes) >= 2
    car = imp["y"].sel(output="acceleration:carbody@18").values
    unit = imp["y"].sel(output="acceleration:cooling-unit").values
    assert np.max(np.abs(unit)) > 50 * np.max(np.abs(car))  # why one axes cannot show both
    for ax, y in zip(fig.axes, (car, unit)):
        lo, hi = ax.get_ylim()
        assert lo <= y.min() and hi >= y.max()
        assert np.max(np.abs(y)) >= 0.8 * max(-lo, hi)  # the trace fills its axes
    assert fig.axes[0].get_shared_x_axes().joined(fig.axes[0], fig.axes[1])


def test_no_text_of_a_report_figure_is_cut_off(emu_figures):
    bad = {name: texts_outside(fig) for name, fig in emu_figures.items()}
    assert not {k: v for k, v in bad.items() if v}


def test_advisor_and_root_locus_figures_are_not_cut_off():
    from railvib.analysis.stability import stability
    from railvib.design.advisor import advise
    from railvib.models.build import model

    rec = advise(load_vehicle("paper-500kg"), "unit", objective="carbody", avoid_hz=[25.0])
    assert not texts_outside(rec.plot())
    st = stability(model(load_vehicle("crh380a")), np.array([100.0, 300.0, 500.0]))
    assert not texts_outside(st.plot())


def test_the_check_finds_a_cut_off_title():
    from railvib.plotting.layout import margins
    from railvib.plotting.modes import figure

    fig = figure(figsize=(4, 3))
    ax = fig.add_subplot()
    ax.set_title("a title far too long for a figure four inches wide, as the 3D FRF's was")
    margins(fig)
    found = texts_outside(fig)
    assert len(found) == 1 and "title" in found[0]


def _small_sections(n: int, fail: str | None = None) -> list[Section]:
    from railvib.plotting.studies import curves

    def make(i):
        def build():
            if f"f{i}" == fail:
                raise ValueError("no data")
            x = np.linspace(1, 10, 50)
            return curves(x, {"y": x ** (i + 1)}, "x", "y", f"curve {i}", fixed_layout=True)
        return build

    figs = {f"f{i}": make(i) for i in range(n)}
    return [Section("a", "A", figures=dict(list(figs.items())[: n // 2]),
                    captions={f"f{i}": f"the power {i + 1}" for i in range(n)}),
            Section("b", "B", figures=dict(list(figs.items())[n // 2:]),
                    captions={f"f{i}": f"the power {i + 1}" for i in range(n)})]


@pytest.mark.parametrize("n", [1, 5])
def test_captions_are_numbered_through_the_report(tmp_path, n):
    out = tmp_path / "r"
    write_report(_small_sections(n), out, "t")
    html = (out / "index.html").read_text()
    numbers = [int(k) for k in re.findall(r"<figcaption>Figure (\d+)\. ", html)]
    pngs = sorted(p.name for p in out.glob("*.png"))
    assert numbers == list(range(1, len(pngs) + 1)) and len(pngs) == n
    for i in range(n):  # the caption is the alt text, and follows its image
        assert re.search(rf"<img src='f{i}.png' alt='Figure \d+\. the power {i + 1}'><figcaption>Figure \d+\. "
                         rf"the power {i + 1}</figcaption>", html)


def test_report_captions_count_equals_pngs(tmp_path):
    out = tmp_path / "p"
    sections = build_sections(load_vehicle("paper-500kg"), skip=("ride", "design"))
    write_report(sections, out, "t")
    html = (out / "index.html").read_text()
    numbers = [int(k) for k in re.findall(r"<figcaption>Figure (\d+)\. ", html)]
    assert numbers == list(range(1, len(list(out.glob("*.png"))) + 1)) and len(numbers) >= 4
    assert not re.search(r"Figure \d+\. [a-z0-9-]+ (frf|impact)<", html)  # captions, not file names


@pytest.mark.parametrize("n", [1, 5])
def test_a_failing_figure_is_one_error_and_nothing_is_written(tmp_path, n):
    out = tmp_path / "r"
    with pytest.raises(AnalysisError, match=r"figure 'f0': ValueError: no data"):
        write_report(_small_sections(n, fail="f0"), out, "t")
    assert not out.exists()
    assert not any(p.name.startswith(".r") for p in tmp_path.iterdir())


def test_a_dying_worker_is_an_error_naming_the_figure(tmp_path):
    import subprocess
    import sys
    from pathlib import Path

    from railvib.report.figures import cores

    if cores() < 2:
        pytest.skip("one core: no worker is forked")
    # in a fresh interpreter: the drawer forks only while no other thread runs, and a test session has
    # threads left by earlier tests (servers, clusters)
    script = f"""
import os, sys
sys.path.insert(0, {str(Path(__file__).parent)!r})
from test_report_figures import _small_sections
from railvib.errors import AnalysisError
from railvib.report.build import write_report
from railvib.report.figures import FigureDrawer
sections = _small_sections(6)
sections[0].figures["f0"] = lambda: os._exit(3)  # in the worker: it ends as a crash would
drawer = FigureDrawer()
for s in sections:
    drawer.add(s.figures)
drawer.start()
assert drawer._procs, "no figure worker was forked"
drawer._procs[0].join()  # the worker took every job and died on the first
try:
    write_report(sections, sys.argv[1], "t", drawer=drawer)
except AnalysisError as exc:
    print("error:", exc)
"""
    out = tmp_path / "r"
    res = subprocess.run([sys.executable, "-c", script, str(out)], capture_output=True, text=True, timeout=120,
                         check=False)
    assert res.returncode == 0, res.stderr
    assert re.search(r"error: figure 'f0': not drawn; a figure worker ended with exit code 3", res.stdout), res.stdout
    assert not out.exists()


def test_campbell_marks_exactly_the_rotor_order_warnings(emu_sections, emu_figures):
    sec = emu_sections["unit-cooling-unit"]
    warned = []
    for w in sec.warnings:
        m = re.search(r"unbalance order (\d) at [\d.]+ Hz is within [\d.]+% of (.+) \(([\d.]+) Hz on the vehicle\)", w)
        if m:
            warned.append((int(m.group(1)), m.group(2), float(m.group(3))))
    assert len(warned) == 4  # orders 1-4 of 25 Hz: bending 2 and 3, the frame's bounce and pitch
    fig = emu_figures["cooling-unit_campbell"]
    ax = fig.axes[0]
    (marks,) = [ln for ln in ax.get_lines() if ln.get_gid() == "crossings"]
    x, y = np.asarray(marks.get_xdata(), float), np.asarray(marks.get_ydata(), float)
    assert len(x) == len(warned)
    for (n, label, f), xi, yi in zip(warned, x, y):
        assert yi == pytest.approx(f, abs=0.005) and xi == pytest.approx(f / n, abs=0.005 / n)
        labelled = [t.get_text().removeprefix(f"{n}x: ").split("\n") for t in ax.texts
                    if t.get_text().startswith(f"{n}x: ")]
        assert len(labelled) == 1 and f"{label} {f:.2f} Hz" in labelled[0]  # one label per order, a line per mode
    assert ax.get_xlim() == pytest.approx((0.0, 1.25 * 25.0))
    running = [ln for ln in ax.get_lines() if list(ln.get_xdata()) == [25.0, 25.0]]
    assert len(running) == 1  # the running speed, a vertical line
    assert "transformer_campbell" not in emu_figures  # no running speed, no diagram


def test_campbell_follows_the_threshold():
    import railvib as rv
    from railvib.report.settings import order_coincidences, resolve
    from railvib.report.vehicle import all_modes, unit_section

    emu = load_vehicle("emu-trailer")
    sec = unit_section(emu, "cooling-unit", settings=resolve(emu, near_unbalance=0.06), points=300)
    (marks,) = [ln for ln in sec.figures["cooling-unit_campbell"]().axes[0].get_lines()
                if ln.get_gid() == "crossings"]
    assert len(marks.get_xdata()) == len(sec.warnings) == 1  # only order 2 (5.7 % off bending 3) is within 6 %
    got = order_coincidences(25.0, all_modes(rv.modes(rv.system(emu))), 0.06)
    assert [(n, lab) for n, lab, _ in got] == [(2, "carbody bending 3")] and got[0][2] == pytest.approx(53.05, abs=0.01)


def test_data_written_aside_fails_whole(tmp_path):
    import xarray as xr

    sections = _small_sections(4)
    ds = xr.Dataset({"a": ("x", np.arange(3.0))})
    sections = [Section(s.key, s.title, figures=s.figures, captions=s.captions, datasets={"same": ds})
                for s in sections]
    out = tmp_path / "r"
    with pytest.raises(AnalysisError, match=r"two sections write 'same.nc'"):
        write_report(sections, out, "t")
    assert not out.exists() and not any(p.name.startswith(".r") for p in tmp_path.iterdir())
    write_report(sections[:1], out, "t")  # one section: its data and figures, listed in the page
    html = (out / "index.html").read_text()
    assert "same.nc" in html and "same.csv" in html and sorted(p.name for p in out.glob("*.png")) == ["f0.png", "f1.png"]


def test_a_pool_only_where_it_pays(tmp_path):
    import threading

    from railvib.report.figures import MIN_POOL_JOBS, FigureDrawer, cores

    few = _small_sections(MIN_POOL_JOBS - 1)
    with FigureDrawer() as d:
        for s in few:
            d.add(s.figures)
        assert len(d.finish()) == MIN_POOL_JOBS - 1 and d._workers == []  # drawn here, nothing forked
    many = _small_sections(MIN_POOL_JOBS + 1)
    with FigureDrawer() as d:
        for s in many:
            d.add(s.figures)
        stop = threading.Event()
        other = threading.Thread(target=stop.wait)
        other.start()  # another thread runs: a fork would copy its locks, so none is made
        try:
            d.start()
            assert d._workers == []
        finally:
            stop.set()
            other.join()
        paths = d.finish()
        assert [p.name for p in paths] == [f"{i}.png" for i in range(MIN_POOL_JOBS + 1)]
        # with the other thread gone the drawer forks, unless the test session still runs threads of
        # earlier tests (servers, clusters): the rule is the same either way
        assert len(d._workers) == (1 if cores() > 1 and threading.active_count() == 1 else 0)
        assert all(p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" for p in paths)


def test_work_computed_aside_returns_its_value_or_its_error():
    import os
    import threading

    from railvib.errors import SpecError
    from railvib.report.figures import FigureDrawer, cores

    forks = cores() > 1 and threading.active_count() == 1
    with FigureDrawer(enabled=False) as d:  # figures or not: the advisor's section runs aside
        got = d.compute(lambda: (os.getpid(), {"k": np.arange(3.0)}), "a value")
        bad = d.compute(lambda: (_ for _ in ()).throw(SpecError("key x: bad")), "an error")
        pid, value = got()
        assert (pid != os.getpid()) == forks and value["k"].tolist() == [0.0, 1.0, 2.0]
        with pytest.raises(SpecError, match="key x: bad"):
            bad()
        if forks:
            dead = d.compute(lambda: os._exit(5), "the dying part")
            with pytest.raises(AnalysisError, match="the dying part: .*exit code 5"):
                dead()


def test_the_advisor_section_computed_aside_fails_whole(tmp_path, monkeypatch):
    # the design section runs in its own process where one can be forked (monkeypatched code is inherited)
    import os

    from railvib.report import build, design
    from railvib.report.figures import FigureDrawer

    def broken(spec, unit, **kwargs):
        raise RuntimeError("advisor broke")

    monkeypatch.setattr(design, "advice", broken)
    out = tmp_path / "r"
    with pytest.raises(RuntimeError, match="advisor broke"), FigureDrawer(enabled=False) as drawer:
        sections = build.build_sections(load_vehicle("paper-500kg"), skip=("ride",), drawer=drawer)
        build.write_report(sections, out, "t", figures=False, drawer=drawer)
    assert not out.exists() and not any(p.name.startswith(".r") for p in tmp_path.iterdir())
    monkeypatch.setattr(design, "advice", lambda spec, unit, **kw: f"{unit} not treated in pid {os.getpid()}")
    with FigureDrawer(enabled=False) as drawer:
        sections = build.build_sections(load_vehicle("paper-500kg"), skip=("ride",), drawer=drawer)
        build.write_report(sections, out, "t", figures=False, drawer=drawer)
    assert [s.key for s in sections][-1] == "design"
    (warning,) = sections[-1].warnings  # the unit's answer, from wherever it was computed, in its section
    assert warning.startswith("design advisor, unit unit: unit not treated in pid") and warning in (
        out / "index.html").read_text()


def test_no_fork_in_a_daemonic_process(monkeypatch):
    import multiprocessing as mp
    import os

    from railvib.report.figures import FigureDrawer

    monkeypatch.setattr(mp.current_process(), "daemon", True, raising=False)
    with FigureDrawer() as d:  # a pool's worker may have no children: the work runs here
        assert d.compute(os.getpid, "pid")() == os.getpid()
        d.add(dict(list(_small_sections(4)[0].figures.items()) + list(_small_sections(4)[1].figures.items())))
        d.start()
        assert d._procs == []


def test_work_done_in_process_raises_its_error_when_asked_for():
    # another thread running: no fork, the work runs now; its error comes when its value is asked for,
    # as it does from a forked process (the report's other sections go on meanwhile)
    import threading

    from railvib.errors import SpecError
    from railvib.report.figures import FigureDrawer

    stop = threading.Event()
    other = threading.Thread(target=stop.wait, args=(30,))
    other.start()
    try:
        with FigureDrawer(enabled=False) as d:
            bad = d.compute(lambda: (_ for _ in ()).throw(SpecError("key x: bad")), "an error")
            ok = d.compute(lambda: 42, "a value")
            assert ok() == 42
            with pytest.raises(SpecError, match="key x: bad"):
                bad()
    finally:
        stop.set()
        other.join()


def test_the_parent_draws_first_the_figures_no_worker_knows(tmp_path):
    # a worker knows the jobs queued before its fork; the parent takes the queue from the back, so the
    # later ones (the advisor's charts) are drawn first, beside the worker, not alone at the end
    import os
    import threading

    from railvib.report.figures import MIN_POOL_JOBS, FigureDrawer, cores

    if cores() < 2 or threading.active_count() > 1:
        pytest.skip("the drawer forks no worker here (one core, or other threads of earlier tests)")
    log = tmp_path / "drawn.txt"

    def job(name):
        def build():
            with open(log, "a", encoding="utf-8") as out:  # one short line per write: appended whole
                out.write(f"{os.getpid()} {name}\n")
            from railvib.plotting.modes import figure

            fig = figure(figsize=(1, 1))
            fig.add_subplot()
            return fig
        return build

    with FigureDrawer() as d:
        d.add({f"a{i}": job(f"a{i}") for i in range(MIN_POOL_JOBS + 3)})
        d.start()
        assert len(d._workers) == 1
        d.add({"b0": job("b0"), "b1": job("b1")})  # after the fork: only the parent can draw them
        paths = d.finish()
        assert all(p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" for p in paths) and len(paths) == MIN_POOL_JOBS + 5
    mine = [name for pid, name in (line.split() for line in log.read_text(encoding="utf-8").splitlines())
            if pid == str(os.getpid())]
    assert mine[:2] == ["b1", "b0"]
    drawn = sorted(line.split()[1] for line in log.read_text(encoding="utf-8").splitlines())
    assert drawn == sorted([f"a{i}" for i in range(MIN_POOL_JOBS + 3)] + ["b0", "b1"])  # each once
