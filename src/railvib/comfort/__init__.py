"""Ride comfort: frequency weightings and indices (ISO 2631-1, EN 12299, Sperling / GB/T 5599).

Accelerations are in m/s², frequencies in Hz, PSDs one-sided in (m/s²)²/Hz. Every index returns a
small frozen result with its value and verbal rating.
"""

from railvib.comfort.en12299 import (
    ContinuousComfortResult,
    MeanComfortResult,
    PartialComfortAssessment,
    comfort_index_rating,
    continuous_comfort,
    continuous_comfort_rating,
    five_second_rms,
    mean_comfort,
    mean_comfort_from_percentiles,
    vertical_only_assessment,
)
from railvib.comfort.iso2631 import (
    MtvvResult,
    VdvResult,
    WeightedRms,
    comfort_reaction,
    mtvv,
    vdv,
    vector_sum,
    weighted_rms,
    weighted_rms_from_psd,
)
from railvib.comfort.sperling import (
    SperlingResult,
    sperling_correction,
    sperling_from_psd,
    sperling_grade,
    sperling_index,
    sperling_rating,
    sperling_sine,
    sperling_weighting,
)
from railvib.comfort.weighting import WEIGHTINGS, Weighting, apply_weighting, weighting, weighting_names

__all__ = [
    "WEIGHTINGS",
    "ContinuousComfortResult",
    "MeanComfortResult",
    "MtvvResult",
    "PartialComfortAssessment",
    "SperlingResult",
    "VdvResult",
    "WeightedRms",
    "Weighting",
    "apply_weighting",
    "comfort_index_rating",
    "comfort_reaction",
    "continuous_comfort",
    "continuous_comfort_rating",
    "five_second_rms",
    "mean_comfort",
    "mean_comfort_from_percentiles",
    "mtvv",
    "sperling_correction",
    "sperling_from_psd",
    "sperling_grade",
    "sperling_index",
    "sperling_rating",
    "sperling_sine",
    "sperling_weighting",
    "vdv",
    "vector_sum",
    "vertical_only_assessment",
    "weighted_rms",
    "weighted_rms_from_psd",
    "weighting",
    "weighting_names",
]
