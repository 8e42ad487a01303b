"""The command line under hostile requests: sanity of the model, memory, outputs, interrupts, extras."""

from __future__ import annotations

import dataclasses
import os
import re
import shlex
import signal
import stat
import subprocess
import sys
import time
import warnings
from pathlib import Path

import numpy as np
import pytest

from railvib.analysis.sanity import check_system
from railvib.cli.main import main
from railvib.errors import AnalysisError, RailvibWarning, ResourceError, SpecError
from railvib.models.vertical import vertical_system
from railvib.resources import human, memory_limit, parse_size, require
from railvib.spec import load_vehicle


def _run(capsys, argv) -> tuple[int, str, str]:
    status = main(argv)
    cap = capsys.readouterr()
    return status, cap.out, cap.err


def _one_error(capsys, argv, *fragments) -> str:
    status, _, err = _run(capsys, argv)
    assert status == 2 and err.startswith("railvib: error: ") and err.count("\n") == 1, err
    for f in fragments:
        assert f in err, err
    return err


@pytest.fixture(scope="module")
def emu_system():
    spec = load_vehicle("emu-trailer")
    return spec, vertical_system(spec)


# -- the model's sanity ---------------------------------------------------------------------------------
def test_presets_pass_the_sanity_check(emu_system):
    spec, system = emu_system
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_system(system, spec)


def test_negative_damping_on_a_passive_vehicle_is_an_error(emu_system):
    spec, system = emu_system
    with pytest.raises(AnalysisError, match=r"passive vehicle with damping ratio -.*likely key"):
        check_system(dataclasses.replace(system, c=-system.c), spec)


def test_singular_mass_matrix_is_an_error(emu_system):
    spec, system = emu_system
    m = system.m.copy()
    m[3, :] = m[:, 3] = 0.0
    with pytest.raises(AnalysisError, match=r"mass matrix is singular.*likely key: \S+=\S+ kg"):
        check_system(dataclasses.replace(system, m=m), spec)


def test_absurd_frequency_is_an_error(emu_system):
    spec, system = emu_system
    with pytest.raises(AnalysisError, match=r"a root at .* Hz, above 1e\+06 Hz"):
        check_system(dataclasses.replace(system, k=system.k * 1e12), spec)


def test_non_finite_matrix_is_an_error(emu_system):
    spec, system = emu_system
    k = system.k.copy()
    k[0, 0] = np.nan
    with pytest.raises(AnalysisError, match="K matrix has non-finite entries"):
        check_system(dataclasses.replace(system, k=k), spec)


def test_ill_conditioned_mass_matrix_warns(emu_system):
    """One coordinate in absurd units (q_i -> 1e-3 q_i): the same frequencies, cond(M) up by 1e6."""
    spec, system = emu_system
    t = np.ones(system.n)
    t[int(np.argmin(np.diag(system.m)))] = 1e-3
    scaled = dataclasses.replace(system, m=t[:, None] * system.m * t, c=t[:, None] * system.c * t,
                                 k=t[:, None] * system.k * t, b0=t[:, None] * system.b0, b1=t[:, None] * system.b1)
    with pytest.warns(RailvibWarning, match="condition number"):
        check_system(scaled, spec)


def test_a_light_unit_is_refused_and_overdamped_modes_are_said(capsys):
    _one_error(capsys, ["check", "emu-trailer", "--set", "equipment.transformer.mass=1e-3"], "equipment[0].mass")
    status, out, err = _run(capsys, ["modes", "emu-trailer", "--set", "equipment.transformer.mount_damping=1e9"])
    assert status == 0 and "nan" not in out
    assert err.startswith("railvib: warning: model: ") and "overdamped" in err and err.count("\n") == 1


# -- memory ---------------------------------------------------------------------------------------------
@pytest.mark.parametrize("argv, what", [
    (["frf", "emu-trailer", "--input", "force:transformer", "--output", "acceleration:carbody@12.5",
      "--points", "100000000"], "frf --points 100000000"),
    (["simulate", "emu-trailer", "--excitation", "unbalance:transformer:U=0.02,f=10", "--output",
      "acceleration:carbody@12.5", "--duration", "1", "--dt", "1e-9"], "--dt 1e-09"),
    (["simulate", "emu-trailer", "--excitation", "unbalance:transformer:U=0.02,f=10", "--output",
      "acceleration:carbody@12.5", "--duration", "1e9"], "--duration 1e+09"),
    (["measure", "synth", "emu-trailer", "-o", "REC.csv", "--sample-rate", "1e9"], "--sample-rate 1e+09"),
    (["study", "section4", "--param", "element_size=1e-4", "-o", "OUT"], "element_size=0.0001"),
])
def test_requests_past_the_memory_limit_are_refused(tmp_path, capsys, argv, what):
    argv = [str(tmp_path / a) if a in ("REC.csv", "OUT") else a for a in argv]
    _one_error(capsys, argv, what, "--max-memory", "over the limit of 4 GB")
    assert list(tmp_path.iterdir()) == []


