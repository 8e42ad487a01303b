"""Suspension design for under-floor units: absorber and paper rules, and a numerical advisor.

:func:`advise` recommends a unit's mount stiffness and damping (per stage) under a static-deflection
limit and excitation frequencies to avoid; :mod:`railvib.design.absorber` holds the starting rules.
"""

from railvib.design.absorber import (
           PAPER_RATIO,
           den_hartog,
           effective_mass_ratio,
           mount_values,
           stage_frequency,
)
from railvib.design.advisor import OBJECTIVES, Recommendation, StageDesign, advise, bending_frequencies

__all__ = ["OBJECTIVES", "PAPER_RATIO", "Recommendation", "StageDesign", "advise", "bending_frequencies",
           "den_hartog", "effective_mass_ratio", "mount_values", "stage_frequency"]
