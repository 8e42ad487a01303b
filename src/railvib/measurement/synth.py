"""Synthetic records with known content (sines plus white noise), for tests and examples.

This is a stand-alone helper: it knows nothing of vehicle models. ``x(t) = Σ a_k sin(2π f_k t + φ_k)
+ n(t)`` with ``n`` Gaussian white noise of standard deviation ``noise`` (same unit as the amplitudes).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from railvib.errors import SpecError
from railvib.measurement.records import Record


@dataclass(frozen=True)
class Tone:
    """A sine ``amplitude · sin(2π frequency t + phase)``; frequency in Hz, phase in rad."""

    frequency: float
    amplitude: float
    phase: float = 0.0


def harmonic_tones(
    fundamental: float, amplitudes: Sequence[float], orders: Sequence[int] | None = None, phase: float = 0.3
) -> list[Tone]:
    """Tones at ``n · fundamental`` (orders 1, 2, ... unless given), e.g. a rotor's unbalance family."""
    orders = list(range(1, len(amplitudes) + 1)) if orders is None else list(orders)
    if len(orders) != len(amplitudes):
        raise SpecError(
            f"harmonic_tones: orders={orders} and {len(amplitudes)} amplitudes; expected equal length"
        )
    return [Tone(n * fundamental, a, phase * n) for n, a in zip(orders, amplitudes)]


def synthetic_record(
    channels: Mapping[str, Sequence[Tone]],
    *,
    duration: float,
    sample_rate: float,
    noise: float | Mapping[str, float] = 0.0,
    units: str | Mapping[str, str] = "m/s^2",
    seed: int = 0,
) -> Record:
    """A record whose channels are sums of tones plus white noise.

    Parameters
    ----------
    channels
        Channel name → tones.
    duration, sample_rate
        s and Hz; ``round(duration * sample_rate)`` samples from t = 0.
    noise
        Standard deviation of the added Gaussian white noise (one value, or per channel).
    seed
        Seed of :func:`numpy.random.default_rng`, so records are reproducible.
    """
    n = round(duration * sample_rate)
    t = np.arange(n) / sample_rate
    rng = np.random.default_rng(seed)
    data = {}
    for name, tones in channels.items():
        x = np.zeros(n)
        for tone in tones:
            x += tone.amplitude * np.sin(2 * np.pi * tone.frequency * t + tone.phase)
        sd = noise if isinstance(noise, (int, float)) else noise.get(name, 0.0)
        if sd:
            x += rng.normal(0.0, sd, n)
        data[name] = x
    return Record.from_arrays(data, sample_rate, units=units, attrs={"source": "synthetic"})
