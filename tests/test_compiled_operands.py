"""The compiled stage of a first modal FRF against the numpy path it stands in for."""

from __future__ import annotations

import shutil
import sysconfig

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import railvib.analysis.frequency_response as fr
from railvib.analysis import compiled_operands, eigen_memo
from railvib.core.system import Input, OutputSet
from test_frequency_response import _system, full_mass, mixed_outputs, network, peak_rel

kernel = compiled_operands.kernel
needs_kernel = pytest.mark.skipif(kernel is None, reason="railvib was installed without its C extension")


def numpy_operands(system, outputs, cols, monkeypatch) -> tuple:
    with monkeypatch.context() as mp:
        mp.setattr(compiled_operands, "kernel", None)
        return fr._modal_operands(system, outputs, cols)


def assert_same_operands(compiled: tuple, reference: tuple, rtol: float = 1e-13) -> None:
    """Every item of ``_modal_operands``'s tuple: arrays to ``rtol`` of their largest entry, the rest equal
    (the condition estimate to rounding: it comes from the same LAPACK calls on the same matrix)."""
    assert len(compiled) == len(reference)
    for i, (x, y) in enumerate(zip(compiled, reference, strict=True)):
        if isinstance(y, np.ndarray):
            assert x.shape == y.shape and x.dtype == y.dtype, i
            assert np.abs(x - y).max(initial=0.0) <= rtol * np.abs(y).max(initial=0.0), i
        elif isinstance(y, float):
            assert x == pytest.approx(y, rel=1e-10), i
        else:
            assert x == y, i


def test_the_compiled_stage_is_built_where_a_compiler_is():
    compiler = (sysconfig.get_config_var("CC") or "cc").split()[0]
    if shutil.which(compiler) is None:
        pytest.skip(f"no C compiler ({compiler}): the numpy path serves")
    assert kernel is not None, "railvib.analysis._operand_kernel was not built: reinstall with pip install -e ."


@needs_kernel
@pytest.mark.parametrize("n, seed, n_inputs", [(2, 0, 1), (10, 1, 2), (30, 2, 3), (100, 3, 2), (140, 4, 2)])
def test_the_compiled_stage_gives_the_numpy_operands(n, seed, n_inputs, monkeypatch):
    # 140 DOFs: over the parts' size limit, every DOF kept; the others split off what carries nothing
    s = network(n, seed, n_inputs)
    out = mixed_outputs(s)
    cols = list(range(n_inputs))
    compiled = compiled_operands.operands(s, out, cols)
    assert compiled is not None
    assert_same_operands(compiled, numpy_operands(s, out, cols, monkeypatch))


@needs_kernel
@pytest.mark.parametrize("vehicle, plane", [("emu-trailer", "vertical"), ("paper-two-stage", "vertical"),
                                            ("paper-4000kg", "vertical"), ("paper-3d", "vertical"),
                                            ("manchester-like", "3d")])
def test_the_compiled_stage_on_the_built_in_vehicles(vehicle, plane, monkeypatch):
    from railvib.models.build import system as build_system

    s = build_system(vehicle, plane=plane)
    names = [d for d in s.dofs if d.startswith("carbody")][:2] + [s.dofs[-1]]
    out = OutputSet.stack([s.dof_output(d, "acceleration") for d in names] + [s.dof_output(s.dofs[0], "displacement")])
    cols = list(range(len(s.inputs)))[::-1]  # every input, in another order
    compiled = compiled_operands.operands(s, out, cols)
    assert compiled is not None
    assert_same_operands(compiled, numpy_operands(s, out, cols, monkeypatch))
    f = np.geomspace(0.2, 80.0, 600)
    eigen_memo.clear()
    h = fr.frf_array(s, [s.inputs[j].name for j in cols], out, f)
    direct = fr.frf_array(s, [s.inputs[j].name for j in cols], out, f, method="direct")
    peak = np.abs(direct).max(axis=-1)
    linked = peak > 1e-9 * peak.max()  # the others are rounding noise in both methods (modal gives 0.0)
    assert peak_rel(h[linked], direct[linked]) < 1e-9
    eigen_memo.clear()


