"""Guyan and Craig-Bampton reduction on the FE beam (fast) and the Table-2 comparison."""

import numpy as np
import pytest

from railvib.errors import AnalysisError, SpecError
from railvib.fe.beam import BeamSpec, beam_model
from railvib.fe.model import free_free_modes
from railvib.fe.reduction import compare_modes, craig_bampton, guyan, mac, map_points, reduced_modes

L = 25.0
MODEL = beam_model(BeamSpec(L, 48, lambda x: 1600 + 20 * x, 4.0e9, point_masses=((6.0, 2000.0),)))
FULL = free_free_modes(MODEL, 8)
ORIGINAL = FULL.modal_data(MODEL, [f"bending {k + 1}" for k in range(8)])


def interface(n):
    pts = np.column_stack([np.linspace(0, L, n), np.zeros(n), np.zeros(n)])
    return map_points(MODEL, pts)


def errors(reduced, n=4):
    return compare_modes(ORIGINAL, reduced_modes(reduced), n).error_percent


def test_guyan_is_rayleigh_ritz_and_improves_with_more_nodes():
    e = [errors(guyan(MODEL, interface(n))) for n in (7, 13, 25)]
    for err in e:
        assert np.all(err <= 1e-9)  # reduced frequencies >= original
    worst = [np.max(np.abs(err)) for err in e]
    assert worst[0] > worst[1] > worst[2]
    assert worst[2] < 0.1


def test_craig_bampton_improves_with_modes_and_beats_guyan():
    rows = interface(5)
    g = np.abs(errors(guyan(MODEL, rows), 3))
    cb = [np.abs(errors(craig_bampton(MODEL, rows, q), 3)) for q in (2, 6, 12)]
    for err in cb:
        assert np.all(err < g + 1e-12)
    assert np.all(cb[0] >= cb[1] - 1e-10) and np.all(cb[1] >= cb[2] - 1e-10)
    assert np.max(cb[2]) < 0.05 < np.max(g)
    assert np.all(errors(craig_bampton(MODEL, rows, 6), 3) <= 1e-9)


def test_reduced_shapes_mass_normalised_and_mac():
    rows = interface(9)
    red = craig_bampton(MODEL, rows, 10)
    data = reduced_modes(red, 4)
    assert data.shapes.shape == (9, 3, 4) and np.all(data.shapes[:, :2] == 0)
    comp = compare_modes(ORIGINAL, data)
    assert np.all(comp.mac_diagonal > 0.999)
    assert np.array_equal(comp.best_match, np.arange(4))
    assert "bending 1" in comp.table()
    # CB with no fixed modes is Guyan
    g = reduced_modes(guyan(MODEL, rows)).frequencies_hz
    assert np.allclose(reduced_modes(craig_bampton(MODEL, rows, 0)).frequencies_hz, g)


def test_mac_basic():
    a = np.eye(3)
    assert np.allclose(mac(a, 2 * a), np.eye(3))


def test_errors():
    with pytest.raises(SpecError, match=r"is 3\.000 m from the nearest mesh node"):
        map_points(MODEL, [[12.5, 3.0, 0.0]])
    with pytest.raises(SpecError, match="several points"):
        map_points(MODEL, [[0, 0, 0], [0.01, 0, 0]])
    with pytest.raises(AnalysisError):
        reduced_modes(guyan(MODEL, interface(1)))


def test_guyan_after_craig_bampton_reuses_its_condensation_exactly():
    """A Guyan reduction of the same model and boundary after a Craig-Bampton one takes its static part:
    equal to a fresh condensation; another boundary or another model is condensed afresh."""
    from railvib.fe import reduction

    rows = interface(7)
    reduction._LAST_CONDENSED.clear()
    fresh = guyan(MODEL, rows)
    cb = craig_bampton(MODEL, rows, 4)
    again = guyan(MODEL, rows)
    assert reduction._LAST_CONDENSED and cb.fixed_interface_hz.size == 4
    np.testing.assert_allclose(again.stiffness, fresh.stiffness, rtol=1e-12, atol=1e-9 * np.abs(fresh.stiffness).max())
    np.testing.assert_allclose(again.mass, fresh.mass, rtol=1e-12, atol=1e-12 * np.abs(fresh.mass).max())
    np.testing.assert_array_equal(again.stiffness, cb.stiffness[:again.stiffness.shape[0], :again.stiffness.shape[0]])
    other = guyan(MODEL, interface(9))
    assert other.stiffness.shape != again.stiffness.shape
    twin = beam_model(BeamSpec(L, 48, lambda x: 1600 + 20 * x, 4.0e9, point_masses=((6.0, 2000.0),)))
    assert reduction._remembered(twin, reduction._partition(twin, rows)[1]) is None  # another object


def test_craig_bampton_fixed_interface_modes_aside_equal_those_computed_in_process(monkeypatch):
    # the fixed-interface modes come from a forked process where one can be had; without one (no fork)
    # they are computed after the constraint modes on the same factor: the same reduced model
    from railvib.fe import aside

    rows = interface(5)
    forked = craig_bampton(MODEL, rows, 6)
    monkeypatch.setattr(aside, "can_fork", lambda: False)
    here = craig_bampton(MODEL, rows, 6)
    np.testing.assert_allclose(here.fixed_interface_hz, forked.fixed_interface_hz, rtol=1e-10)
    np.testing.assert_allclose(here.stiffness, forked.stiffness, rtol=1e-10, atol=1e-10 * np.abs(here.stiffness).max())
    np.testing.assert_allclose(here.mass, forked.mass, rtol=1e-10, atol=1e-10 * np.abs(here.mass).max())
