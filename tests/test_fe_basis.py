"""ModalData -> core ModalBasis: frames, node matching, x interpolation, centreline, errors."""

import numpy as np
import pytest

from railvib.carbody import beam as analytic
from railvib.core.body import Body
from railvib.errors import SpecError
from railvib.fe.basis import centreline, modal_basis
from railvib.fe.beam import BeamSpec, beam_model
from railvib.fe.modal_data import ModalData
from railvib.fe.model import free_free_modes

L, EI, MASS = 25.0, 4.5e9, 38000.0


def beam_data(n_el=50, n=3):
    model = beam_model(BeamSpec(L, n_el, MASS / L, EI))
    return free_free_modes(model, n).modal_data(model, [f"bending {k + 1}" for k in range(n)])


def test_beam_line_matches_analytic_shapes_and_frequencies():
    data = beam_data()
    basis = modal_basis(data, (L / 2, 0, 0), 0.03, interpolate="x", modal_mass=MASS)
    assert np.allclose(basis.frequencies_hz, analytic.natural_frequencies(MASS, L, EI, 3), rtol=1e-5)
    assert np.allclose(basis.damping_ratio, 0.03) and np.allclose(basis.modal_mass, MASS)
    x = np.array([0.0, 1.3, 7.77, 12.5, 16.25, 24.9])  # between nodes too
    got = np.array([basis.shape(np.array([L / 2 - xi, 0.4, -0.2])) for xi in x])  # (k, 3, n)
    exact = analytic.mode_shapes(x, L, 3)  # ∫φ² = L, modal mass = MASS: the same normalisation
    sign = np.sign(got[0, 2] * exact[0])
    assert np.all(got[:, :2] == 0)
    assert np.max(np.abs(got[:, 2] * sign - exact)) < 1e-3 * np.max(np.abs(exact))


def test_node_matching_and_frames():
    # nodes of a small box, shapes = known fields of the file frame
    xs, ys, zs = np.meshgrid([0.0, 5.0, 10.0], [-1.0, 1.0], [0.0, 2.0], indexing="ij")
    xyz = np.column_stack([xs.ravel(), ys.ravel(), zs.ravel()])
    shapes = np.stack([xyz, 2 * xyz], axis=2)  # u = (x, y, z) in the file frame, mode 2 twice that
    data = ModalData([10.0, 20.0], ["a", "b"], np.arange(10, 10 + len(xyz)), xyz, shapes, [0.01, 0.02])
    cg = np.array([5.0, 0.0, 1.0])
    basis = modal_basis(data, cg, tol=0.01)
    assert np.allclose(basis.damping_ratio, [0.01, 0.02]) and basis.labels == ("a", "b")
    # the node at x = 0 (front end) is 5 m forward of the CG: r_x = +5; its file-frame ux = 0
    r = np.array([5.0, 1.0, 1.0])  # -> file point (0, 1, 2)
    assert np.allclose(basis.shape(r)[:, 0], [-0.0, 1.0, 2.0])
    r = np.array([-5.0, -1.0, -1.0])  # -> (10, -1, 0): body-frame ux is minus the file-frame ux
    assert np.allclose(basis.shape(r), [[-10.0, -20.0], [-1.0, -2.0], [0.0, 0.0]])
    body = Body("carbody", 1.0, np.eye(3), ("z", "ry"), basis)
    assert body.point_map(r).shape == (3, 4)
    with pytest.raises(SpecError, match=r"is 0\.500 m from the nearest modal-data node 1\d, expected <= 0\.01 m"):
        basis.shape(np.array([0.0, 1.5, 1.0]))


def test_centreline_interpolates_across_y():
    # floor nodes at y = ±1 (no node at y = 0), shapes linear in y: the centreline gets the mean
    x = np.linspace(0, 20, 11)
    xyz = np.vstack([np.column_stack([x, np.full(11, s), np.zeros(11)]) for s in (-1.0, 1.0)] +
                    [np.column_stack([x, np.zeros(11), np.full(11, 2.0)])])
    uz = np.concatenate([np.sin(x / 5) * (1 + 0.5 * s) for s in (-1.0, 1.0)] + [np.zeros(11)])
    shapes = np.zeros((33, 3, 1))
    shapes[:, 2, 0] = uz
    line = centreline(ModalData([5.0], ["m"], np.arange(33), xyz, shapes))
    assert line.n_nodes == 11 and np.allclose(line.node_xyz[:, 1:], 0)
    assert np.allclose(line.shapes[:, 2, 0], np.sin(x / 5))
    basis = modal_basis(line, (10.0, 0, 0), interpolate="x")
    assert basis.shape(np.array([10.0 - 7.0, 0, 0]))[2, 0] == pytest.approx(np.sin(7 / 5), abs=2e-3)


def test_bad_input():
    data = beam_data(10, 2)
    basis = modal_basis(data, (L / 2, 0, 0), interpolate="x", tol=0.1)
    with pytest.raises(SpecError, match=r"x=26\.000 m is outside the modal data's x range 0\.000\.\.25\.000"):
        basis.shape(np.array([L / 2 - 26.0, 0, 0]))
    with pytest.raises(SpecError, match="interpolate='y'"):
        modal_basis(data, (L / 2, 0, 0), interpolate="y")
    with pytest.raises(SpecError, match="cg_xyz"):
        modal_basis(data, (1.0, 2.0))
    with pytest.raises(SpecError, match="damping_ratio"):
        modal_basis(data, (0, 0, 0), damping_ratio=-0.5)
    twice = ModalData(data.frequencies_hz, data.labels, [1, 2], [[0, 0, 0], [0, 1, 0]], data.shapes[:2])
    with pytest.raises(SpecError, match="distinct x"):
        modal_basis(twice, (0, 0, 0), interpolate="x")