@needs_kernel
def test_real_poles_a_subset_of_inputs_and_a_velocity_feedthrough(monkeypatch):
    # heavy dampers make some poles real (the mixed branch); Tv and Sa on a damped input give E
    s = network(12, 7, n_inputs=3)
    c = s.c * 400.0
    b1 = s.b1 * 400.0
    over = _system(s.m, c, s.k, s.b0, b1, s.inputs)
    out = mixed_outputs(over)
    modes = compiled_operands.operands(over, out, [2, 0])
    wi = modes[5]
    assert np.count_nonzero(wi == 0) >= 2  # real poles are there
    assert modes[10].shape[1] == 2 * (wi.size - np.count_nonzero(wi < 0)) + 2  # ... and an E column
    assert_same_operands(modes, numpy_operands(over, out, [2, 0], monkeypatch))
    f = np.geomspace(0.05, 300.0, 500)
    eigen_memo.clear()
    ds = fr.frequency_response(over, ["track2", "track0"], out, f)
    assert ds.attrs["method"] == "modal"
    assert peak_rel(ds.H.values, fr.frequency_response(over, ["track2", "track0"], out, f, "direct").H.values) < 1e-9
    eigen_memo.clear()


@needs_kernel
def test_what_the_compiled_stage_leaves_to_the_numpy_path(monkeypatch):
    s = network(8, 2)
    out = mixed_outputs(s)
    assert compiled_operands.operands(full_mass(s), mixed_outputs(full_mass(s)), [0, 1]) is None  # full M
    m = s.m.copy()
    m[3, 3] = 0.0  # a massless DOF: not lumped
    assert compiled_operands.operands(_system(m, s.c, s.k, s.b0, s.b1, s.inputs), out, [0, 1]) is None
    k = s.k.copy()
    k[1, 1] = np.inf
    assert compiled_operands.operands(_system(s.m, s.c, k, s.b0, s.b1, s.inputs), out, [0, 1]) is None
    # arrays in Fortran order, as float32 or int64 (8 bytes too: never read as doubles) are read as float64
    fortran = type(s)(s.dofs, s.dof_body, s.dof_motion, np.asfortranarray(s.m), s.c, np.asfortranarray(s.k),
                      s.inputs, s.b0[:, ::-1][:, ::-1], s.b1)
    single = type(s)(s.dofs, s.dof_body, s.dof_motion, s.m.astype(np.float32), s.c, s.k, s.inputs, s.b0, s.b1)
    integer = type(s)(s.dofs, s.dof_body, s.dof_motion, s.m.round().astype(np.int64), s.c, s.k, s.inputs,
                      s.b0, s.b1)
    f = np.geomspace(0.1, 100.0, 200)
    for system in (fortran, single, integer):
        if system is not single:  # the numpy path takes 1/M in float32 there: the kernel in float64
            assert_same_operands(compiled_operands.operands(system, out, [0, 1]),
                                 numpy_operands(system, out, [0, 1], monkeypatch))
        eigen_memo.clear()
        ds = fr.frequency_response(system, None, out, f)
        assert peak_rel(ds.H.values, fr.frequency_response(system, None, out, f, "direct").H.values) < 1e-9
    eigen_memo.clear()


