"""``railvib carbody modes`` / ``reduce``: JSON contract, Table 2 behaviour, bad input (coarse meshes)."""

import json

import numpy as np
import pytest

from railvib.cli.main import main
from railvib.fe.carbody_file import load_carbody
from railvib.fe.modal_data import ModalData
from railvib.fe.shell import CarbodyShellSpec

COARSE = """
type = "shell"
name = "coarse"
modes = 6
[shell]
element_size = 0.8
"""


@pytest.fixture(scope="module")
def coarse(tmp_path_factory):
    path = tmp_path_factory.mktemp("carbody") / "coarse.toml"
    path.write_text(COARSE)
    return path


def run_json(capsys, *args):
    assert main(list(args)) == 0
    return json.loads(capsys.readouterr().out)


def test_modes_json(coarse, capsys):
    modes = run_json(capsys, "carbody", "modes", str(coarse), "--json")["modes"]
    assert len(modes) == 6
    assert set(modes[0]) == {"frequency_hz", "damping_ratio", "label", "family", "energy"}
    f = [m["frequency_hz"] for m in modes]
    assert f == sorted(f)
    families = [m["family"] for m in modes]
    assert set(families[:4]) == {"vertical bending", "rhombus", "lateral bending", "torsion"}
    first_vb = modes[families.index("vertical bending")]
    assert first_vb["label"] == "1st vertical bending" and 9.0 <= first_vb["frequency_hz"] <= 13.0
    for m in modes:
        assert abs(sum(m["energy"].values()) - 1) < 1e-9 and m["damping_ratio"] == 0.02
        assert max(m["energy"], key=m["energy"].get) == m["family"]
    assert main(["carbody", "modes", str(coarse), "-n", "3"]) == 0
    text = capsys.readouterr().out
    assert "1st vertical bending" in text and "DOFs" in text


def test_reduce_tables_and_files(coarse, tmp_path, capsys):
    out = {}
    for method in ("guyan", "craig-bampton"):
        path = tmp_path / f"{method}.h5"
        out[method] = run_json(capsys, "carbody", "reduce", str(coarse), "--method", method, "-o", str(path), "--json")
        assert set(out[method]) == {"original_hz", "reduced_hz", "error_percent", "labels"}
        r = out[method]
        orig, red = np.array(r["original_hz"]), np.array(r["reduced_hz"])
        assert np.all(red >= orig * (1 - 1e-9))  # Rayleigh-Ritz: never below the full model
        assert np.allclose(r["error_percent"], (orig - red) / orig * 100)
        saved = ModalData.load(path)
        assert np.allclose(saved.frequencies_hz, red) and saved.n_nodes == 63
    assert np.allclose(out["guyan"]["original_hz"], out["craig-bampton"]["original_hz"], rtol=1e-9)
    # the reduced file drives the vehicle: its vertical modes (floor centreline) become the carbody's
    from railvib.models.vertical import carbody_modes
    from railvib.spec import load_vehicle, with_values

    spec = with_values(load_vehicle("emu-trailer"), {"carbody.modes": f"file:{tmp_path / 'craig-bampton.h5'}",
                                                     "carbody.flexible_modes": 2})
    basis = carbody_modes(spec)
    assert basis.labels == ("bending 1", "bending 2")  # named as the analytic beam's in the vertical model
    cbdata = ModalData.load(tmp_path / "craig-bampton.h5")
    assert "1st vertical bending" in [str(v) for v in cbdata.labels]  # the family label stays in the file
    assert set(np.round(basis.frequencies_hz, 9)) <= set(np.round(out["craig-bampton"]["reduced_hz"], 9))
    g, cb = np.abs(out["guyan"]["error_percent"]), np.abs(out["craig-bampton"]["error_percent"])
    assert np.all(cb <= g + 1e-9) and np.max(cb[:4]) < 1.0
    # fewer interface nodes: a larger Guyan error
    few = tmp_path / "few.toml"
    few.write_text(COARSE + "[interface]\npoints = " + json.dumps(
        [[x, y, 0.0] for x in (0.0, 6.25, 12.5, 18.75, 25.0) for y in (-1.1, 1.1)] +
        [[x, y, 2.7] for x in (0.0, 12.5, 25.0) for y in (-1.1, 1.1)]) + "\n")
    r = run_json(capsys, "carbody", "reduce", str(few), "--method", "guyan", "-o", str(tmp_path / "few.npz"), "--json")
    assert np.max(np.abs(r["error_percent"][:4])) > np.max(g[:4])
    assert main(["carbody", "reduce", str(few), "--method", "guyan", "-o", str(tmp_path / "t.npz"), "-n", "4"]) == 0
    text = capsys.readouterr().out
    assert "original Hz" in text and "MAC" in text and "1st torsion" in text


def test_default_is_the_built_in_shell():
    body = load_carbody(None)
    assert body.type == "shell" and body.spec == CarbodyShellSpec() and body.n_modes == 12


@pytest.mark.parametrize("text, message", [
    ("[shell]\nelement_size = 3.0\n", "element_size=3 m is too large for the body"),
    ("[shell.floor]\nthickness = 0.0\n", "shell.floor.thickness=0: must be > 0"),
    ("[shell]\nelement_size = 0.8\n[interface]\npoints = [[12.5, 0.0, 1.3]]\n",
     r"interface point 0 at \[12.5, 0.0, 1.3\] m is 1.3\d\d m from the nearest mesh node"),
    ("type = \"solid\"\n", "type='solid': expected one of shell, beam"),
    ("[shell]\nlenght = 20.0\n", "shell.lenght: unknown key; did you mean 'length'"),
])
def test_bad_input_exits_2(tmp_path, capsys, text, message):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    assert main(["carbody", "reduce", str(path), "--method", "guyan", "-o", str(tmp_path / "x.h5")]) == 2
    err = capsys.readouterr().err
    assert err.startswith("railvib: error: ") and err.count("\n") == 1
    import re

    assert re.search(message, err), err
    assert not (tmp_path / "x.h5").exists()


def test_bad_arguments(coarse, tmp_path, capsys):
    assert main(["carbody", "reduce", str(coarse), "--method", "guyan", "-o", str(tmp_path / "x.txt")]) == 2
    assert "expected a .h5, .hdf5 or .npz file" in capsys.readouterr().err
    with pytest.raises(SystemExit) as exc:
        main(["carbody", "reduce", str(coarse), "--method", "ritz", "-o", str(tmp_path / "x.h5")])
    assert exc.value.code == 2
    assert main(["carbody", "modes", str(tmp_path / "missing.toml")]) == 2
    assert "does not exist" in capsys.readouterr().err
