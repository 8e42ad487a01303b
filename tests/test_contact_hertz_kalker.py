"""Hertz ellipse and Kalker coefficients against the reference numbers (vehicle3d.md §1.3–1.5)."""

import math

import pytest

from railvib.contact import creep_coefficients, hertz_contact, kalker_coefficients, tread_curvatures
from railvib.errors import ModelError


def test_sphere_on_flat_is_classical_hertz():
    r, e, nu, n = 0.5, 2.1e11, 0.3, 1e4
    h = hertz_contact(n, 1 / (2 * r), 1 / (2 * r), e, nu)
    a_ref = (3 * n * r / (4 * e / (2 * (1 - nu**2)))) ** (1 / 3)
    assert h.a == pytest.approx(a_ref, rel=1e-10) and h.b == pytest.approx(a_ref, rel=1e-10)
    assert h.penetration == pytest.approx(a_ref**2 / r, rel=1e-10)


@pytest.mark.parametrize(("ratio", "expected"), [(0.5, 1.5858), (0.25, 2.5007)])
def test_semi_axis_ratio(ratio, expected):
    h = hertz_contact(1e4, 1.0, ratio)  # A > B: the larger semi-axis lies across (along y)
    assert h.b / h.a == pytest.approx(expected, abs=1e-4)


@pytest.mark.parametrize(("load", "r0", "profile", "ab", "f11", "f22", "f23", "f33"), [
    (68670, 0.43, None, (6.11, 4.81), 1.08e7, 9.73e6, 2.34e4, 71),
    (83385, 0.43, None, (6.52, 5.13), 1.23e7, 1.11e7, 2.84e4, 92),
    (68670, 0.43, -0.5, (5.24, 7.58), 1.28e7, 1.06e7, 2.34e4, 196),
    (68670, 0.46, None, (6.32, 4.75), 1.12e7, 1.01e7, 2.51e4, 72),
    (83385, 0.46, None, (6.74, 5.07), 1.28e7, 1.15e7, 3.04e4, 93),
])
def test_worked_high_speed_wheelset(load, r0, profile, ab, f11, f22, f23, f33):
    h = hertz_contact(load, *tread_curvatures(r0, 0.3, profile), 2.1e11, 0.3)
    assert h.a * 1e3 == pytest.approx(ab[0], abs=0.006) and h.b * 1e3 == pytest.approx(ab[1], abs=0.006)
    c = creep_coefficients(h, 2.1e11, 0.3)
    assert c.f11 == pytest.approx(f11, rel=6e-3)
    assert c.f22 == pytest.approx(f22, rel=6e-3)
    assert c.f23 == pytest.approx(f23, rel=6e-3)
    assert c.f33 == pytest.approx(f33, rel=1.2e-2)


def test_normal_stiffness_range():
    for load in (68670, 83385):
        h = hertz_contact(load, *tread_curvatures(0.43, 0.3))
        assert 1.25e9 < h.stiffness < 1.37e9


@pytest.mark.parametrize(("ratio", "nu", "c11", "c22", "c23"), [
    (1.0, 0.30, 4.300, 3.729, 1.500), (0.5, 0.30, 3.813, 3.036, 0.953),
    (2.0, 0.30, 5.275, 5.020, 2.682), (1.0, 0.28, 4.226, 3.705, 1.488),
])
def test_kalker_interpolation_in_ratio_and_poisson(ratio, nu, c11, c22, c23):
    got = kalker_coefficients(ratio, nu)
    assert got[:3] == pytest.approx((c11, c22, c23), abs=6e-4)


def test_kalker_table_nodes_and_reduction():
    assert kalker_coefficients(0.1, 0.25)[0] == pytest.approx(3.31)
    assert kalker_coefficients(10.0, 0.5)[1] == pytest.approx(16.0)
    h = hertz_contact(68670, *tread_curvatures(0.43, 0.3))
    full, red = creep_coefficients(h), creep_coefficients(h, reduction=0.6)
    assert red.f22 == pytest.approx(0.6 * full.f22)


def test_creep_scaling_with_load():
    """f11 ∝ N^(2/3), f23 ∝ N, f33 ∝ N^(4/3) (reference §1.2)."""
    cur = tread_curvatures(0.43, 0.3)
    c1, c2 = (creep_coefficients(hertz_contact(q, *cur)) for q in (50e3, 100e3))
    assert c2.f11 / c1.f11 == pytest.approx(2 ** (2 / 3), rel=1e-9)
    assert c2.f23 / c1.f23 == pytest.approx(2.0, rel=1e-9)
    assert c2.f33 / c1.f33 == pytest.approx(2 ** (4 / 3), rel=1e-9)


def test_bad_inputs():
    with pytest.raises(ModelError, match="load"):
        hertz_contact(-1.0, 1.0, 1.0)
    with pytest.raises(ModelError, match="reduction"):
        creep_coefficients(hertz_contact(1e4, 1.0, 1.0), reduction=0.0)
    with pytest.raises(ModelError, match="curvatures"):
        tread_curvatures(0.43, math.inf, None)
