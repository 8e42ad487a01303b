"""Nastran OP4 (ASCII, binary) and BDF GRID reading: hand-written files, round trips, modal data, errors."""

import numpy as np
import pytest

from railvib.errors import SpecError
from railvib.fe.modal_data import ModalData
from railvib.fe.nastran import (
    parse_real,
    read_bdf_grids,
    read_nastran,
    read_op4,
    write_bdf_grids,
    write_nastran,
    write_op4,
)

# A 3 x 2 real double matrix [[1, 0], [2, 0], [0, -3.5e-3]] as OUTPUT4 writes it (formatted, 1P,5E16.9)
HAND_OP4 = """       2       3       2       2KAA     1P,5E16.9
       1       1       2
 1.000000000E+00 2.000000000E+00
       2       3       1
-3.500000000E-03
       3       1       1
 1.000000000E+00
"""
HAND_BDF = "\n".join([
    "$ three grids, one card format each",
    "BEGIN BULK",
    f"{'GRID':<8}{'1':>8}{'0':>8}{'0.0':>8}{'1.5-3':>8}{'2.':>8}",  # small field, Nastran real 1.5-3
    f"{'GRID*':<8}{'2':>16}{'':16}{'12.5':>16}{'-1.2':>16}*",  # large field and its continuation
    f"{'*':<8}{'.75':>16}",
    "GRID,3,,25.,1.475,2.7D0",  # free field
    "CQUAD4  1       1       1       2       3       1",
    "ENDDATA",
]) + "\n"


def test_hand_written_files():
    m = read_op4_text(HAND_OP4)
    assert np.array_equal(m["KAA"], [[1.0, 0.0], [2.0, 0.0], [0.0, -3.5e-3]])
    ids, xyz = read_bdf_grids(write_text("hand.bdf", HAND_BDF))
    assert ids.tolist() == [1, 2, 3]
    assert np.allclose(xyz, [[0.0, 1.5e-3, 2.0], [12.5, -1.2, 0.75], [25.0, 1.475, 2.7]])
    assert parse_real(".5+2") == 50.0 and parse_real("-1.-3") == -1e-3 and parse_real("") == 0.0


@pytest.fixture(autouse=True)
def _tmp(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)


def write_text(name, text):
    with open(name, "w") as f:
        f.write(text)
    return name


def read_op4_text(text):
    return read_op4(write_text("hand.op4", text))


@pytest.mark.parametrize("binary, endian", [(False, "<"), (True, "<"), (True, ">")])
def test_op4_round_trip(binary, endian):
    rng = np.random.default_rng(3)
    a = rng.normal(size=(7, 4)) * 10.0 ** rng.integers(-120, 120, size=(7, 4))
    a[:, 1] = 0.0  # an empty column is not written
    a[:2, 2] = 0.0  # nor leading zeros
    sym = rng.normal(size=(3, 3))
    mats = {"PHG": a, "K": sym + sym.T, "V": np.arange(1.0, 6.0)[:, None]}
    back = read_op4(write_op4("m.op4", mats, binary=binary, endian=endian))
    assert list(back) == ["PHG", "K", "V"]
    for name, m in mats.items():
        assert np.array_equal(back[name], m), name  # 17 significant digits: exact


@pytest.mark.parametrize("field", ["small", "large", "free"])
def test_bdf_round_trip(field):
    rng = np.random.default_rng(4)
    ids = np.array([5, 1, 300000, 42])
    xyz = rng.uniform(-30, 30, size=(4, 3))
    xyz[0] = [1.2345e-7, -0.0, 25.0]
    back_ids, back = read_bdf_grids(write_bdf_grids("g.bdf", ids, xyz, field))
    order = np.argsort(ids)
    assert np.array_equal(back_ids, ids[order])
    rtol = {"small": 1e-4, "large": 1e-13, "free": 0.0}[field]
    assert np.allclose(back, xyz[order], rtol=rtol, atol=1e-6 if field == "small" else 0.0)


