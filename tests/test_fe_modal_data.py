"""ModalData validation and lossless round trips (NPZ, HDF5, UFF 2411/15 + 55)."""

import numpy as np
import pytest

from railvib.errors import SpecError
from railvib.fe.modal_data import ModalData
from railvib.fe.uff import read_uff, write_uff


def sample(n=3, p=5, damping=True):
    rng = np.random.default_rng(1)
    return ModalData(
        frequencies_hz=np.array([9.67, 11.5, 12.15])[:n],
        labels=["1st rhombus", "1st torsion", "1st vertical bending"][:n],
        node_ids=np.arange(101, 101 + p),
        node_xyz=rng.uniform(0, 25, (p, 3)),
        shapes=rng.normal(size=(p, 3, n)) * 1e-3,
        damping_ratio=np.array([0.02, 0.02, 0.03])[:n] if damping else None,
    )


def assert_same(a, b, rtol=1e-12):
    assert np.allclose(a.frequencies_hz, b.frequencies_hz, rtol=rtol)
    assert list(a.labels) == list(b.labels)
    assert np.array_equal(a.node_ids, b.node_ids)
    assert np.allclose(a.node_xyz, b.node_xyz, rtol=rtol)
    assert np.allclose(a.shapes, b.shapes, rtol=rtol, atol=1e-30)
    assert (a.damping_ratio is None) == (b.damping_ratio is None)
    if a.damping_ratio is not None:
        assert np.allclose(a.damping_ratio, b.damping_ratio)


@pytest.mark.parametrize("suffix", [".npz", ".h5"])
@pytest.mark.parametrize("damping", [True, False])
def test_round_trip_npz_hdf5(tmp_path, suffix, damping):
    if suffix == ".h5":
        pytest.importorskip("h5py")
    data = sample(damping=damping)
    path = data.save(tmp_path / f"modes{suffix}")
    assert_same(data, ModalData.load(path))


@pytest.mark.parametrize("nodes_dataset", [2411, 15])
def test_round_trip_uff(tmp_path, nodes_dataset):
    pytest.importorskip("pyuff")
    data = sample()
    back = read_uff(write_uff(data, tmp_path / "modes.uff", nodes_dataset))
    # UFF stores 13-digit (2411 double) or single-precision-like fields (15, 55): compare loosely
    assert_same(data, back, rtol=1e-5)


def test_frozen_and_selections():
    data = sample()
    with pytest.raises(ValueError):
        data.shapes[0, 0, 0] = 1.0
    sub = data.select_nodes([103, 101]).select_modes([2])
    assert sub.shapes.shape == (2, 3, 1) and np.allclose(sub.shapes[1, :, 0], data.shapes[0, :, 2])
    assert np.allclose(data.with_damping(0.05).damping_ratio, 0.05)


def test_validation_messages(tmp_path):
    d = sample()
    with pytest.raises(SpecError, match=r"shapes shape=\(5, 3, 2\), expected \(5, 3, 3\)"):
        ModalData(d.frequencies_hz, d.labels, d.node_ids, d.node_xyz, d.shapes[:, :, :2])
    with pytest.raises(SpecError, match="duplicates"):
        ModalData(d.frequencies_hz, d.labels, [1, 1, 2, 3, 4], d.node_xyz, d.shapes)
    with pytest.raises(SpecError, match="suffix"):
        d.save(tmp_path / "x.txt")
    np.savez(tmp_path / "other.npz", a=np.ones(2))
    with pytest.raises(SpecError, match="format"):
        ModalData.load(tmp_path / "other.npz")
    with pytest.raises(SpecError, match="node_id=7"):
        d.node_index(7)


def test_uff_units_dataset_converts_to_si(tmp_path):
    pyuff = pytest.importorskip("pyuff")
    data = sample(damping=False)
    path = write_uff(data, tmp_path / "si.uff")
    sets = pyuff.UFF(str(path)).read_sets()
    assert sets[0]["type"] == 164 and sets[0]["length"] == 1.0
    # the same modes in mm, t (force in N): length factor 1000, mass unit t = N s^2/mm
    mm = tmp_path / "mm.uff"
    sets[0] = pyuff.prepare_164(units_code=5, units_description="mm t", temp_mode=2, length=1000.0,
                                force=1.0, temp=1.0, temp_offset=273.15)
    for s in sets:
        if s["type"] in (2411, 15):
            s.update(x=s["x"] * 1000, y=s["y"] * 1000, z=s["z"] * 1000)
        if s["type"] == 55:  # 1 m/sqrt(kg) = 1000 mm / sqrt(0.001 t)
            for key in ("r1", "r2", "r3"):
                s[key] = np.asarray(s[key]) * 1000.0 * np.sqrt(1000.0)
    pyuff.UFF(str(mm)).write_sets(sets, mode="add")
    assert_same(data, read_uff(mm), rtol=1e-5)
