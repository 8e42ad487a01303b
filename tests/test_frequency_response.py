"""Frequency response: modal against direct, and both against analytic oracles (standards.md §4)."""

from __future__ import annotations

import numpy as np
import pytest

import railvib.analysis.frequency_response as fr
from railvib.analysis import compiled_operands, eigen_memo, first_order
from railvib.analysis.frequency_response import frequency_response, modal_form
from railvib.core.system import Input, LinearSystem, Output, OutputSet
from railvib.errors import AnalysisError, ModelError


def _system(m, c, k, b0, b1, inputs) -> LinearSystem:
    n = np.shape(m)[0]
    dofs = tuple(f"mass{i}.z" for i in range(n))
    return LinearSystem(dofs, tuple(f"mass{i}" for i in range(n)), ("bounce",) * n, np.asarray(m, float),
                        np.asarray(c, float), np.asarray(k, float), tuple(inputs), np.asarray(b0, float),
                        np.asarray(b1, float))


def sdof_force(m=10.0, k=4e4, zeta=0.1) -> LinearSystem:
    c = 2 * zeta * np.sqrt(k * m)
    return _system([[m]], [[c]], [[k]], [[1.0]], [[0.0]], [Input("F", "force")])


def sdof_base(m=10.0, k=4e4, zeta=0.1) -> LinearSystem:
    c = 2 * zeta * np.sqrt(k * m)
    return _system([[m]], [[c]], [[k]], [[k]], [[c]], [Input("base", "displacement")])


def two_stage(m1=100.0, k1=4e5, c1=200.0, m2=500.0, k2=2e5, c2=500.0) -> LinearSystem:
    """Base y -> (k1, c1) -> m1 -> (k2, c2) -> m2 (standards.md §4.3)."""
    m = np.diag([m1, m2])
    k = np.array([[k1 + k2, -k2], [-k2, k2]])
    c = np.array([[c1 + c2, -c2], [-c2, c2]])
    return _system(m, c, k, [[k1], [0.0]], [[c1], [0.0]], [Input("base", "displacement")])


