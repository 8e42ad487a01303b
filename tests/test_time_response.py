"""Time response: exact FOH discretisation against closed forms, lsim, the FRF and the shock spectrum."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.signal

from railvib.analysis.first_order import state_space as _state_space
from railvib.analysis.frequency_response import frequency_response, modal_form
from railvib.analysis.time_response import check_time_step, foh_discretise, time_response
from railvib.core.system import Input, LinearSystem, Output, OutputSet
from railvib.errors import AnalysisError


def _system(m, c, k, b0, b1, inputs) -> LinearSystem:
    n = np.shape(m)[0]
    dofs = tuple(f"mass{i}.z" for i in range(n))
    return LinearSystem(dofs, tuple(f"mass{i}" for i in range(n)), ("bounce",) * n, np.asarray(m, float),
                        np.asarray(c, float), np.asarray(k, float), tuple(inputs), np.asarray(b0, float),
                        np.asarray(b1, float))


def sdof_force(m=2.0, fn=10.0, zeta=0.0) -> LinearSystem:
    k = m * (2 * np.pi * fn) ** 2
    return _system([[m]], [[2 * zeta * np.sqrt(k * m)]], [[k]], [[1.0]], [[0.0]], [Input("F", "force")])


def network(n: int, seed: int, n_inputs: int = 2) -> LinearSystem:
    """Random stable spring–damper network grounded (spring + damper, displacement inputs) at the first masses."""
    rng = np.random.default_rng(seed)
    m = np.diag(rng.uniform(50.0, 5e3, n))
    k, c = np.zeros((n, n)), np.zeros((n, n))
    for i, j in [(i, i + 1) for i in range(n - 1)] + [tuple(rng.choice(n, 2, replace=False)) for _ in range(n // 3)]:
        for mat, v in ((k, rng.uniform(1e5, 1e7)), (c, rng.uniform(1e3, 2e4))):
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


def mixed_outputs(s: LinearSystem) -> OutputSet:
    """Acceleration, displacement, velocity and a ground spring–damper force (with Td and Tv terms)."""
    n, ni = s.n, len(s.inputs)
    sd, sv, td, tv = np.zeros(n), np.zeros(n), np.zeros(ni), np.zeros(ni)
    sd[0], sv[0], td[0], tv[0] = -s.b0[0, 0], -s.b1[0, 0], s.b0[0, 0], s.b1[0, 0]
    return OutputSet.stack([s.dof_output(s.dofs[-1], "acceleration"), s.dof_output(s.dofs[-1], "displacement"),
                            s.dof_output(s.dofs[n // 2], "velocity"),
                            Output("force:ground0", "force", sd, sv, np.zeros(n), td, tv)])


def half_sine_response(t, m, k, zeta, f0, tau):
    """Closed-form displacement of ``m x'' + c x' + k x = f0 sin(πt/τ)`` (0 <= t <= τ, else 0) from rest.

    During the pulse ``x = X sin(Ωt − φ) + e^(−ζω t)(A cos ω_d t + B sin ω_d t)`` with the steady
    amplitude and phase of the harmonic force and ``A, B`` from ``x(0) = x'(0) = 0``; after it, free
    damped vibration from ``x(τ), x'(τ)``.
    """
    wn = np.sqrt(k / m)
    wd = wn * np.sqrt(1 - zeta**2)
    om = np.pi / tau
    r = om / wn
    amp = f0 / k / np.hypot(1 - r**2, 2 * zeta * r)
    phi = np.arctan2(2 * zeta * r, 1 - r**2)
    a = amp * np.sin(phi)
    b = (zeta * wn * a - amp * om * np.cos(phi)) / wd

    def during(s):
        decay = np.exp(-zeta * wn * s)
        x = amp * np.sin(om * s - phi) + decay * (a * np.cos(wd * s) + b * np.sin(wd * s))
        v = amp * om * np.cos(om * s - phi) + decay * ((wd * b - zeta * wn * a) * np.cos(wd * s)
                                                       - (wd * a + zeta * wn * b) * np.sin(wd * s))
        return x, v

    x_tau, v_tau = during(tau)
    s = t - tau
    after = np.exp(-zeta * wn * s) * (x_tau * np.cos(wd * s) + (v_tau + zeta * wn * x_tau) / wd * np.sin(wd * s))
    return np.where(t <= tau, during(t)[0], after)


def half_sine_srs(fn_tau):
    """Undamped maximax absolute-acceleration shock spectrum of a half-sine pulse / its peak (standards.md §4.4)."""
    big_r = 2.0 * np.asarray(fn_tau, float)
    out = np.empty_like(big_r)
    for i, r in enumerate(big_r.flat):
        res = np.pi / 2 if np.isclose(r, 1.0) else 2 * r * abs(np.cos(np.pi * r / 2)) / abs(r**2 - 1)
        pri = 0.0
        if r > 1:
            n = np.arange(1, int(np.floor((r + 1) / 2)) + 1)
            pri = np.max(r / (r - 1) * np.sin(2 * np.pi * n / (r + 1)))
        out.flat[i] = max(res, pri)
    return out


def peak_rel(a, b) -> float:
    return float(np.max(np.abs(a - b)) / np.max(np.abs(b)))


# ---------------------------------------------------------------- closed forms


@pytest.mark.parametrize("zeta", [0.0, 0.05])
@pytest.mark.parametrize("fn_tau", [0.3, 1.2])
def test_half_sine_pulse_matches_closed_form(zeta, fn_tau):
    m, fn, f0 = 2.0, 10.0, 150.0
    s = sdof_force(m, fn, zeta)
    tau = fn_tau / fn
    t = np.arange(0, int(round(0.4 / (tau / 1500))) + 1) * (tau / 1500)  # tau is a sample
    force = np.where(t <= tau, f0 * np.sin(np.pi * np.clip(t, 0, tau) / tau), 0.0)
    ds = time_response(s, OutputSet.stack([s.dof_output("mass0.z")]), t, force[:, None])
    exact = half_sine_response(t, m, s.k[0, 0], zeta, f0, tau)
    assert peak_rel(ds.y.values[:, 0], exact) < 1e-6


def test_free_vibration_from_initial_state():
    s = sdof_force(2.0, 5.0, 0.0)
    wn = 2 * np.pi * 5.0
    t = np.linspace(0.0, 2.0, 801)
    ds = time_response(s, OutputSet.stack([s.dof_output("mass0.z")]), t, np.zeros((t.size, 1)), x0=[1e-3, 0.2])
    np.testing.assert_allclose(ds.y.values[:, 0], 1e-3 * np.cos(wn * t) + 0.2 / wn * np.sin(wn * t), atol=1e-13)


def test_initial_state_with_damper_input_stays_in_equilibrium():
    # base displacement held at w0 through k and c; x0 = [w0, 0] is the equilibrium (checks v = q' - M^-1 B1 w)
    k, c = 4e4, 300.0
    s = _system([[10.0]], [[c]], [[k]], [[k]], [[c]], [Input("base", "displacement")])
    t = np.linspace(0.0, 1.0, 501)
    ds = time_response(s, OutputSet.stack([s.dof_output("mass0.z"), s.dof_output("mass0.z", "velocity")]),
                       t, np.full((t.size, 1), 2e-3), x0=[2e-3, 0.0])
    np.testing.assert_allclose(ds.y.values, np.column_stack([np.full(t.size, 2e-3), np.zeros(t.size)]), atol=1e-15)


def test_zero_input_stays_at_rest():
    s = network(10, 1)
    t = np.arange(2000) * 1e-3
    ds = time_response(s, mixed_outputs(s), t, np.zeros((t.size, 2)))
    assert np.all(ds.y.values == 0.0)


# ---------------------------------------------------------------- against other solutions


def test_harmonic_steady_state_matches_frequency_response():
    s = network(6, 3)
    out = mixed_outputs(s)
    f = 4.0
    om = 2 * np.pi * f
    settle = np.log(1e9) / np.min(-modal_form(s, out).lam.real)  # transients below 1e-9
    dt = 1 / (f * 400)
    t = np.arange(int((settle + 1.0) / dt)) * dt
    amp = np.array([1e-3, 4e-4 * np.exp(0.7j)])
    phase = np.exp(1j * om * t)[:, None]
    ds = time_response(s, out, t, (amp * phase).real, w_dot=(1j * om * amp * phase).real)
    last = t >= t[-1] - 1.0  # the last 4 periods
    basis = np.column_stack([np.cos(om * t[last]), -np.sin(om * t[last])])
    coef = np.linalg.lstsq(basis, ds.y.values[last], rcond=None)[0]
    measured = coef[0] + 1j * coef[1]
    expected = frequency_response(s, None, out, [f]).H.values[:, :, 0] @ amp
    np.testing.assert_allclose(np.abs(measured), np.abs(expected), rtol=1e-4)
    np.testing.assert_allclose(measured, expected, rtol=1e-4)  # amplitude and phase


def test_matches_lsim_and_finer_step():
    s = network(12, 2)
    out = mixed_outputs(s)
    rng = np.random.default_rng(5)
    dt, nt = 2e-3, 1500
    t = np.arange(nt) * dt
    w = rng.normal(size=(nt, 2)) * 1e-3
    y = time_response(s, out, t, w).y.values

    ss = _state_space(s, out, [0, 1])
    _, y_lsim, _ = scipy.signal.lsim(scipy.signal.StateSpace(ss.a, ss.b, ss.c, ss.d), w, t, interp=True)
    y_lsim = y_lsim + np.gradient(w, dt, axis=0) @ ss.e.T
    assert np.max(np.abs(y - y_lsim) / np.abs(y_lsim).max(axis=0)) < 1e-9

    # FOH is exact: the same piecewise-linear input on a 5x finer grid gives the same samples
    fine = 5
    tf = np.arange((nt - 1) * fine + 1) * (dt / fine)
    wf = np.column_stack([np.interp(tf, t, w[:, j]) for j in range(2)])
    yf = time_response(s, out, tf, wf).y.values[::fine]
    assert np.max(np.abs(y - yf) / np.abs(yf).max(axis=0)) < 1e-9


def test_block_size_and_load_cases_do_not_change_the_result():
    s = network(8, 4)
    out = mixed_outputs(s)
    rng = np.random.default_rng(6)
    t = np.arange(997) * 1e-3
    w = rng.normal(size=(t.size, 2, 3))
    x0 = rng.normal(size=(2 * s.n, 3)) * 1e-4
    ref = np.stack([time_response(s, out, t, w[:, :, i], x0=x0[:, i], block_size=1).y.values for i in range(3)], -1)
    for size in (None, 7, 64, 600):
        ds = time_response(s, out, t, w, x0=x0, block_size=size)
        assert ds.y.dims == ("time", "output", "case")
        assert peak_rel(ds.y.values, ref) < 1e-11


def test_shock_response_spectrum_of_half_sine():
    fn_tau = np.array([0.1, 0.2, 0.4, 0.6, 0.8, 1.0, 1.5, 2.0, 3.0, 5.0])
    table = np.array([0.3963, 0.7705, 1.3734, 1.6904, 1.7683, 1.7321, 1.5000, 1.2681, 1.1699, 1.0998])
    np.testing.assert_allclose(half_sine_srs(fn_tau), table, atol=6e-5)  # the formula against §4.4
    assert half_sine_srs(np.linspace(0.05, 5, 400)).max() == pytest.approx(1.768, abs=1e-3)

    m, fn, acc = 1.0, 10.0, 30.0
    k = m * (2 * np.pi * fn) ** 2
    s = _system([[m]], [[0.0]], [[k]], [[k]], [[0.0]], [Input("base", "displacement")])  # undamped, base-driven
    out = OutputSet.stack([s.dof_output("mass0.z", "acceleration")])
    peaks = []
    for ratio in fn_tau:
        tau = ratio / fn
        dt = min(tau, 1 / fn) / 2000
        t = np.arange(int((tau + 1.5 / fn) / dt) + 1) * dt
        om = np.pi / tau
        tc = np.minimum(t, tau)
        base = acc / om * (tc - np.sin(om * tc) / om) + 2 * acc / om * (t - tc)  # ∫∫ half-sine acceleration
        y = time_response(s, out, t, base[:, None]).y.values[:, 0]
        peaks.append(np.max(np.abs(y)) / acc)
    np.testing.assert_allclose(peaks, half_sine_srs(fn_tau), rtol=2e-5)
    np.testing.assert_allclose(peaks, table, atol=6e-5)


# ---------------------------------------------------------------- helpers and errors


def test_foh_discretisation_of_an_integrator():
    # x' = w: with w linear between samples, x[k+1] = x[k] + h (w[k] + w[k+1]) / 2 (trapezoid, exact)
    phi, ga, gb = foh_discretise(np.zeros((1, 1)), np.ones((1, 1)), 0.1)
    np.testing.assert_allclose([phi[0, 0], ga[0, 0], gb[0, 0]], [1.0, 0.05, 0.05], rtol=1e-14)


def test_check_time_step():
    s = sdof_force(2.0, 50.0, 0.02)
    assert check_time_step(s, 1 / 500) == pytest.approx(50.0)
    with pytest.raises(AnalysisError, match=r"dt=0\.01 s gives 2 samples per period of the 50 Hz mode; "
                                            r"expected dt <= 0\.002 s"):
        check_time_step(s, 0.01)
    assert check_time_step(s, 0.01, max_frequency=40.0) == 0.0  # the 50 Hz mode is out of band
    with pytest.raises(AnalysisError, match="samples per period"):
        check_time_step(network(10, 1), 0.05)
    with pytest.raises(AnalysisError, match="time step > 0"):
        check_time_step(s, 0.0)


def test_bad_arguments():
    s = sdof_force()
    out = OutputSet.stack([s.dof_output("mass0.z")])
    t = np.linspace(0, 1, 11)
    with pytest.raises(AnalysisError, match="uniformly"):
        time_response(s, out, np.r_[t[:-1], 1.5], np.zeros((11, 1)))
    with pytest.raises(AnalysisError, match=r"w: shape \(11, 2\)"):
        time_response(s, out, t, np.zeros((11, 2)))
    with pytest.raises(AnalysisError, match="x0"):
        time_response(s, out, t, np.zeros((11, 1)), x0=np.zeros(3))
    with pytest.raises(AnalysisError, match="block_size"):
        time_response(s, out, t, np.zeros((11, 1)), block_size=0)


def test_dataset_labels():
    s = network(5, 8)
    out = mixed_outputs(s)
    t = np.arange(50) * 1e-3
    ds = time_response(s, out, t, np.ones((50, 1)), inputs=["track1"])
    assert ds.y.dims == ("time", "output") and ds.time.attrs["units"] == "s"
    assert list(ds.unit.values) == ["m/s^2", "m", "m/s", "N"]
    assert ds.attrs["hold"].startswith("first-order") and ds.attrs["dt"] == pytest.approx(1e-3)
