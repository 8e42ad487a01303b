"""Excitations: small objects that give one system input as a function of time.

Each has ``input`` (the name of the system input it drives: ``force:UNIT``, ``airspring``,
``wheelset:N``), ``values(t)`` and ``derivative(t)``. Several excitations superpose
(:func:`input_matrix`).
"""

from railvib.excitation.parse import parse_excitation
from railvib.excitation.signals import (
    Excitation,
    HalfSinePulses,
    RunUpUnbalance,
    SampledSeries,
    Sine,
    Unbalance,
    input_matrix,
    read_series_csv,
)

__all__ = [
    "Excitation", "HalfSinePulses", "RunUpUnbalance", "SampledSeries", "Sine", "Unbalance",
    "input_matrix", "parse_excitation", "read_series_csv",
]
