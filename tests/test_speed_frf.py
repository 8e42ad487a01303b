"""The FRF fast path: the Dataset's numbers without the Dataset, the real-arithmetic modal sum against
the complex sum over every pole and against explicit solves of (K − ω²M + iωC) x = B0 + iω B1, and the
remembered eigensolutions."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg

import railvib as rv
from railvib.analysis import eigen_memo, real_eigen
from railvib.analysis.frequency_response import frequency_response, frf_array, modal_form
from railvib.analysis.modal_sum import modal_sum
from railvib.core.system import Input, LinearSystem, OutputSet
from railvib.errors import AnalysisError
from railvib.models.vertical import vertical_system


@pytest.fixture(scope="module")
def emu_system():
    from railvib.spec import load_vehicle

    spec = load_vehicle("emu-trailer")
    system = vertical_system(spec)
    names = [f"acceleration:carbody@{spec.carbody.length / 2:.6g}", f"acceleration:carbody@{spec.carbody.length / 4:.6g}"]
    names += [f"acceleration:{eq.name}" for eq in spec.equipment] + [f"force:{eq.name}.mounts" for eq in spec.equipment]
    return system, system.output_set(names[:6])


@pytest.fixture(scope="module")
def paper3d_system():
    """A 3D preset: shell carbody, non-symmetric C and K (creep), Maxwell internal states, 19 inputs."""
    system = rv.system("paper-3d")
    out = system.output_set(["acceleration:carbody@10", "acceleration.y:carbody@10,0,1",
                             "acceleration:waste-unit", "force:waste-unit.mounts"])
    return system, out


def peak_rel(h, ref) -> float:
    return float(np.max(np.abs(h - ref) / np.abs(ref).max(axis=-1, keepdims=True)))


def explicit_solves(system: LinearSystem, out: OutputSet, omega: np.ndarray) -> np.ndarray:
    """(p, m, nf) from one ``numpy.linalg.solve`` of ``K − ω²M + iωC`` per frequency (the definition)."""
    h = np.empty((len(out.names), len(system.inputs), omega.size), complex)
    for i, w in enumerate(omega):
        x = np.linalg.solve(system.k - w**2 * system.m + 1j * w * system.c, system.b0 + 1j * w * system.b1)
        h[:, :, i] = (out.sd + 1j * w * out.sv - w**2 * out.sa) @ x + out.td + 1j * w * out.tv
    return h


def test_array_path_is_the_dataset_without_labels(emu_system):
    system, out = emu_system
    freq = np.linspace(0.1, 100.0, 400)
    ins = [i.name for i in system.inputs][:6]
    h = frf_array(system, ins, out, freq)
    ds = frequency_response(system, ins, out, freq)
    assert h.shape == (len(out.names), len(ins), freq.size) and h.flags.c_contiguous
    np.testing.assert_array_equal(h, ds.H.values)
    assert ds.attrs["method"] == "modal"


def test_modal_sum_agrees_with_direct_solves(emu_system):
    system, out = emu_system
    freq = np.linspace(0.1, 100.0, 2000)
    ins = [i.name for i in system.inputs][:6]
    assert peak_rel(frf_array(system, ins, out, freq), frf_array(system, ins, out, freq, "direct")) < 1e-8


@pytest.mark.parametrize("which", ["emu", "paper-3d"])
def test_modal_equals_explicit_solves_of_the_dynamic_stiffness(which, emu_system, paper3d_system):
    system, out = emu_system if which == "emu" else paper3d_system
    freq = np.geomspace(0.2, 80.0, 150)
    ds = frequency_response(system, None, out, freq, "modal")
    assert ds.attrs["method"] == "modal"
    assert ds.attrs["modal_basis"] == "state space"  # lumped and modal bodies: a diagonal mass matrix
    assert peak_rel(ds.H.values, explicit_solves(system, out, 2 * np.pi * freq)) < 1e-9


@pytest.mark.parametrize("name", ["manchester-like", "crh380a"])
def test_pairs_a_symmetric_vehicle_does_not_link_stay_modal_and_are_zero(name):
    # vertical outputs and lateral track inputs (and the reverse) are not linked: both methods give
    # rounding noise there, which the check must not mistake for a modal error (it fell back to direct)
    system = rv.system(name)
    out = system.output_set(["acceleration:carbody@10", "acceleration.y:carbody@10,0,1", "force:primary"])
    freq = np.geomspace(0.2, 80.0, 120)
    ds = frequency_response(system, None, out, freq)
    assert ds.attrs["method"] == "modal" and ds.attrs["modal_check_discrepancy"] < 1e-10
    ref = explicit_solves(system, out, 2 * np.pi * freq)
    row_peak = np.abs(ref).max(axis=(1, 2), keepdims=True)  # every input is a track displacement (m)
    zero = np.all(ds.H.values == 0.0, axis=-1)
    assert zero.sum() == ds.attrs["modal_zero_pairs"] >= 8
    assert np.all(np.abs(ref[zero]) <= 1e-10 * np.broadcast_to(row_peak, ref.shape)[zero])
    assert peak_rel(ds.H.values[~zero], ref[~zero]) < 1e-9


@pytest.mark.parametrize("chunk_bytes", [None, 64 * 2**10])
def test_real_pair_sum_equals_the_complex_sum_over_every_pole(emu_system, paper3d_system, chunk_bytes, monkeypatch):
    import railvib.analysis.modal_sum as ms

    if chunk_bytes:  # several chunks of frequencies, the last one shorter, through one thread's buffer
        monkeypatch.setattr(ms, "_CHUNK_BYTES", chunk_bytes)
    for system, out in (emu_system, paper3d_system):
        form = modal_form(system, out)
        omega = 2 * np.pi * np.linspace(0.1, 100.0, 1500)
        h = modal_sum(form.lam, form.left, form.right, form.d, form.e, omega)
        res = form.left[:, None, :] * form.right.T[None, :, :]  # (p, m, N)
        every_pole = (res[:, :, None, :] / (1j * omega[:, None] - form.lam)).sum(axis=-1)
        every_pole += form.d[:, :, None] + 1j * omega * form.e[:, :, None]
        assert h.shape == every_pole.shape and h.flags.c_contiguous
        assert peak_rel(h, every_pole) < 1e-12


def test_real_poles_of_an_overdamped_oscillator():
    # ζ = 3: two real poles; x/F = 1 / (k − ω² m + iω c), no w' feedthrough
    m, k = 10.0, 4e4
    c = 2 * 3.0 * np.sqrt(k * m)
    s = LinearSystem(("mass.z",), ("mass",), ("bounce",), np.array([[m]]), np.array([[c]]), np.array([[k]]),
                     (Input("F", "force"),), np.array([[1.0]]), np.array([[0.0]]))
    out = OutputSet.stack([s.dof_output("mass.z"), s.dof_output("mass.z", "acceleration")])
    form = modal_form(s, out)
    assert np.all(form.lam.imag == 0) and not np.any(form.e)
    f = np.geomspace(0.01, 200.0, 300)
    w = 2 * np.pi * f
    ds = frequency_response(s, None, out, f)
    assert ds.attrs["method"] == "modal"
    x = 1 / (k - w**2 * m + 1j * w * c)
    # the two real poles' residues cancel in the roll-off: accurate relative to the peak
    assert peak_rel(ds.H.values, np.stack([x, -(w**2) * x])[:, None, :]) < 1e-11


def test_modal_sum_refuses_poles_that_are_not_conjugate_pairs():
    lam = np.array([-1.0 + 10j, -1.0 - 9j])
    with pytest.raises(ValueError, match="conjugate pairs"):
        modal_sum(lam, np.ones((1, 2), complex), np.ones((2, 1), complex), np.zeros((1, 1)), np.zeros((1, 1)),
                  np.array([1.0]))


def test_lean_eig_is_scipy_eig(emu_system, paper3d_system):
    for system, out in (emu_system, paper3d_system):
        a = modal_form(system, out).a
        lam, v = real_eigen.eig(a)
        lam_ref, v_ref = scipy.linalg.eig(a, check_finite=False)
        np.testing.assert_array_equal(lam, lam_ref)
        np.testing.assert_array_equal(v, v_ref)


def test_remembered_modes_give_the_same_numbers_and_follow_the_matrices(emu_system):
    system, out = emu_system
    freq = np.linspace(0.5, 60.0, 300)
    eigen_memo.clear()
    first = frf_array(system, None, out, freq)
    again = frf_array(system, None, out, freq)
    np.testing.assert_array_equal(again, first)
    form = modal_form(system, out)
    form.vectors[0, 0] = 99.0  # the caller's copy: the remembered modes stay as they were
    np.testing.assert_array_equal(frf_array(system, None, out, freq), first)
    stiffer = LinearSystem(system.dofs, system.dof_body, system.dof_motion, system.m, system.c, 1.1 * system.k,
                           system.inputs, system.b0, system.b1, system.resolver, system.bodies)
    h = frf_array(stiffer, None, out, freq)
    assert peak_rel(h, explicit_solves(stiffer, out, 2 * np.pi * freq)) < 1e-9
    assert peak_rel(h, first) > 1e-2  # a new system is new modes, not the remembered ones


def test_memory_of_modes_is_bounded(monkeypatch):
    monkeypatch.setattr(eigen_memo, "MAX_BYTES", 4 * 8 * 100)
    eigen_memo.clear()
    for i in range(5):
        eigen_memo.memo("test", (np.full(3, float(i)),), lambda: (np.zeros(100),))
    assert len(eigen_memo._store) == 4 and sum(eigen_memo._sizes.values()) <= 4 * 8 * 100
    eigen_memo.memo("test", (np.zeros(3),), lambda: (np.zeros(101 * 4),))  # larger than a quarter: not kept
    assert len(eigen_memo._store) == 4
    eigen_memo.clear()


def test_array_path_checks_its_arguments(emu_system):
    system, out = emu_system
    with pytest.raises(AnalysisError, match="freq"):
        frf_array(system, None, out, [[1.0]])
    with pytest.raises(AnalysisError, match="method"):
        frf_array(system, None, out, [1.0], "fast")


def test_threads_computing_at_once_each_get_their_own_numbers(emu_system):
    # the modal sum writes its pole terms into a buffer per thread: threads at once must not share it
    from concurrent.futures import ThreadPoolExecutor

    system, out = emu_system
    grids = [np.linspace(0.1 + 0.05 * i, 100.0, 1500 + 97 * i) for i in range(8)]
    alone = [frf_array(system, None, out, f) for f in grids]
    with ThreadPoolExecutor(4) as pool:
        together = list(pool.map(lambda f: frf_array(system, None, out, f), grids * 3))
    for i, h in enumerate(together):
        np.testing.assert_array_equal(h, alone[i % len(grids)])