def test_max_memory_moves_the_limit(capsys):
    argv = ["frf", "emu-trailer", "--input", "force:transformer", "--output", "acceleration:carbody@12.5",
            "--points", "20000"]
    _one_error(capsys, ["--max-memory", "1MB", *argv], "over the limit of 1 MB")
    _one_error(capsys, [*argv, "--max-memory", "1MB"], "over the limit of 1 MB")
    assert _run(capsys, argv)[0] == 0
    _one_error(capsys, ["--max-memory", "lots", *argv], "--max-memory 'lots'")


def test_size_parsing_and_the_estimate_check():
    assert parse_size("4GB") == 4e9 and parse_size("2GiB") == 2 * 2**30 and parse_size("512 mb") == 512e6
    for bad in ("", "-1GB", "0", "4XB", "nan"):
        with pytest.raises(SpecError):
            parse_size(bad)
    assert human(3.2e9) == "3.2 GB"
    with memory_limit(1e6):
        require(1e6, "fits")
        with pytest.raises(ResourceError, match="about 2 MB"):
            require(2e6, "too big")
        with pytest.raises(ResourceError, match="more than can be counted"):
            require(float("inf"), "endless")


# -- outputs --------------------------------------------------------------------------------------------
def test_bad_output_paths_are_one_line_errors(tmp_path, capsys):
    (tmp_path / "file").write_text("")
    _one_error(capsys, ["report", "emu-trailer", "-o", ""], "empty path")
    _one_error(capsys, ["modes", "emu-trailer", "-o", ""], "empty path")
    _one_error(capsys, ["modes", "emu-trailer", "-o", str(tmp_path / "file" / "m.nc")], "is a file")
    _one_error(capsys, ["modes", "emu-trailer", "-o", str(tmp_path)], "is a folder")
    _one_error(capsys, ["report", "emu-trailer", "-o", str(tmp_path / "file")], "is a file")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["file"]


def test_outputs_follow_the_umask(tmp_path, capsys):
    old = os.umask(0o022)
    try:
        assert _run(capsys, ["modes", "emu-trailer", "-o", str(tmp_path / "m.nc")])[0] == 0
    finally:
        os.umask(old)
    assert stat.S_IMODE((tmp_path / "m.nc").stat().st_mode) == 0o644


def test_report_into_a_folder_railvib_did_not_write_is_refused(tmp_path, capsys):
    (tmp_path / "notes.txt").write_text("mine")
    _one_error(capsys, ["report", "emu-trailer", "-o", str(tmp_path), "--no-figures"], "did not write")
    assert [p.name for p in tmp_path.iterdir()] == ["notes.txt"]


@pytest.mark.parametrize("argv, fragment", [
    (["measure", "synth", "emu-trailer", "-o", "REC.csv", "--seed", "-1"], "--seed -1"),
    (["frf", "emu-trailer", "--input", "force:transformer", "--output", "acceleration:carbody@12.5",
      "--speed", "1e9"], "design_speed=1e+09"),
    (["ride", "emu-trailer", "--track", "german-low", "--speed", "1e9"], "at most 1000 km/h"),
    (["ride", "emu-trailer", "--track", "german-low", "--speeds", "1:1e12:1"], "--max-memory"),
    (["stability", "crh380a", "--speeds", "50:600:1e-9"], "--max-memory"),
    (["stability", "crh380a", "--speeds", "50:1e5:10"], "at most 1000 km/h"),
])
def test_bad_option_values(tmp_path, capsys, argv, fragment):
    _one_error(capsys, [str(tmp_path / a) if a == "REC.csv" else a for a in argv], fragment)


# -- interrupts -----------------------------------------------------------------------------------------
def test_ctrl_c_anywhere_is_one_line_and_130(capsys, monkeypatch):
    def interrupted(args):
        raise KeyboardInterrupt

    monkeypatch.setattr("railvib.cli.commands_vehicle.cmd_check", interrupted)
    status, _, err = _run(capsys, ["check", "emu-trailer"])
    assert status == 130 and err == "railvib: interrupted\n"


