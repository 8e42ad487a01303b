"""The vehicle on FE carbody modes: an FE beam, a shell carbody file and modal files (carbody.modes)."""

import numpy as np
import pytest

from railvib.analysis.modes import modal_analysis
from railvib.carbody import beam as analytic
from railvib.errors import SpecError
from railvib.fe.beam import BeamSpec, beam_model
from railvib.fe.modal_data import ModalData
from railvib.fe.model import free_free_modes
from railvib.models.vertical import carbody_modes, vertical_system
from railvib.spec import load_vehicle, with_values

BASE = load_vehicle("emu-trailer")
CB = BASE.carbody
COARSE_SHELL = """
type = "shell"
name = "coarse test carbody"
[shell]
element_size = 0.6
"""


def modes_of(spec):
    m = modal_analysis(vertical_system(spec))
    return m.frequency_hz, m.damping_ratio


def test_uniform_fe_beam_gives_the_analytic_vehicle():
    fa, za = modes_of(BASE)
    fb, zb = modes_of(with_values(BASE, {"carbody.modes": "fe-beam", "carbody.flexible_modes": 4}))
    assert fb.size == fa.size
    assert np.max(np.abs(fb / fa - 1)) < 5e-3  # the 0.5 %
    assert np.max(np.abs(fb / fa - 1)) < 1e-4  # what 50 Hermite elements actually give
    assert np.allclose(zb, za, atol=1e-6)
    basis = carbody_modes(with_values(BASE, {"carbody.modes": "fe-beam"}))
    assert basis.labels == ("bending 1", "bending 2", "bending 3", "bending 4")
    x = np.array([1.0, 3.75, 12.5, 20.0])
    fe = np.array([basis.shape(np.array([CB.length / 2 - xi, 0, 0]))[2] for xi in x])
    exact = analytic.mode_shapes(x, CB.length, 4)
    assert np.allclose(np.abs(fe), np.abs(exact), atol=2e-3)  # same normalisation: modal mass = m_c


def test_kelvin_voigt_damping_and_timoshenko():
    kv = {"carbody.modal_damping_ratio": None, "carbody.structural_damping": 3.0e6}
    za = carbody_modes(with_values(BASE, kv)).damping_ratio
    zb = carbody_modes(with_values(BASE, {**kv, "carbody.modes": "fe-beam"})).damping_ratio
    assert np.allclose(zb, za, rtol=1e-4)
    eb = carbody_modes(with_values(BASE, {"carbody.modes": "fe-beam"})).frequencies_hz
    tim = carbody_modes(with_values(BASE, {"carbody.modes": "fe-beam", "carbody.shear_stiffness": 3e8}))
    stiff = carbody_modes(with_values(BASE, {"carbody.modes": "fe-beam", "carbody.shear_stiffness": 1e13}))
    assert np.all(tim.frequencies_hz < 0.9 * eb) and np.allclose(stiff.frequencies_hz, eb, rtol=1e-3)


def _beam_data(length=CB.length, n=6):
    model = beam_model(BeamSpec(length, 50, CB.mass / CB.length, CB.bending_stiffness))
    return free_free_modes(model, n).modal_data(model, [f"bending {k + 1}" for k in range(n)])


@pytest.mark.parametrize("suffix", [".npz", ".h5", ".uff", ".op4"])
def test_modal_file_round_trip_gives_the_same_vehicle(tmp_path, suffix):
    if suffix == ".h5":
        pytest.importorskip("h5py")
    if suffix == ".op4":
        from railvib.fe.nastran import write_nastran

        _, path = write_nastran(_beam_data(), tmp_path / "beam.bdf", tmp_path / "beam.op4", binary=True)
    elif suffix == ".uff":
        pytest.importorskip("pyuff")
        from railvib.fe.uff import write_uff

        path = write_uff(_beam_data(), tmp_path / "beam.uff")
    else:
        path = _beam_data().save(tmp_path / f"beam{suffix}")
    fa, _ = modes_of(BASE)
    fb, _ = modes_of(with_values(BASE, {"carbody.modes": f"file:{path}"}))
    assert np.max(np.abs(fb / fa - 1)) < 1e-4


def test_shell_carbody_file_in_the_vehicle(tmp_path):
    path = tmp_path / "coarse.toml"
    path.write_text(COARSE_SHELL)
    spec = with_values(BASE, {"carbody.modes": f"carbody:{path}", "carbody.flexible_modes": 3})
    basis = carbody_modes(spec)
    from railvib.fe.carbody_file import load_carbody

    _, free, _ = load_carbody(path).modes(12)
    vertical = [k for k, lab in enumerate(free.labels) if "vertical bending" in lab or "breathing" in lab]
    assert np.allclose(basis.frequencies_hz, free.frequencies_hz[vertical[:3]])  # torsion, rhombus skipped
    # the vertical model names its FE modes as the analytic beam's (bending 1, 2, ...); the family stays in the data
    assert free.labels[vertical[0]] == "1st vertical bending"
    assert basis.labels == ("bending 1", "bending 2", "bending 3") and 9.0 < basis.frequencies_hz[0] < 13.0
    m = modal_analysis(vertical_system(spec))
    k = m.find("carbody bending 1")
    assert abs(m.frequency_hz[k] / basis.frequencies_hz[0] - 1) < 0.15  # coupled to the equipment


def test_bad_sources(tmp_path):
    with pytest.raises(SpecError, match=r"carbody\.modes='beam': expected one of 'analytic'"):
        with_values(BASE, {"carbody.modes": "beam"})
    with pytest.raises(SpecError, match="suffix '.txt' unknown"):
        with_values(BASE, {"carbody.modes": "file:modes.txt"})
    with pytest.raises(SpecError, match="shear_stiffness=3e\\+08 N: only used with modes = 'fe-beam'"):
        with_values(BASE, {"carbody.shear_stiffness": 3e8})
    with pytest.raises(SpecError, match="does not exist"):
        carbody_modes(with_values(BASE, {"carbody.modes": f"file:{tmp_path / 'none.npz'}"}))
    d = _beam_data()  # the same modes, coordinates in mm
    path = ModalData(d.frequencies_hz, d.labels, d.node_ids, d.node_xyz * 1000, d.shapes).save(tmp_path / "mm.npz")
    with pytest.raises(SpecError, match=r"nodes span x = 0\.\.25000, expected the carbody's 0\.\.25 m"):
        carbody_modes(with_values(BASE, {"carbody.modes": f"file:{path}"}))
    path = _beam_data(n=2).save(tmp_path / "two.npz")
    with pytest.raises(SpecError, match=r"flexible_modes=4: the source .* has 2 modes"):
        carbody_modes(with_values(BASE, {"carbody.modes": f"file:{path}"}))


def test_relative_modal_file_is_taken_from_the_vehicle_files_folder(tmp_path, monkeypatch):
    from importlib import resources

    folder = tmp_path / "car"
    folder.mkdir()
    _beam_data().save(folder / "beam.npz")
    text = resources.files("railvib.spec.presets").joinpath("emu-trailer.toml").read_text(encoding="utf-8")
    text = text.replace("flexible_modes = 4", 'flexible_modes = 4\nmodes = "file:beam.npz"')
    (folder / "car.toml").write_text(text, encoding="utf-8")
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    monkeypatch.chdir(elsewhere)
    spec = load_vehicle(folder / "car.toml")
    assert spec.carbody.modes == f"file:{folder / 'beam.npz'}"
    fa, _ = modes_of(BASE)
    fb, _ = modes_of(spec)
    assert np.max(np.abs(fb / fa - 1)) < 1e-4
