"""Linearised wheel–rail contact: Hertz ellipse, Kalker's linear coefficients, wheelset matrices.

Conventions: x forward, y left, z up; forces in N, moments in N m, creep coefficients f11, f22 in N,
f23 in N m, f33 in N m². The reference for every formula is ``shared/reference/vehicle3d.md`` §1.
"""

from railvib.contact.hertz import HertzContact, hertz_contact, tread_curvatures
from railvib.contact.kalker import CreepCoefficients, creep_coefficients, kalker_coefficients
from railvib.contact.wheelset import WheelsetContact, wheelset_contact_matrices

__all__ = [
    "CreepCoefficients", "HertzContact", "WheelsetContact", "creep_coefficients", "hertz_contact",
    "kalker_coefficients", "tread_curvatures", "wheelset_contact_matrices",
]