@needs_kernel
def test_a_wrong_compiled_sum_falls_back_to_direct_solves(monkeypatch):
    # the check after the compiled stage is the numpy path's: a weight off by 1e-4 is caught
    s = network(8, 3)
    out = mixed_outputs(s)
    f = np.geomspace(0.05, 300.0, 400)
    right = compiled_operands.operands

    def off(system, outputs, cols):
        found = list(right(system, outputs, cols))
        w = found[10].copy()
        w[:, : w.shape[1] // 2] *= 1 + 1e-4
        found[10] = w
        return tuple(found)

    monkeypatch.setattr(compiled_operands, "operands", off)
    eigen_memo.clear()
    ds = fr.frequency_response(s, None, out, f)
    assert ds.attrs["method"] == "direct" and "differ" in ds.attrs["fallback"]
    eigen_memo.clear()


def _arrays(n=4, nb=2, p=3):
    rng = np.random.default_rng(0)
    names = ("m", "c", "k", "b0", "b1", "sd", "sv", "sa", "td", "tv")
    shapes = ((n, n), (n, n), (n, n), (n, nb), (n, nb), (p, n), (p, n), (p, n), (p, nb), (p, nb))
    arrays = {name: rng.normal(size=shape) for name, shape in zip(names, shapes, strict=True)}
    arrays["m"] = np.diag(rng.uniform(1, 2, n))
    return arrays


@needs_kernel
def test_the_kernel_refuses_wrong_sizes_types_and_indices():
    a = _arrays()
    n, nb, p = 4, 2, 3
    cols = np.array([1, 0], np.int64)
    keep = np.empty(n, np.int64)
    args = (a["m"], a["c"], a["k"], a["b0"], a["b1"], a["sd"], a["sv"], a["sa"])
    assert kernel.observed(n, nb, p, *args, cols, keep) in range(n + 1)
    with pytest.raises(ValueError, match="m: expected 25 items of float64"):
        kernel.observed(n + 1, nb, p, *args, cols, keep)
    with pytest.raises(ValueError, match="cols: index 2 outside 0..1"):
        kernel.observed(n, nb, p, *args, np.array([2], np.int64), keep)
    with pytest.raises(ValueError, match="cols: expected"):
        kernel.observed(n, nb, p, *args, cols.astype(np.int32), keep)
    with pytest.raises(ValueError, match="sizes must be >= 0 and <= 2"):
        kernel.observed(-1, nb, p, *args, cols, keep)
    with pytest.raises(TypeError, match="13 arguments"):
        kernel.observed(n, nb, p, *args, cols)
    with pytest.raises(ValueError, match="read-only"):  # a read-only output
        kernel.observed(n, nb, p, *args, cols, np.frombuffer(bytes(8 * n), np.int64))
    idx = np.arange(n, dtype=np.int64)
    outs = [np.empty((2 * n, 2 * n)), np.empty((2 * n, 2)), np.empty((p, 2 * n)), np.empty((p, 2)), np.empty((p, 2))]
    inputs = (*args, a["td"], a["tv"])
    assert kernel.lumped(n, nb, p, idx, cols, *inputs, *outs) in (0, 1)
    with pytest.raises(ValueError, match="idx: index 4 outside 0..3"):
        kernel.lumped(n, nb, p, np.array([4], np.int64), cols, *inputs, *outs)
    with pytest.raises(ValueError, match="a: expected 64 items"):
        kernel.lumped(n, nb, p, idx, cols, *inputs, np.empty((2 * n, 2 * n + 1)), *outs[1:])
    wr, wi = np.array([-1.0, -1.0, -2.0]), np.array([3.0, -3.0, 0.0])  # a pair and a real pole: K = 2
    vr, z, cc, scale = np.eye(3), np.ones((2, 3)), np.ones((p, 3)), np.ones(3)
    w, den, lim0, limx, tg, rk = (np.empty((p * 2, 5)), np.empty((2, 3)), np.empty((p, 2)), np.empty((p, 2)),
                                  np.empty(4), np.empty(2, np.int64))
    kernel.operands(3, p, 2, 2, 0, 1e-10, wr, wi, vr, z, cc, scale, a["td"], a["tv"], w, den, lim0, limx, tg, rk)
    assert sorted(rk.tolist()) == [0, 1] and den[:, 2].tolist() == [1.0, 1.0]
    with pytest.raises(ValueError, match="w: expected 42 items"):  # K = 3 says seven columns, six rows
        kernel.operands(3, p, 2, 3, 0, 1e-10, wr, wi, vr, z, cc, scale, a["td"], a["tv"], w, den, lim0, limx, tg, rk)
    with pytest.raises(ValueError, match="K does not match"):
        kernel.operands(3, p, 2, 1, 0, 1e-10, wr, wi, vr, z, cc, scale, a["td"], a["tv"], np.empty((p * 2, 3)),
                        np.empty((1, 3)), lim0, limx, np.empty(2), np.empty(1, np.int64))
    coef = np.empty((3, n * (n + 2) + p * (n + 2)), complex)
    kernel.check_stack(n, nb, p, cols, a["k"], a["c"], a["m"], a["b0"], a["b1"], a["sd"], a["sv"], a["sa"],
                       a["td"], a["tv"], coef)
    with pytest.raises(ValueError, match="coef: expected .* complex128"):
        kernel.check_stack(n, nb, p, cols, a["k"], a["c"], a["m"], a["b0"], a["b1"], a["sd"], a["sv"], a["sa"],
                           a["td"], a["tv"], coef.real.copy())


@needs_kernel
@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(n=st.integers(0, 6), nb=st.integers(0, 3), p=st.integers(0, 3), lie=st.integers(-3, 3),
       which=st.integers(0, 9), cols=st.lists(st.integers(-2, 4), max_size=4))
def test_the_kernel_never_reads_or_writes_outside_its_buffers(n, nb, p, lie, which, cols):
    # hostile sizes and indices: a ValueError or a result, never a crash (a crash ends the test run)
    a = _arrays(max(n, 1), max(nb, 1), max(p, 1))
    dims = [n, nb, p]
    dims[which % 3] = max(0, dims[which % 3] + lie)
    ca = np.array(cols, np.int64)
    try:
        kernel.observed(*dims, a["m"], a["c"], a["k"], a["b0"], a["b1"], a["sd"], a["sv"], a["sa"], ca,
                        np.empty(max(n, 1), np.int64))
    except ValueError:
        pass
    outs = [np.empty((2 * max(n, 1), 2 * max(n, 1))), np.empty((2 * max(n, 1), len(cols))),
            np.empty((max(p, 1), 2 * max(n, 1))), np.empty((max(p, 1), len(cols))), np.empty((max(p, 1), len(cols)))]
    try:
        kernel.lumped(*dims, np.arange(max(n, 1), dtype=np.int64)[: n + lie if lie < 0 else None], ca,
                      *a.values(), *outs)
    except ValueError:
        pass


def test_without_the_kernel_the_numpy_path_answers(monkeypatch):
    monkeypatch.setattr(compiled_operands, "kernel", None)
    s = network(10, 1)
    out = mixed_outputs(s)
    assert compiled_operands.operands(s, out, [0, 1]) is None
    f = np.geomspace(0.05, 300.0, 400)
    eigen_memo.clear()
    ds = fr.frequency_response(s, None, out, f)
    assert ds.attrs["method"] == "modal" and ds.attrs["modal_basis"] == "state space"
    assert peak_rel(ds.H.values, fr.frequency_response(s, None, out, f, "direct").H.values) < 1e-10
    eigen_memo.clear()


def test_inputs_given_as_forces_keep_the_feedthrough_empty():
    # a force input has no damper: no E column, and the outputs' Td alone
    s = network(6, 5, n_inputs=1)
    forced = _system(s.m, s.c, s.k, np.eye(6)[:, :1], np.zeros((6, 1)), [Input("F", "force")])
    found = compiled_operands.operands(forced, mixed_outputs(forced), [0])
    if found is None:
        pytest.skip("railvib was installed without its C extension")
    nk = found[5].size - np.count_nonzero(found[5] < 0)
    assert found[10].shape == (4, 2 * nk + 1)


@needs_kernel
@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow,
                                                                  HealthCheck.function_scoped_fixture])
