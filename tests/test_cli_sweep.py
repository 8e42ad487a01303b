"""``railvib sweep``: the issue's study serially and on a local cluster, and its errors (exit status 2)."""

import json

import numpy as np
import pytest

from railvib.cli.main import main
from railvib.sweep import load_result
from test_sweep_study import ISSUE_STUDY


@pytest.fixture
def study_file(tmp_path):
    p = tmp_path / "study.toml"
    p.write_text(ISSUE_STUDY)
    return p


def test_issue_study_serial_and_on_a_local_cluster(study_file, tmp_path, capsys):
    pytest.importorskip("distributed")
    assert main(["sweep", str(study_file), "-o", str(tmp_path / "a.nc"), "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["points"] == 52 and summary["invalid_points"] == 0
    assert main(["sweep", str(study_file), "-o", str(tmp_path / "b.nc"), "--workers", "2", "--chunk-size", "13"]) == 0
    a, b = load_result(tmp_path / "a.nc"), load_result(tmp_path / "b.nc")
    assert a["carbody_peak"].dims == ("equipment.transformer.mount_stiffness", "equipment.transformer.mass")
    for name in ("carbody_peak", "first_bending_hz"):
        np.testing.assert_array_equal(a[name].values, b[name].values)
    # the first bending mode stays near the preset's 9.8 Hz under the light unit; the 4 t unit's bounce
    # crosses it as its mounts stiffen and the two modes veer apart: followed by continuity (the default) the
    # bending branch rises smoothly, no step larger than a rigid-base unit's (k x 10^0.1: f x 1.122)
    f = a["first_bending_hz"].values
    assert np.ptp(f[:, 0]) / f[:, 0].mean() < 0.03
    assert np.all(f[1:, 1] / f[:-1, 1] <= 10 ** 0.05 * (1 + 1e-9)) and f[:, 1].max() > 10.5
    assert 9.7 < f[0, 1] < 9.9


@pytest.mark.parametrize("extra, body, match", [
    ([], ISSUE_STUDY.replace("transformer.mass", "transformer.mas"), "'mass'"),
    ([], ISSUE_STUDY.replace("carbody bending 1", "carbody bendin 1"), "carbody bending 1"),
    ([], ISSUE_STUDY.replace("carbody@12.5", "carbody@40"), "0 to 25"),
    (["--scheduler", "tcp://127.0.0.1:9"], ISSUE_STUDY, "cannot reach the scheduler"),
    (["--workers", "0"], ISSUE_STUDY, "--workers 0"),
    (["--threads", "0"], ISSUE_STUDY, "--threads 0"),
    (["--threads", "2", "--workers", "2"], ISSUE_STUDY, "only for a sweep in this process"),
])
def test_errors_are_one_line_with_status_2(tmp_path, capsys, monkeypatch, extra, body, match):
    if "--scheduler" in extra:
        pytest.importorskip("distributed")
        monkeypatch.setattr("railvib.sweep.runner.CONNECT_TIMEOUT_S", 1.0)
    p = tmp_path / "s.toml"
    p.write_text(body)
    assert main(["sweep", str(p), "-o", str(tmp_path / "o.nc"), *extra]) == 2
    err = capsys.readouterr().err
    assert err.startswith("railvib: error:") and match in err and err.count("\n") == 1
    assert not (tmp_path / "o.nc").exists()


def test_bad_output_name(study_file, tmp_path, capsys):
    assert main(["sweep", str(study_file), "-o", str(tmp_path / "o.csv")]) == 2
    assert ".nc" in capsys.readouterr().err
