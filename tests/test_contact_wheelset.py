"""Validation ladder, rungs 1–3: Klingel, the rigid two-axle bogie, Wickens' restrained wheelset."""

import math

import numpy as np
import pytest
from scipy.optimize import brentq

from railvib.contact import CreepCoefficients, WheelsetContact, wheelset_contact_matrices
from railvib.errors import AnalysisError, ModelError

R0, L0 = 0.43, 0.7465


def _roots(m, c, k):
    n = m.shape[0]
    a = np.block([[np.zeros((n, n)), np.eye(n)], [-np.linalg.solve(m, k), -np.linalg.solve(m, c)]])
    return np.linalg.eigvals(a)


def _wheelset(lam, f=1e7, r0=R0, **kw):
    return WheelsetContact(CreepCoefficients(f, f, 0.0, 0.0), lam, r0, L0, spin=False, gyroscopic=False, **kw)


def _oscillation(roots):
    osc = roots[roots.imag > 1e-6]
    return osc[np.argmin(np.abs(osc.real))]  # the kinematic (least damped) pair


@pytest.mark.parametrize(("lam", "r0", "wavelength"), [(0.05, 0.43, 15.920), (0.10, 0.43, 11.257),
                                                       (0.20, 0.43, 7.960), (0.10, 0.46, 11.643)])
def test_klingel_wavelength_of_free_conical_wheelset(lam, r0, wavelength):
    speed = 350 / 3.6
    c, k, _ = wheelset_contact_matrices(_wheelset(lam, r0=r0), speed)
    m = np.diag([1800.0, 1000.0]) * 1e-9  # m, I → 0 gives the kinematic limit
    root = _oscillation(_roots(m, c, k))
    assert 2 * math.pi * speed / root.imag == pytest.approx(wavelength, abs=2e-3)
    assert abs(root.real) < 1e-6 * root.imag


def test_klingel_solver_check():
    c, k, _ = wheelset_contact_matrices(_wheelset(0.1), 50.0)
    root = _oscillation(_roots(np.diag([1800.0, 1000.0]) * 1e-9, c, k))
    assert root.imag == pytest.approx(27.9075, abs=1e-4)
    assert 8.636 == pytest.approx(350 / 3.6 * math.sqrt(0.1 / (R0 * L0)) / (2 * math.pi), abs=1e-3)


def test_rigid_two_axle_bogie_wavelength():
    """Two wheelsets rigid in a frame at ±b: L_b = L √(1 + b²/l0²) (f11 = f22)."""
    b, lam, speed = 1.25, 0.1, 60.0
    ws = _wheelset(lam)
    c, k, _ = wheelset_contact_matrices(ws, speed)
    cb, kb = np.zeros((2, 2)), np.zeros((2, 2))
    for x in (b, -b):
        t = np.array([[1.0, x], [0.0, 1.0]])  # wheelset (y, ψ) from bogie (y, ψ)
        cb += t.T @ c @ t
        kb += t.T @ k @ t
    root = _oscillation(_roots(np.diag([1.0, 1.0]) * 1e-9, cb, kb))
    assert 2 * math.pi * speed / root.imag == pytest.approx(21.955, abs=2e-3)


def test_wickens_restrained_wheelset_critical_speed():
    m, inertia, ky, kpsi = 1800.0, 1000.0, 5e6, 5e6
    ws = _wheelset(0.15)
    mass = np.diag([m, inertia])

    def least(v):
        c, k, _ = wheelset_contact_matrices(ws, v)
        return _roots(mass, c, k + np.diag([ky, kpsi])).real.max()

    vc = brentq(least, 50, 200, xtol=1e-10)
    assert vc == pytest.approx(92.1943, abs=1e-3)
    c, k, _ = wheelset_contact_matrices(ws, vc)
    roots = _roots(mass, c, k + np.diag([ky, kpsi]))
    assert abs(roots[np.argmax(roots.real)].imag) / (2 * math.pi) == pytest.approx(9.923, abs=1e-3)


def test_spin_and_gravity_terms_and_gyroscopic_antisymmetry():
    cr = CreepCoefficients(1.08e7, 9.73e6, 2.34e4, 71.0)
    ws = WheelsetContact(cr, 0.15, R0, L0, axle_load=137340.0, contact_angle=0.15, contact_angle_parameter=7.0,
                         spin_inertia=76.0)
    k = ws.stiffness()
    kappa = 7.0 / (L0 * R0) - 0.15 * 0.15 / R0**2
    assert k[0, 0] == pytest.approx(137340 * 7 / L0 - 2 * 2.34e4 * kappa)
    assert k[1, 1] == pytest.approx(2 * 2.34e4 - 137340 * L0 * 0.15 + 2 * L0 * 2.34e4 * 0.15 / R0)
    g = ws.gyroscopic_matrix()
    np.testing.assert_allclose(g, -g.T)
    c1, c2 = ws.damping(10.0), ws.damping(20.0)
    np.testing.assert_allclose(c2 - c1, 10.0 * g + ws.creep_damping() * (1 / 20 - 1 / 10))
    _, k, b = wheelset_contact_matrices(ws, 50.0)
    np.testing.assert_allclose(b, k[:, 0])


def test_bad_conicity_and_speed():
    with pytest.raises(ModelError, match=r"wheelsets\.conicity"):
        _wheelset(0.0)
    with pytest.raises(AnalysisError, match="speed"):
        _wheelset(0.1).damping(0.0)