@given(n=st.integers(2, 24), seed=st.integers(0, 2**16), n_inputs=st.integers(1, 3),
       damping=st.sampled_from([1.0, 30.0, 400.0]), data=st.data())
def test_the_two_paths_agree_on_random_networks(n, seed, n_inputs, damping, data, monkeypatch):
    # random networks, dampers from light to overdamped (real poles), any input subset in any order,
    # outputs on random DOFs: the compiled operands are the numpy path's to rounding
    s = network(n, seed, min(n_inputs, n))
    s = _system(s.m, s.c * damping, s.k, s.b0, s.b1 * damping, s.inputs)
    names = [i.name for i in s.inputs]
    cols = data.draw(st.permutations(range(len(names))).map(lambda p: list(p)[: max(1, len(p) - 1)]))
    dofs = data.draw(st.lists(st.sampled_from(s.dofs), min_size=1, max_size=4))
    quantity = data.draw(st.sampled_from(["displacement", "velocity", "acceleration"]))
    out = OutputSet.stack([s.dof_output(d, quantity) for d in dofs])
    compiled = compiled_operands.operands(s, out, cols)
    assert compiled is not None
    assert_same_operands(compiled, numpy_operands(s, out, cols, monkeypatch), rtol=1e-12)


def test_a_complex_matrix_is_left_to_the_numpy_path():
    # float64 copies would drop an imaginary part without a word: such a system is not the kernel's
    s = network(6, 1)
    cs = type(s)(s.dofs, s.dof_body, s.dof_motion, s.m.astype(complex), s.c, s.k, s.inputs, s.b0, s.b1)
    assert compiled_operands.operands(cs, mixed_outputs(s), [0, 1]) is None