def test_ctrl_c_in_sweep_says_what_is_kept_and_resume_goes_on(tmp_path, capsys, monkeypatch):
    from railvib.sweep import runner
    from test_sweep_study import ISSUE_STUDY

    study = tmp_path / "study.toml"
    study.write_text(ISSUE_STUDY)
    out = tmp_path / "s.nc"
    real, calls = runner.evaluate_chunk, []

    def third_is_interrupted(plan, start, stop):
        calls.append(start)
        if len(calls) == 3:
            raise KeyboardInterrupt
        return real(plan, start, stop)

    monkeypatch.setattr(runner, "evaluate_chunk", third_is_interrupted)
    # one thread: the chunks one after the other, so exactly the first two are kept
    status, _, err = _run(capsys, ["sweep", str(study), "-o", str(out), "--chunk-size", "13", "--no-progress",
                                   "--threads", "1"])
    assert status == 130 and err.count("\n") == 1
    assert err.startswith("railvib: interrupted: 2 of 4 chunks kept in ") and "--resume" in err
    monkeypatch.setattr(runner, "evaluate_chunk", real)
    status, _, _ = _run(capsys, ["sweep", str(study), "-o", str(out), "--chunk-size", "13", "--resume",
                                 "--no-progress"])
    assert status == 0 and out.is_file()
    # on two threads the chunks in flight when it stops are not kept; what was kept is said, and resumed
    calls.clear()
    monkeypatch.setattr(runner, "evaluate_chunk", third_is_interrupted)
    two = tmp_path / "two.nc"
    status, _, err = _run(capsys, ["sweep", str(study), "-o", str(two), "--chunk-size", "13", "--no-progress",
                                   "--threads", "2"])
    assert status == 130 and err.count("\n") == 1
    assert re.match(r"railvib: interrupted: [0-3] of 4 chunks kept in ", err) and "--resume" in err
    monkeypatch.setattr(runner, "evaluate_chunk", real)
    assert _run(capsys, ["sweep", str(study), "-o", str(two), "--chunk-size", "13", "--resume", "--no-progress"])[0] == 0
    from railvib.sweep import load_result

    np.testing.assert_array_equal(load_result(two)["carbody_peak"].values, load_result(out)["carbody_peak"].values)
    _one_error(capsys, ["sweep", str(study), "-o", str(tmp_path / "t.nc"), "--chunk-size", "0"], "--chunk-size 0")


def _catches_sigint(pid: int) -> bool:
    status = Path(f"/proc/{pid}/status").read_text()
    mask = int(next(ln.split()[1] for ln in status.splitlines() if ln.startswith("SigCgt:")), 16)
    return bool(mask & (1 << (signal.SIGINT - 1)))


@pytest.mark.skipif(not Path("/proc/self/status").exists(), reason="reads /proc to know the handler is set")
def test_report_stops_on_sigint_even_when_started_with_sigint_ignored(tmp_path):
    out = tmp_path / "rep"
    command = shlex.join([sys.executable, "-m", "railvib.cli.main", "report", "paper-two-stage", "-o", str(out)])
    proc = subprocess.Popen(["sh", "-c", f"trap '' INT; exec {command}"],  # SIGINT ignored, as a background job
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 60
    while not _catches_sigint(proc.pid):
        assert proc.poll() is None and time.monotonic() < deadline
        time.sleep(0.05)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 130 and err == "railvib: interrupted\n"
    assert list(tmp_path.iterdir()) == []  # no report, no staging folder


# -- optional extras ------------------------------------------------------------------------------------
@pytest.mark.parametrize("module, argv, extra", [
    ("matplotlib", ["design", "emu-trailer", "--unit", "transformer", "--chart", "C.png"], "plot"),
    ("matplotlib", ["ride", "emu-trailer", "--track", "german-low", "-o", "R.nc"], "plot"),
    ("zarr", ["sweep", "STUDY", "-o", "S.zarr"], "dask"),
])
def test_a_missing_extra_is_named(tmp_path, capsys, monkeypatch, module, argv, extra):
    from test_sweep_study import ISSUE_STUDY

    (tmp_path / "study.toml").write_text(ISSUE_STUDY)
    names = {"C.png": "c.png", "R.nc": "r.nc", "STUDY": "study.toml", "S.zarr": "s.zarr"}
    argv = [str(tmp_path / names[a]) if a in names else a for a in argv]
    monkeypatch.setitem(sys.modules, module, None)
    _one_error(capsys, argv, f"pip install 'railvib[{extra}]'")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["study.toml"]
