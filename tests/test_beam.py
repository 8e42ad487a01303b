"""The free–free Euler–Bernoulli beam against its exact solution."""

import numpy as np
import pytest
from scipy.integrate import quad

from railvib.carbody import beam

L = 25.0


def test_roots_match_characteristic_equation():
    roots = beam.free_free_roots(5)
    np.testing.assert_allclose(roots, [4.730041, 7.853205, 10.995608, 14.137165, 17.278760], atol=2e-6)
    r = beam.free_free_roots(50)
    np.testing.assert_allclose(np.cos(r[:4]) * np.cosh(r[:4]), 1.0, rtol=1e-9)  # ill-conditioned beyond
    np.testing.assert_allclose(np.cos(r) - 1 / np.cosh(r), 0.0, atol=1e-13)
    assert np.all(np.diff(r) > 3.0)
    f = beam.natural_frequencies(38000, L, 4.5e9, 3)
    assert f[1] / f[0] == pytest.approx(2.757, abs=1e-3)
    assert f[2] / f[0] == pytest.approx(5.404, abs=1e-3)


def test_first_shape_values_and_nodes():
    phi = lambda x: beam.mode_shapes(np.array([x]), L, 1)[0, 0]
    assert phi(0.0) == pytest.approx(2.0, abs=1e-9)
    assert phi(L) == pytest.approx(2.0, abs=1e-9)
    assert phi(L / 2) == pytest.approx(-1.21564, abs=1e-5)
    assert abs(phi(0.22416 * L)) < 1e-4
    phi2 = beam.mode_shapes(np.array([0.13211 * L, 0.5 * L, 0.86789 * L]), L, 2)[:, 1]
    np.testing.assert_allclose(phi2, 0.0, atol=1e-4)


@pytest.mark.parametrize("n", [1, 2, 5, 12, 30, 50])
def test_normalisation_and_orthogonality(n):
    # modal mass = beam mass: ∫φ² = L; orthogonal to each other and to the rigid modes 1 and x − L/2
    x = np.linspace(0, L, 40001)
    phi = beam.mode_shapes(x, L, n)
    w = np.full(x.size, x[1] - x[0])
    w[[0, -1]] /= 2
    gram = (phi * w[:, None]).T @ phi / L
    np.testing.assert_allclose(gram[-1, -1], 1.0, rtol=1e-6)
    np.testing.assert_allclose(gram - np.diag(np.diag(gram)), 0.0, atol=1e-6)
    np.testing.assert_allclose(w @ phi / L, 0.0, atol=1e-6)
    np.testing.assert_allclose((w * (x - L / 2)) @ phi / L**2, 0.0, atol=1e-6)
    np.testing.assert_allclose(np.abs(phi[[0, -1], -1]), 2.0, rtol=1e-9)


def test_free_ends_carry_no_moment_or_shear():
    for d in (2, 3):
        ends = beam.mode_shapes(np.array([0.0, L]), L, 6, derivative=d)
        scale = np.abs(beam.mode_shapes(np.linspace(0, L, 101), L, 6, derivative=d)).max(axis=0)
        np.testing.assert_allclose(ends / scale, 0.0, atol=1e-8)


def test_shape_satisfies_beam_equation():
    # φ'''' = β⁴ φ
    x = np.linspace(0.0, L, 7)
    bl = beam.free_free_roots(4)
    np.testing.assert_allclose(beam.mode_shapes(x, L, 4, derivative=4), beam.mode_shapes(x, L, 4) * (bl / L) ** 4,
                               rtol=1e-8, atol=1e-12)


def test_kelvin_voigt_ratio_grows_with_frequency():
    z = beam.kelvin_voigt_damping_ratios(38000, L, 4.5e9, 1e7, 3)
    f = beam.natural_frequencies(38000, L, 4.5e9, 3)
    np.testing.assert_allclose(z / z[0], f / f[0], rtol=1e-12)  # ζ = μ ω / (2E)
    # ζ1 = μI β⁴/(2 ρA ω1)
    beta = 4.730041 / L
    assert z[0] == pytest.approx(1e7 * beta**4 / (2 * 38000 / L * 2 * np.pi * f[0]), rel=1e-5)


def test_quadrature_cross_check_of_mode_mass():
    val, _ = quad(lambda s: beam.mode_shapes(np.array([s]), L, 3)[0, 2] ** 2, 0, L, limit=200)
    assert val == pytest.approx(L, rel=1e-8)


def test_roots_are_the_nearest_numbers_to_scipy_s():
    import math

    from scipy.optimize import brentq

    ref = [brentq(lambda x: math.cos(x) - 1 / math.cosh(x), (n + 0.5) * math.pi - 0.1, (n + 0.5) * math.pi + 0.1,
                  xtol=1e-15, rtol=8.9e-16) for n in range(1, 41)]
    np.testing.assert_allclose(beam.free_free_roots(40), ref, rtol=1e-15, atol=0)
