"""The CLI contract of presets, modes and check."""

import json
import subprocess
import sys

import numpy as np

from railvib.cli.main import main


def run(*args):
    return subprocess.run([sys.executable, "-m", "railvib.cli", *args], capture_output=True, text=True, check=False)


def test_modes_json_shape(capsys):
    assert main(["modes", "emu-trailer", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    modes = data["modes"]
    f = [m["frequency_hz"] for m in modes]
    assert f == sorted(f)
    assert set(modes[0]) == {"frequency_hz", "damping_ratio", "label", "energy"}
    assert set(modes[0]["energy"]) == {"carbody", "bogie1", "bogie2", "transformer", "cooling-unit", "cooling-unit.frame"}
    for m in modes:
        assert abs(sum(m["energy"].values()) - 1) < 1e-9
    bending = [m for m in modes if m["label"] == "carbody bending 1"]
    assert len(bending) == 1 and 9.0 < bending[0]["frequency_hz"] < 12.0


def test_modes_table_and_netcdf(tmp_path, capsys):
    from railvib.io.netcdf import load_dataset

    out = tmp_path / "modes.nc"
    assert main(["modes", "paper-two-stage", "-o", str(out)]) == 0
    assert "waste-unit bounce" in capsys.readouterr().out
    ds = load_dataset(out)
    assert "carbody bending 1" in list(ds["label"].values)
    assert np.iscomplexobj(ds["shape_real"].values + 1j * ds["shape_imag"].values)


def test_set_option(capsys):
    assert main(["modes", "emu-trailer", "--json", "--set", "carbody.flexible_modes=0"]) == 0
    labels = [m["label"] for m in json.loads(capsys.readouterr().out)["modes"]]
    assert not any("bending" in lab for lab in labels)


def test_check_prints_deflections(capsys):
    assert main(["check", "emu-trailer"]) == 0
    out = capsys.readouterr().out
    assert "transformer.mount1" in out and "4.90 mm" in out  # 4000 kg · g / 2 / 4e6 N/m


def test_bad_input_exits_2_with_one_line(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text('name = "x"\n[carbody]\nmass = -1.0\n')
    for args in (["modes", str(bad)], ["modes", "no-such-preset"], ["check", str(tmp_path / "missing.toml")],
                 ["modes", "emu-trailer", "--set", "carbody.mas=1"]):
        r = run(*args)
        assert r.returncode == 2, (args, r.stderr)
        assert r.stderr.count("\n") == 1 and "Traceback" not in r.stderr
        assert r.stderr.startswith("railvib: error:")