def sample_modes():
    rng = np.random.default_rng(5)
    return ModalData([9.67, 11.5, 12.15], ["a", "b", "c"], [30, 10, 20], rng.uniform(0, 25, (3, 3)),
                     rng.normal(size=(3, 3, 3)) * 1e-3)


@pytest.mark.parametrize("binary", [False, True])
def test_modal_data_round_trip(binary):
    data = sample_modes()
    back = read_nastran(*write_nastran(data, "m.bdf", "m.op4", binary=binary))
    order = np.argsort(data.node_ids)
    assert np.allclose(back.frequencies_hz, data.frequencies_hz, rtol=1e-14)
    assert np.array_equal(back.node_ids, data.node_ids[order])
    assert np.allclose(back.node_xyz, data.node_xyz[order], rtol=1e-13)
    assert np.allclose(back.shapes, data.shapes[order], rtol=1e-14)


def test_rigid_modes_modal_mass_and_units():
    ids = np.array([1, 2])
    write_bdf_grids("u.bdf", ids, [[0.0, 0.0, 0.0], [25000.0, 0.0, 0.0]])  # mm
    phi = np.zeros((12, 3))
    phi[2, :] = [1.0, 2.0, 4.0]  # node 1 uz
    omega2 = np.array([1e-6, (2 * np.pi * 10.0) ** 2, (2 * np.pi * 20.0) ** 2])
    mhh = np.diag([1.0, 4.0, 16.0])  # not mass-normalised
    write_op4("u.op4", {"PHG": phi, "KHH": np.diag(omega2) @ mhh, "MHH": mhh})
    data = read_nastran("u.bdf", "u.op4", length_scale=1e-3, mass_scale=1e3)
    assert np.allclose(data.frequencies_hz, [10.0, 20.0])  # rigid mode dropped, λ = K/M
    assert np.allclose(data.node_xyz[1], [25.0, 0, 0])
    assert np.allclose(data.shapes[0, 2], np.array([2.0 / 2, 4.0 / 4]) * 1e-3 / np.sqrt(1e3))


def test_errors():
    data = sample_modes()
    write_nastran(data, "m.bdf", "m.op4")
    write_bdf_grids("two.bdf", [1, 2], np.zeros((2, 3)))
    with pytest.raises(SpecError, match=r"PHG has 18 rows, expected 6 x 2 GRIDs = 12"):
        read_nastran("two.bdf", "m.op4")
    write_op4("bad.op4", {"PHG": np.zeros((18, 3)) + 1.0, "LAMA": np.ones((2, 1))})
    with pytest.raises(SpecError, match=r"LAMA shape=\(2, 1\), expected 3 values"):
        read_nastran("m.bdf", "bad.op4")
    with pytest.raises(SpecError, match="no matrix 'PHX'"):
        read_nastran("m.bdf", "m.op4", shapes="PHX")
    write_text("cp.bdf", "GRID           1       3      0.      0.      0.\n")
    with pytest.raises(SpecError, match="GRID 1 has CP=3"):
        read_bdf_grids("cp.bdf")
    write_text("dup.bdf", "GRID,1,,0.,0.,0.\nGRID,1,,1.,0.,0.\n")
    with pytest.raises(SpecError, match="GRID 1 is defined twice"):
        read_bdf_grids("dup.bdf")
    with pytest.raises(SpecError, match="TYPE=4, expected a real matrix"):
        read_op4_text(HAND_OP4.replace("       2KAA", "       4KAA"))
    with pytest.raises(SpecError, match="sparse 'bigmat'"):
        read_op4_text(HAND_OP4.replace("       2       3       2", "       2      -3       2"))
    with pytest.raises(SpecError, match="not a matrix header"):
        read_op4_text("hello\n")
    with pytest.raises(SpecError, match="not a number"):
        parse_real("1.2.3")
