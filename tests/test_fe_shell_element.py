"""Flat shell element: rigid-body modes, free square plate (Leissa), in-plane bending (membrane)."""

import numpy as np
import pytest
import scipy.sparse.linalg as spla

from railvib.errors import SpecError
from railvib.fe.model import FEModel, free_free_modes
from railvib.fe.shell_element import DOF_NAMES, Material, shell_matrices

STEEL = Material(210e9, 0.3, 7850.0)


def plate(nx, ny, a, b):
    xs, ys = np.linspace(0, a, nx + 1), np.linspace(0, b, ny + 1)
    X, Y = np.meshgrid(xs, ys, indexing="ij")
    nodes = np.column_stack([X.ravel(), Y.ravel(), np.zeros(X.size)])
    idx = np.arange(X.size).reshape(nx + 1, ny + 1)
    quads = np.column_stack([idx[:-1, :-1].ravel(), idx[1:, :-1].ravel(), idx[1:, 1:].ravel(),
                             idx[:-1, 1:].ravel()])
    return nodes, quads


def test_single_distorted_element_has_exactly_six_rigid_modes():
    rot = np.linalg.qr(np.random.default_rng(0).normal(size=(3, 3)))[0]
    xyz = np.array([[0, 0, 0], [1.2, 0.1, 0], [1.0, 0.9, 0], [-0.1, 1.1, 0]]) @ rot.T + 1.0
    k, m = shell_matrices(xyz, [[0, 1, 2, 3]], [0.01], [0.02], [5.0], STEEL)
    ev = np.linalg.eigvalsh(k.toarray())
    assert np.sum(np.abs(ev) < 1e-9 * ev.max()) == 6
    # a rigid rotation about an arbitrary axis costs no energy
    omega = np.array([0.3, -0.2, 0.5])
    u = np.zeros(24)
    for a in range(4):
        u[6 * a:6 * a + 3] = np.cross(omega, xyz[a])
        u[6 * a + 3:6 * a + 6] = omega
    assert np.linalg.norm(k @ u) < 1e-9 * np.linalg.norm(k.toarray()) * np.linalg.norm(u)
    # lumped mass: translations carry (ρt + nsm) A
    area = 0.5 * np.linalg.norm(np.cross(xyz[2] - xyz[0], xyz[3] - xyz[1]))
    assert m.diagonal()[0::6].sum() == pytest.approx((7850 * 0.01 + 5.0) * area)


def test_free_square_plate_matches_leissa():
    a, h, n = 1.0, 0.01, 12
    nodes, quads = plate(n, n, a, a)
    ne = len(quads)
    k, m = shell_matrices(nodes, quads, np.full(ne, h), np.full(ne, h), np.zeros(ne), STEEL)
    model = FEModel(k, m, np.arange(len(nodes)), nodes, DOF_NAMES, 6, a / n)
    f = free_free_modes(model, 3).frequencies_hz
    d = STEEL.youngs_modulus * h**3 / (12 * (1 - 0.3**2))
    lam = 2 * np.pi * f * a**2 * np.sqrt(STEEL.density * h / d)
    assert np.allclose(lam, [13.468, 19.596, 24.270], rtol=0.025)  # Leissa (1969), ν = 0.3


def test_membrane_pure_bending_is_exact_on_rectangles():
    length, depth, t, moment = 10.0, 1.0, 0.02, 1.0e4
    nodes, quads = plate(10, 2, length, depth)
    nodes[:, 1] -= depth / 2
    ne = len(quads)
    k, _ = shell_matrices(nodes, quads, np.full(ne, t), np.full(ne, t), np.zeros(ne), STEEL)
    n = 6 * len(nodes)
    fixed = [6 * i + j for i in range(len(nodes)) for j in (2, 3, 4)]  # out-of-plane DOFs
    root = np.flatnonzero(nodes[:, 0] == 0)
    fixed += [6 * i for i in root] + [6 * root[np.argmin(np.abs(nodes[root, 1]))] + 1]
    tip = np.flatnonzero(nodes[:, 0] == length)
    inertia = t * depth**3 / 12
    f = np.zeros(n)
    sigma = moment * (depth / 2) / inertia * t  # edge traction per length at the fibre
    ys = nodes[tip, 1]
    f[6 * tip] = -sigma * np.array([1 / 6, 0.0, -1 / 6])[np.argsort(np.argsort(ys))] * depth / 2 * 2
    free = np.setdiff1d(np.arange(n), fixed)
    u = np.zeros(n)
    u[free] = spla.spsolve(k[free][:, free].tocsc(), f[free])
    expected = moment * length**2 / (2 * STEEL.youngs_modulus * inertia)
    assert np.mean(np.abs(u[6 * tip + 1])) == pytest.approx(expected, rel=0.01)


def test_bad_inputs():
    with pytest.raises(SpecError, match="poisson_ratio"):
        Material(70e9, 0.6)
    xyz = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0]], float)  # bow-tie
    with pytest.raises(SpecError, match="non-positive area"):
        shell_matrices(xyz, [[0, 1, 2, 3]], [0.01], [0.01], [0.0], STEEL)
