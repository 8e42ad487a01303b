"""The linearised contact forces of a wheelset: its part of M ẍ + C(V) ẋ + K x (reference §1.6).

The wheelset DOFs here are lateral ``y`` and yaw ``ψ`` (``rz``); its roll follows the rolling-radius
difference, ``φ = (λ/l0)(y − y_a)`` (kinematic roll), and its vertical motion and roll otherwise
follow the rails (rigid vertical contact). With ``y_r = y − y_a`` (``y_a``: track alignment)::

    lateral:  (2f22/V) ẏ + (2f23/V) ψ̇ − g ψ̇ − 2f22 ψ + [W ε/l0 − 2 f23 κ] y_r
    yaw:      (2f11 l0² + 2f33)/V ψ̇ − (2f23/V) ẏ + g ẏ
              + (2f23 − W l0 δ0 + 2 l0 f23 δ0/r0) ψ + (2 f11 λ l0/r0 − 2 f33 κ) y_r

on the left-hand side, with κ = ε/(l0 r0) − δ0 λ/r0² and the gyroscopic coefficient
``g = I_y (V/r0)(λ/l0)`` (spin Ω = V/r0 about +y with the kinematic roll rate; antisymmetric, ∝ V).
``spin=False`` drops f23, f33 (Wickens' basic model keeps only f11, f22); ``gyroscopic=False``
drops g. Alignment enters only through y_r (stiffness-type terms): the lateral creepage is
``ẏ/V − ψ`` with no ``ẏ_a/V`` term (reference §1.1). The model is non-symmetric where the physics is.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from railvib.contact.kalker import CreepCoefficients
from railvib.errors import AnalysisError, ModelError


@dataclass(frozen=True)
class WheelsetContact:
    """Contact data of one wheelset.

    Parameters
    ----------
    creep
        Creep coefficients of **one** wheel (:class:`~railvib.contact.kalker.CreepCoefficients`).
    conicity
        Equivalent conicity λ (> 0).
    rolling_radius
        Nominal rolling radius r0, m.
    half_gauge
        Half the lateral distance between the contact points l0, m.
    axle_load
        Vertical load W of the axle (both wheels), N.
    contact_angle
        Nominal contact angle δ0, rad (0 for knife-edge rails; ≈ λ for a cone).
    contact_angle_parameter
        Wickens' ε, dimensionless: δ_L,R = δ0 ± (ε/l0) y (0 for a cone on knife-edge rails).
    spin_inertia
        Wheelset inertia about its axle I_y, kg m² (gyroscopic terms).
    spin, gyroscopic
        Keep the spin creep (f23, f33) and the gyroscopic terms.
    """

    creep: CreepCoefficients
    conicity: float
    rolling_radius: float
    half_gauge: float
    axle_load: float = 0.0
    contact_angle: float = 0.0
    contact_angle_parameter: float = 0.0
    spin_inertia: float = 0.0
    spin: bool = True
    gyroscopic: bool = True

    def __post_init__(self) -> None:
        if not self.conicity > 0:
            raise ModelError(f"wheelsets.conicity={self.conicity!r}: must be > 0")
        for label in ("rolling_radius", "half_gauge"):
            if not getattr(self, label) > 0:
                raise ModelError(f"wheelsets.{label}={getattr(self, label)!r}: must be > 0")

    @property
    def kappa(self) -> float:
        """κ = ε/(l0 r0) − δ0 λ / r0², 1/m² (linearised spin from the contact angle)."""
        r0, l0 = self.rolling_radius, self.half_gauge
        return self.contact_angle_parameter / (l0 * r0) - self.contact_angle * self.conicity / r0**2

    def creep_damping(self) -> np.ndarray:
        """C_creep (2 x 2, DOFs y, ψ): the creep damping is C_creep / V."""
        f = self.creep
        f23, f33 = (f.f23, f.f33) if self.spin else (0.0, 0.0)
        l0 = self.half_gauge
        return np.array([[2 * f.f22, 2 * f23], [-2 * f23, 2 * f.f11 * l0**2 + 2 * f33]])

    def gyroscopic_matrix(self) -> np.ndarray:
        """G (2 x 2, antisymmetric): the gyroscopic damping is V G."""
        if not self.gyroscopic:
            return np.zeros((2, 2))
        g = self.spin_inertia * self.conicity / (self.rolling_radius * self.half_gauge)
        return np.array([[0.0, -g], [g, 0.0]])

    def stiffness(self) -> np.ndarray:
        """K (2 x 2, DOFs y, ψ), independent of the speed; non-symmetric."""
        f = self.creep
        f23, f33 = (f.f23, f.f33) if self.spin else (0.0, 0.0)
        r0, l0, lam, w = self.rolling_radius, self.half_gauge, self.conicity, self.axle_load
        d0, eps, kap = self.contact_angle, self.contact_angle_parameter, self.kappa
        k_yy = w * eps / l0 - 2 * f23 * kap
        k_ypsi = -2 * f.f22
        k_psiy = 2 * f.f11 * lam * l0 / r0 - 2 * f33 * kap
        k_psipsi = 2 * f23 - w * l0 * d0 + 2 * l0 * f23 * d0 / r0
        return np.array([[k_yy, k_ypsi], [k_psiy, k_psipsi]])

    def damping(self, speed: float) -> np.ndarray:
        """C(V) = C_creep / V + V G at ``speed`` (m/s, > 0)."""
        if not (speed > 0 and math.isfinite(speed)):
            raise AnalysisError(f"speed={speed!r} m/s: must be a finite number > 0")
        return self.creep_damping() / speed + speed * self.gyroscopic_matrix()


def wheelset_contact_matrices(contact: WheelsetContact, speed: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(C, K, B_alignment) of the contact on the DOFs (y, ψ): C(V), K, and the column that the
    alignment input ``y_a`` adds on the right-hand side (the K terms act on ``y − y_a``)."""
    k = contact.stiffness()
    return contact.damping(speed), k, k[:, 0].copy()