def network(n: int, seed: int, n_inputs: int = 2, extra_links: int | None = None) -> LinearSystem:
    """Random, stable spring–damper network grounded through the first ``n_inputs`` masses."""
    rng = np.random.default_rng(seed)
    m = np.diag(rng.uniform(50.0, 5e4, n))
    k, c = np.zeros((n, n)), np.zeros((n, n))
    links = [(i, i + 1) for i in range(n - 1)]
    links += [tuple(rng.choice(n, 2, replace=False)) for _ in range(n // 3 if extra_links is None else extra_links)]
    for i, j in links:
        for mat, v in ((k, rng.uniform(1e5, 1e8)), (c, rng.uniform(1e2, 5e4))):
            mat[[i, j], [i, j]] += v
            mat[i, j] -= v
            mat[j, i] -= v
    b0, b1 = np.zeros((n, n_inputs)), np.zeros((n, n_inputs))
    for j in range(n_inputs):
        kg, cg = rng.uniform(1e6, 1e7), rng.uniform(1e3, 1e4)
        k[j, j] += kg
        c[j, j] += cg
        b0[j, j], b1[j, j] = kg, cg
    return _system(m, c, k, b0, b1, [Input(f"track{j}", "displacement") for j in range(n_inputs)])


def full_mass(s: LinearSystem, seed: int = 0) -> LinearSystem:
    """``s`` in the coordinates ``q = T q'`` of a random, well-conditioned ``T``: the same modes with a full
    mass matrix (as an FE carbody reduced by Guyan or Craig–Bampton has)."""
    n = s.n
    t = np.eye(n) + 0.3 * np.random.default_rng(seed).normal(size=(n, n)) / np.sqrt(n)
    return _system(t.T @ s.m @ t, t.T @ s.c @ t, t.T @ s.k @ t, t.T @ s.b0, t.T @ s.b1, s.inputs)


def mixed_outputs(s: LinearSystem) -> OutputSet:
    """Displacement, velocity, acceleration and a ground force with input (Td, Tv) terms."""
    n, ni = s.n, len(s.inputs)
    kg, cg = s.b0[0, 0], s.b1[0, 0]
    sd, sv = np.zeros(n), np.zeros(n)
    sd[0], sv[0] = -kg, -cg
    td, tv = np.zeros(ni), np.zeros(ni)
    td[0], tv[0] = kg, cg
    force = Output("force:ground0", "force", sd, sv, np.zeros(n), td, tv)
    return OutputSet.stack([s.dof_output(s.dofs[-1], "acceleration"), s.dof_output(s.dofs[-1], "displacement"),
                            s.dof_output(s.dofs[n // 2], "velocity"), force])


def peak_rel(a: np.ndarray, b: np.ndarray) -> float:
    """Largest |a - b| relative to each (output, input) pair's peak |b| over frequency."""
    return float(np.max(np.abs(a - b) / np.abs(b).max(axis=-1, keepdims=True)))


# ---------------------------------------------------------------- analytic oracles


@pytest.mark.parametrize("method", ["modal", "direct"])
def test_sdof_receptance_and_transmissibility(method):
    m, k, zeta = 10.0, 4e4, 0.1
    fn = np.sqrt(k / m) / (2 * np.pi)
    r = np.array([0.1, 0.5, 1.0, np.sqrt(2.0), 2.0, 3.0, 5.0])
    s = sdof_force(m, k, zeta)
    h = frequency_response(s, None, OutputSet.stack([s.dof_output("mass0.z")]), r * fn, method).H.values[0, 0]
    np.testing.assert_allclose(h, 1 / (k * (1 - r**2 + 2j * zeta * r)), rtol=1e-10)

    b = sdof_base(m, k, zeta)
    t = frequency_response(b, ["base"], OutputSet.stack([b.dof_output("mass0.z")]), r * fn, method).H.values[0, 0]
    mag = np.sqrt((1 + (2 * zeta * r) ** 2) / ((1 - r**2) ** 2 + (2 * zeta * r) ** 2))
    np.testing.assert_allclose(np.abs(t), mag, rtol=1e-10)
    # the phase lag of standards.md §4.1
    np.testing.assert_allclose(-np.angle(t), np.arctan2(2 * zeta * r**3, 1 - r**2 + 4 * zeta**2 * r**2), atol=1e-10)
    np.testing.assert_allclose(np.abs(t[3]), 1.0, rtol=1e-12)  # T(sqrt 2) = 1
    np.testing.assert_allclose([np.abs(t[i]) for i in (1, 2, 4, 5, 6)],
                               [1.3282, 5.0990, 0.3559, 0.1454, 0.0589], atol=6e-5)  # check values (zeta 0.1)


@pytest.mark.parametrize("method", ["modal", "direct"])
def test_two_stage_transmissibility(method):
    s = two_stage()
    f = np.array([0.5, 2.0, 5.0, 10.0, 20.0])
    ds = frequency_response(s, None, OutputSet.stack([s.dof_output("mass0.z"), s.dof_output("mass1.z")]), f, method)
    w = 2 * np.pi * f
    z1, z2 = 4e5 + 1j * w * 200.0, 2e5 + 1j * w * 500.0
    x2 = z1 * z2 / ((z1 + z2 - w**2 * 100.0) * (z2 - w**2 * 500.0) - z2**2)
    x1 = x2 * (z2 - w**2 * 500.0) / z2
    np.testing.assert_allclose(ds.H.sel(output="displacement:mass1.z", input="base").values, x2, rtol=1e-10)
    np.testing.assert_allclose(ds.H.sel(output="displacement:mass0.z", input="base").values, x1, rtol=1e-10)
    np.testing.assert_allclose(np.abs(x2), [1.04103, 2.60051, 0.428526, 0.196133, 0.0111546], rtol=5e-6)


# ---------------------------------------------------------------- modal against direct


@pytest.mark.parametrize("mass", ["diagonal", "full"])
@pytest.mark.parametrize("n, seed", [(2, 0), (10, 1), (30, 2), (100, 3)])
def test_modal_matches_direct(n, seed, mass):
    # a diagonal mass matrix: the balanced state space; a full one: the scaled undamped modal state,
    # whose eigenvectors stay near unitary (condition below 100 with masses 50 kg - 50 t, springs 1e5 - 1e8)
    s = network(n, seed) if mass == "diagonal" else full_mass(network(n, seed), seed)
    out = mixed_outputs(s)
    f = np.geomspace(0.05, 300.0, 400)
    dm = frequency_response(s, None, out, f, "modal")
    dd = frequency_response(s, None, out, f, "direct")
    assert dm.attrs["method"] == "modal"
    assert dm.attrs["modal_basis"] == ("state space" if mass == "diagonal" else "undamped modes")
    assert dm.attrs["eigenvector_condition"] < (1e4 if mass == "diagonal" else 100)
    assert peak_rel(dm.H.values, dd.H.values) < 1e-8
    assert dd.attrs["method"] == "direct"


@pytest.mark.parametrize("n, seed, tol", [(10, 1, 1e-11), (30, 2, 1e-10), (100, 3, 1e-9)])
def test_the_balanced_state_space_of_a_diagonal_mass_is_as_accurate_as_the_undamped_modes(n, seed, tol, monkeypatch):
    # the reason a diagonal mass matrix skips the undamped modes: the balanced state space is no less
    # accurate (measured: 1.1e-12, 5.0e-12, 7.5e-11 against 1.0e-11, 1.2e-10, 3.1e-10 of the peak)
    s = network(n, seed)
    out = mixed_outputs(s)
    f = np.geomspace(0.05, 300.0, 400)
    dd = frequency_response(s, None, out, f, "direct").H.values
    eigen_memo.clear()
    lumped = frequency_response(s, None, out, f)
    monkeypatch.setattr(first_order, "lumped", lambda *arrays: None)
    monkeypatch.setattr(compiled_operands, "kernel", None)  # the compiled stage is lumped systems' too
    eigen_memo.clear()
    undamped = frequency_response(s, None, out, f)
    assert (lumped.attrs["modal_basis"], undamped.attrs["modal_basis"]) == ("state space", "undamped modes")
    assert peak_rel(lumped.H.values, dd) < tol
    assert peak_rel(lumped.H.values, dd) <= 2 * peak_rel(undamped.H.values, dd)
    eigen_memo.clear()


def test_chain_of_masses_modal_matches_direct():
    n = 12
    m = np.diag(np.full(n, 200.0))
    k = 2e6 * (2 * np.eye(n) - np.eye(n, k=1) - np.eye(n, k=-1))
    c = 4e2 * (2 * np.eye(n) - np.eye(n, k=1) - np.eye(n, k=-1))
    k[-1, -1] = 2e6
    c[-1, -1] = 4e2
    b0, b1 = np.zeros((n, 1)), np.zeros((n, 1))
    b0[0, 0], b1[0, 0] = 2e6, 4e2
    s = _system(m, c, k, b0, b1, [Input("base", "displacement")])
    out = OutputSet.stack([s.dof_output(d, "acceleration") for d in s.dofs])
    f = np.linspace(0.1, 40.0, 800)
    dm, dd = (frequency_response(s, None, out, f, meth).H.values for meth in ("modal", "direct"))
    assert peak_rel(dm, dd) < 1e-8


def test_non_symmetric_system_uses_state_space_modes():
    s0 = network(20, 5)
    rng = np.random.default_rng(7)
    g = rng.normal(size=(20, 20)) * 1e3
    s = _system(s0.m, s0.c + (g - g.T), s0.k + 1e3 * rng.normal(size=(20, 20)), s0.b0, s0.b1, s0.inputs)
    out = mixed_outputs(s)
    f = np.geomspace(0.1, 200.0, 300)
    dm = frequency_response(s, None, out, f, "modal")
    assert dm.attrs["modal_basis"] == "state space" and dm.attrs["method"] == "modal"
    assert peak_rel(dm.H.values, frequency_response(s, None, out, f, "direct").H.values) < 1e-8


def test_rigid_body_mode():
    # two free masses joined by a spring, no damping: a rigid-body mode at 0 Hz
    s = _system(np.diag([1.0, 2.0]), np.zeros((2, 2)), [[1e4, -1e4], [-1e4, 1e4]], [[1.0], [0.0]], [[0.0], [0.0]],
                [Input("F", "force")])
    out = OutputSet.stack([s.dof_output("mass1.z", "acceleration")])
    f = np.linspace(1.0, 50.0, 50)
    w = 2 * np.pi * f
    # accelerance of mass 2 to a force on mass 1: -w^2 k / (-w^2 (m1 m2 (-w^2) + k (m1 + m2)))
    expected = -(w**2) * 1e4 / (-(w**2) * (-2.0 * w**2 + 3e4))
    for method in ("modal", "direct"):
        np.testing.assert_allclose(frequency_response(s, None, out, f, method).H.values[0, 0], expected, rtol=1e-10)


def test_fallback_to_direct_is_reported(monkeypatch):
    s = network(8, 4)
    out = mixed_outputs(s)
    f = np.linspace(0.5, 50.0, 40)
    ref = frequency_response(s, None, out, f, "direct").H.values
    monkeypatch.setattr(fr, "MODAL_MAX_CONDITION", 0.5)  # any eigenvector matrix is "ill-conditioned"
    ds = frequency_response(s, None, out, f)
    assert ds.attrs["method"] == "direct" and "condition number" in ds.attrs["fallback"]
    np.testing.assert_array_equal(ds.H.values, ref)
    monkeypatch.setattr(fr, "MODAL_MAX_CONDITION", 1e8)
    monkeypatch.setattr(fr, "MODAL_RTOL", -1.0)  # any discrepancy at the check frequencies is too large
    ds = frequency_response(s, None, out, f)
    assert ds.attrs["method"] == "direct" and "differ" in ds.attrs["fallback"]
    np.testing.assert_array_equal(ds.H.values, ref)


# ---------------------------------------------------------------- labelled result and errors


def test_dataset_labels_units_and_input_selection():
    s = network(6, 11, n_inputs=2)
    out = mixed_outputs(s)
    f = np.array([1.0, 2.0, 5.0])
    ds = frequency_response(s, ["track1"], out, f)
    assert ds.H.dims == ("output", "input", "frequency") and ds.H.dtype == complex
    assert list(ds.input.values) == ["track1"] and ds.frequency.attrs["units"] == "Hz"
    assert ds.unit.sel(output="force:ground0", input="track1").item() == "N/m"
    assert ds.unit.sel(output="acceleration:mass5.z", input="track1").item() == "m/s^2/m"
    np.testing.assert_allclose(ds.omega.values, 2 * np.pi * f)
    full = frequency_response(s, None, out, f)
    np.testing.assert_allclose(ds.H.values[:, 0], full.H.sel(input="track1").values, rtol=1e-12)


def test_bad_arguments():
    s = sdof_force()
    out = OutputSet.stack([s.dof_output("mass0.z")])
    with pytest.raises(AnalysisError, match="method"):
        frequency_response(s, None, out, [1.0], "fast")
    with pytest.raises(AnalysisError, match="freq"):
        frequency_response(s, None, out, [-1.0, 2.0])
    with pytest.raises(AnalysisError, match="freq"):
        frequency_response(s, None, out, np.ones((2, 2)))
    with pytest.raises(ModelError, match="input 'nope'"):
        frequency_response(s, ["nope"], out, [1.0])
    with pytest.raises(AnalysisError, match="one string"):
        frequency_response(s, "F", out, [1.0])
    wrong = OutputSet.stack([two_stage().dof_output("mass0.z")])
    with pytest.raises(AnalysisError, match="outputs.sd"):
        frequency_response(s, None, wrong, [1.0])


def test_modal_form_eigenvalues_match_damped_sdof():
    m, k, zeta = 10.0, 4e4, 0.05
    s = sdof_force(m, k, zeta)
    form = modal_form(s, OutputSet.stack([s.dof_output("mass0.z")]))
    wn = np.sqrt(k / m)
    expected = wn * (-zeta + 1j * np.sqrt(1 - zeta**2))
    np.testing.assert_allclose(np.sort_complex(form.lam), np.sort_complex([expected, expected.conj()]), rtol=1e-12)


# ---------------------------------------------------------------- the modal check


@pytest.mark.parametrize("zeta", [1.0, 1.0 + 1e-12, 1.0 - 1e-12, 1.0 + 1e-9])
def test_critically_and_nearly_critically_damped_oscillator(zeta):
    # ζ = 1 is a defective double pole: the eigenvectors are nearly parallel, the modal sum loses
    # digits, and either the condition number or the check at the resonance sends it to direct solves
    m, k = 10.0, 4e4
    s = sdof_force(m, k, zeta)
    out = OutputSet.stack([s.dof_output("mass0.z"), s.dof_output("mass0.z", "acceleration")])
    f = np.geomspace(0.1, 300.0, 400)
    w = 2 * np.pi * f
    x = 1 / (k - w**2 * m + 1j * w * 2 * zeta * np.sqrt(k * m))
    ds = frequency_response(s, None, out, f)
    assert modal_form(s, out).condition > 1e4  # nearly defective, and the estimate says so
    if ds.attrs["method"] == "modal":
        assert ds.attrs["modal_check_discrepancy"] <= fr.MODAL_RTOL
    else:
        assert "fallback" in ds.attrs
    assert peak_rel(ds.H.values, np.stack([x, -(w**2) * x])[:, None, :]) < 2 * fr.MODAL_RTOL


def test_a_wrong_modal_sum_falls_back_to_direct_solves(monkeypatch):
    s = network(8, 3)
    out = mixed_outputs(s)
    f = np.geomspace(0.05, 300.0, 400)
    ref = frequency_response(s, None, out, f, "direct").H.values
    right = fr.modal_sum.weights

    def residues_off(lk, lc, zc, d, e):
        return right(lk, lc.real * (1 + 1e-4) + 1j * lc.imag, zc, d, e)

    monkeypatch.setattr(fr.modal_sum, "weights", residues_off)
    monkeypatch.setattr(compiled_operands, "kernel", None)  # the weights of the numpy path
    eigen_memo.clear()
    ds = frequency_response(s, None, out, f)
    assert ds.attrs["method"] == "direct" and "differ" in ds.attrs["fallback"]
    np.testing.assert_array_equal(ds.H.values, ref)
    # a pole off by 1e-6 of its value moves the response at its resonance by ~1e-6 times its
    # quality factor: the check samples the resonances, so no wrong sum is returned
    for pole in range(s.n):
        def pole_off(lk, lc, zc, d, e, pole=pole):
            lk = lk.copy()
            lk[pole] *= 1 + 1e-6
            return right(lk, lc, zc, d, e)

        monkeypatch.setattr(fr.modal_sum, "weights", pole_off)
        eigen_memo.clear()
        ds = frequency_response(s, None, out, f)
        assert ds.attrs["method"] == "direct" or peak_rel(ds.H.values, ref) <= fr.MODAL_RTOL
    eigen_memo.clear()


def test_a_grid_in_any_order():
    s = network(10, 1)
    out = mixed_outputs(s)
    f = np.geomspace(0.05, 300.0, 400)
    shuffled = np.random.default_rng(3).permutation(f.size)
    ds = frequency_response(s, None, out, f[shuffled])
    assert ds.attrs["method"] == "modal"
    np.testing.assert_allclose(ds.H.values, frequency_response(s, None, out, f).H.values[..., shuffled],
                               rtol=0, atol=1e-12 * np.abs(ds.H.values).max())


def test_the_check_frequencies_are_the_grid_points_nearest_the_most_sensitive_resonances():
    from railvib.analysis import modal_check

    s = network(10, 1)
    scale = fr._modal_operands(s, mixed_outputs(s), [0, 1])[2:10]
    targets, ranked = scale[4], scale[5]  # the kept poles' Im λ then |λ|; the poles, most sensitive first
    omega = 2 * np.pi * np.geomspace(0.05, 300.0, 400)
    idx, sub = modal_check.check_points(omega, targets, ranked)
    expected = [0, omega.size - 1]  # the grid's ends, then the nearest point to each ranked resonance
    for kk in ranked:
        if omega[0] <= targets[kk] <= omega[-1] and len(expected) < 6:
            j = int(np.argmin(np.abs(omega - targets[kk])))
            expected += [j] if j not in expected else []
    assert idx.tolist() == expected and len(expected) == 6
    near = np.searchsorted(omega, targets)  # the peak's samples: both grid neighbours of every target
    assert sub[:6].tolist() == expected
    assert sub[6:].tolist() == np.clip(np.concatenate((near - 1, near)), 0, omega.size - 1).tolist()
    # a shuffled grid gives the same frequencies (its own first and last aside)
    perm = np.random.default_rng(2).permutation(omega.size)
    idx2, sub2 = modal_check.check_points(omega[perm], targets, ranked)
    np.testing.assert_array_equal(omega[perm][idx2[2:]], omega[idx[2:]])
    np.testing.assert_array_equal(omega[perm][sub2[6:]], omega[sub[6:]])
    assert idx2[:2].tolist() == [0, omega.size - 1]
    # a grid of six frequencies or fewer is checked everywhere
    assert modal_check.check_points(omega[:5], targets, ranked)[0].tolist() == [0, 1, 2, 3, 4]


@pytest.mark.parametrize("kind", ["lumped", "full mass", "non-symmetric full mass"])
def test_modal_factors_from_the_real_eigenvectors(kind):
    s = network(12, 4) if kind == "lumped" else full_mass(network(12, 4), 4)
    if kind.startswith("non-symmetric"):
        g = np.random.default_rng(5).normal(size=(12, 12)) * 1e3  # gyroscopic damping, circulatory stiffness
        s = _system(s.m, s.c + (g - g.T), s.k + g, s.b0, s.b1, s.inputs)
    form = modal_form(s, mixed_outputs(s))
    assert form.basis == ("undamped modes" if kind == "full mass" else "state space")
    np.testing.assert_allclose(form.a @ form.vectors, form.vectors * form.lam, atol=1e-9 * np.abs(form.a).max())
    np.testing.assert_allclose(form.vectors @ form.right, form.b, atol=1e-12 * np.abs(form.b).max())
    np.testing.assert_allclose(form.left, form.c @ form.vectors, rtol=1e-14, atol=0)
    # the condition estimate of the real eigenvectors [Re v, Im v] tracks the complex ones' to a
    # factor √2 (2-norm) and n (1-norm estimate)
    exact = np.linalg.cond(form.vectors)
    n = form.lam.size
    assert exact / (2 * n) <= form.condition <= 2 * n * exact


def test_the_modal_sum_runs_on_the_parts_inputs_reach_and_outputs_read(monkeypatch):
    from railvib.models.build import system as build_system

    system = build_system("emu-trailer", plane="vertical")
    out = system.output_set(["acceleration:carbody@12.5", "acceleration:transformer", "force:cooling-unit.mounts"])
    cols = list(range(len(system.inputs)))
    kept = fr._observed_part(system, out, cols)
    # the secondary suspension acts at the bogie centre: bogie pitch is a part of its own, read by no output
    assert set(system.dofs) - {system.dofs[i] for i in kept} == {"bogie1.ry", "bogie2.ry"}
    f = np.geomspace(0.5, 100.0, 800)
    eigen_memo.clear()
    h = fr.frf_array(system, None, out, f)
    direct = fr.frf_array(system, None, out, f, method="direct")
    peak = np.abs(direct).max(axis=2, keepdims=True)
    assert np.abs(h - direct).max() / peak.max() < 1e-10
    assert (np.abs(h - direct) / peak).max() < 1e-9
    eigen_memo.clear()
    monkeypatch.setattr(fr, "_observed_part", lambda s, o, c: None)  # every DOF: the same numbers
    monkeypatch.setattr(fr.coupling, "PART_MAX_DOFS", 1)  # ... on the compiled stage too
    whole = fr.frf_array(system, None, out, f)
    assert (np.abs(h - whole) / peak).max() < 1e-12
    monkeypatch.setattr(compiled_operands, "kernel", None)
    eigen_memo.clear()
    assert (np.abs(fr.frf_array(system, None, out, f) - whole) / peak).max() < 1e-12
    eigen_memo.clear()


def test_a_non_finite_matrix_never_reaches_lapack_balancing(capfd):
    # dgebal prints "On entry to DGEBAL parameter number 3 had an illegal value" for NaN entries
    s = network(6, 1)
    k = s.k.copy()
    k[1, 1] = np.nan
    bad = _system(s.m, s.c, k, s.b0, s.b1, s.inputs)
    eigen_memo.clear()
    with pytest.raises(ValueError, match="infs or NaNs"):  # the general state space's balancing refuses it
        fr.frf_array(bad, None, mixed_outputs(bad), np.linspace(0.1, 50.0, 50))
    captured = capfd.readouterr()
    assert "DGEBAL" not in captured.out + captured.err
