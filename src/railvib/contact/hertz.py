"""The Hertz contact ellipse of two bodies of the same elastic material.

The gap between the undeformed surfaces is ``h = A x² + B y²`` (x rolling direction, y lateral).
For a wheel on a rail (reference §1.4)::

    A = ½ (1/R_wheel,rolling + 1/R_rail,longitudinal),  B = ½ (1/R_rail,crown + 1/R_wheel,profile)

with ``R_wheel,profile < 0`` for a concave (worn) tread and infinite for a cone. The exact solution
(as in CONTACT's ``hzcalc3d``): with g the ratio of the minor to the major semi-axis and m = 1 − g²,
solve ``min(A,B)/max(A,B) = g²(K(m) − E(m)) / (E(m) − g² K(m))``; then
``c = √(ab) = [3 N ρ E(m) / (4π E* √g)]^(1/3)``, ``ρ = 2/(A+B)``, ``E* = E / (2(1 − ν²))``; the
semi-axes are c/√g and c√g, the larger along the direction of the smaller curvature. The approach is
``δ = 2 (c√g)² K(m) / (ρ E(m))`` and the linearised normal stiffness ``k_H = 1.5 N / δ``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from scipy.optimize import brentq
from scipy.special import ellipe, ellipk

from railvib.errors import ModelError


@dataclass(frozen=True)
class HertzContact:
    """The contact ellipse: semi-axes ``a`` (rolling direction) and ``b`` (lateral) in m, the
    approach ``penetration`` in m, the linearised normal ``stiffness`` in N/m and the load in N."""

    a: float
    b: float
    penetration: float
    stiffness: float
    load: float

    @property
    def ratio(self) -> float:
        """a/b."""
        return self.a / self.b


def tread_curvatures(rolling_radius: float, rail_crown_radius: float, wheel_profile_radius: float | None = None,
                     rail_longitudinal_radius: float | None = None) -> tuple[float, float]:
    """Gap-function coefficients (A, B) in 1/m of a wheel on a rail (None: an infinite radius)."""
    inv = lambda r: 0.0 if r is None or math.isinf(r) else 1.0 / r
    a = 0.5 * (inv(rolling_radius) + inv(rail_longitudinal_radius))
    b = 0.5 * (inv(rail_crown_radius) + inv(wheel_profile_radius))
    if not (a > 0 and b > 0):
        raise ModelError(f"contact curvatures A={a:g}, B={b:g} 1/m: both must be > 0 (the surfaces must be convex "
                         "in sum; check the rail crown and wheel profile radii)")
    return a, b


def _ratio_equation(g: float, target: float) -> float:
    m = 1.0 - g * g
    k, e = ellipk(m), ellipe(m)
    return g * g * (k - e) / (e - g * g * k) - target


def hertz_contact(load: float, curvature_a: float, curvature_b: float, young_modulus: float = 2.1e11,
                  poisson_ratio: float = 0.3) -> HertzContact:
    """The Hertz ellipse for a normal ``load`` (N) and gap coefficients A, B (1/m; see the module notes)."""
    for label, v in (("load", load), ("curvature_a", curvature_a), ("curvature_b", curvature_b),
                     ("young_modulus", young_modulus)):
        if not (v > 0 and math.isfinite(v)):
            raise ModelError(f"hertz_contact: {label}={v!r} must be a finite number > 0")
    if not 0 <= poisson_ratio < 0.5:
        raise ModelError(f"hertz_contact: poisson_ratio={poisson_ratio!r} must be in [0, 0.5)")
    lo, hi = sorted((curvature_a, curvature_b))
    target = lo / hi
    if target > 1 - 1e-12:
        g = 1.0
    else:
        g = brentq(_ratio_equation, 1e-6, 1 - 1e-12, args=(target,), xtol=1e-15, rtol=1e-14)
    m = 1.0 - g * g
    k, e = float(ellipk(m)), float(ellipe(m))
    rho = 2.0 / (curvature_a + curvature_b)
    e_star = young_modulus / (2.0 * (1.0 - poisson_ratio**2))
    c = (3.0 * load * rho * e / (4.0 * math.pi * e_star * math.sqrt(g))) ** (1.0 / 3.0)
    major, minor = c / math.sqrt(g), c * math.sqrt(g)
    # the larger semi-axis lies along the direction of the smaller curvature
    a, b = (major, minor) if curvature_a <= curvature_b else (minor, major)
    pen = 2.0 * minor**2 * k / (rho * e)
    return HertzContact(a=a, b=b, penetration=pen, stiffness=1.5 * load / pen, load=load)
