"""Kalker's linear creep coefficients C11, C22, C23, C33 and the creep coefficients f_ij.

Table: Kalker 1990 Table E.3 (C11–C23 as in CONTACT's ``linrol``; C33 recalled, unverified — see
reference §1.3), rows g = a/b = 0.1 … 1 then b/a = 0.9 … 0.1, columns ν = 0, 0.25, 0.5.
Interpolation as CONTACT does: linear in g at fixed ν (in a/b for a ≤ b, in b/a for a ≥ b), then a
quadratic in ν through the three columns fitted to 1/C. Outside 0.1 ≤ a/b ≤ 10 the end rows are
used (clamped; CONTACT switches to slender-ellipse asymptotes there).

Creep coefficients (reference §1.2), with G = E/(2(1+ν)) and a reduction factor for contamination::

    f11 = G a b C11,  f22 = G a b C22,  f23 = G (ab)^1.5 C23,  f33 = G (ab)² C33
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from railvib.contact.hertz import HertzContact
from railvib.errors import ModelError

_NU = np.array([0.0, 0.25, 0.5])
# g, then (C11 x3, C22 x3, C23 x3, C33 x3); the first 10 rows are a/b, the last 9 are b/a
_TABLE = np.array([
    [0.1, 2.51, 3.31, 4.85, 2.51, 2.52, 2.53, .334, .473, .731, 6.42, 8.28, 11.7],
    [0.2, 2.59, 3.37, 4.81, 2.59, 2.63, 2.66, .483, .603, .809, 3.46, 4.27, 5.66],
    [0.3, 2.68, 3.44, 4.80, 2.68, 2.75, 2.81, .607, .715, .889, 2.49, 2.96, 3.72],
    [0.4, 2.78, 3.53, 4.82, 2.78, 2.88, 2.98, .720, .823, .977, 2.02, 2.32, 2.77],
    [0.5, 2.88, 3.62, 4.83, 2.88, 3.01, 3.14, .827, .929, 1.07, 1.74, 1.93, 2.22],
    [0.6, 2.98, 3.72, 4.91, 2.98, 3.14, 3.31, .930, 1.03, 1.18, 1.56, 1.68, 1.86],
    [0.7, 3.09, 3.81, 4.97, 3.09, 3.28, 3.48, 1.03, 1.14, 1.29, 1.43, 1.50, 1.60],
    [0.8, 3.19, 3.91, 5.05, 3.19, 3.41, 3.65, 1.13, 1.25, 1.40, 1.34, 1.37, 1.42],
    [0.9, 3.29, 4.01, 5.12, 3.29, 3.54, 3.82, 1.23, 1.36, 1.51, 1.27, 1.27, 1.27],
    [1.0, 3.40, 4.12, 5.20, 3.40, 3.67, 3.98, 1.33, 1.47, 1.63, 1.21, 1.19, 1.16],
    [0.9, 3.51, 4.22, 5.30, 3.51, 3.81, 4.16, 1.44, 1.59, 1.77, 1.16, 1.11, 1.06],
    [0.8, 3.65, 4.36, 5.42, 3.65, 3.99, 4.39, 1.58, 1.75, 1.94, 1.10, 1.04, .954],
    [0.7, 3.82, 4.54, 5.58, 3.82, 4.21, 4.67, 1.76, 1.95, 2.18, 1.05, .965, .852],
    [0.6, 4.06, 4.78, 5.80, 4.06, 4.50, 5.04, 2.01, 2.23, 2.50, 1.01, .892, .751],
    [0.5, 4.37, 5.10, 6.11, 4.37, 4.90, 5.56, 2.35, 2.62, 2.96, .958, .819, .650],
    [0.4, 4.84, 5.57, 6.57, 4.84, 5.48, 6.31, 2.88, 3.24, 3.70, .912, .747, .549],
    [0.3, 5.57, 6.34, 7.34, 5.57, 6.40, 7.51, 3.79, 4.32, 5.01, .868, .674, .446],
    [0.2, 6.96, 7.78, 8.82, 6.96, 8.14, 9.79, 5.72, 6.63, 7.89, .828, .601, .341],
    [0.1, 10.7, 11.7, 12.9, 10.7, 12.8, 16.0, 12.2, 14.6, 18.0, .795, .526, .228],
])
# one monotone abscissa for all 19 rows: s = a/b for a ≤ b, s = 2 − b/a for a ≥ b (1 … 1.9)
_S = np.concatenate([_TABLE[:10, 0], 2.0 - _TABLE[10:, 0]])


def _abscissa(ratio: float) -> float:
    s = ratio if ratio <= 1.0 else 2.0 - 1.0 / ratio
    return float(np.clip(s, _S[0], _S[-1]))


def _quadratic_through(nu: float, y: np.ndarray) -> float:
    """Lagrange quadratic through (0, .25, .5) evaluated at nu."""
    x0, x1, x2 = _NU
    l0 = (nu - x1) * (nu - x2) / ((x0 - x1) * (x0 - x2))
    l1 = (nu - x0) * (nu - x2) / ((x1 - x0) * (x1 - x2))
    l2 = (nu - x0) * (nu - x1) / ((x2 - x0) * (x2 - x1))
    return float(l0 * y[0] + l1 * y[1] + l2 * y[2])


def kalker_coefficients(ratio: float, poisson_ratio: float) -> tuple[float, float, float, float]:
    """(C11, C22, C23, C33) for the semi-axis ratio a/b and Poisson's ratio ν (0 ≤ ν ≤ 0.5)."""
    if not ratio > 0:
        raise ModelError(f"kalker_coefficients: a/b={ratio!r} must be > 0")
    if not 0 <= poisson_ratio <= 0.5:
        raise ModelError(f"kalker_coefficients: poisson_ratio={poisson_ratio!r} must be in [0, 0.5]")
    s = _abscissa(ratio)
    out = []
    for j in range(4):
        cols = _TABLE[:, 1 + 3 * j: 4 + 3 * j]
        at_g = np.array([np.interp(s, _S, cols[:, i]) for i in range(3)])
        out.append(1.0 / _quadratic_through(poisson_ratio, 1.0 / at_g))
    return tuple(out)  # type: ignore[return-value]


@dataclass(frozen=True)
class CreepCoefficients:
    """Linear creep coefficients of one wheel: f11, f22 (N), f23 (N m), f33 (N m²)."""

    f11: float
    f22: float
    f23: float
    f33: float

    def scaled(self, factor: float) -> CreepCoefficients:
        return CreepCoefficients(self.f11 * factor, self.f22 * factor, self.f23 * factor, self.f33 * factor)


def creep_coefficients(contact: HertzContact, young_modulus: float = 2.1e11, poisson_ratio: float = 0.3,
                       reduction: float = 1.0) -> CreepCoefficients:
    """Kalker's linear creep coefficients of a Hertz contact, times the ``reduction`` factor (0, 1]."""
    if not 0 < reduction <= 1:
        raise ModelError(f"creep reduction factor {reduction!r}: must be in (0, 1]")
    c11, c22, c23, c33 = kalker_coefficients(contact.ratio, poisson_ratio)
    g = young_modulus / (2 * (1 + poisson_ratio))
    ab = contact.a * contact.b
    return CreepCoefficients(g * ab * c11, g * ab * c22, g * ab**1.5 * c23, g * ab**2 * c33).scaled(reduction)
