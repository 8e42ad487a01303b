"""The excitation signals of the seed paper and a sampled series from a file.

- rotating unbalance ``U = m_u·e`` (kg m) on a unit: vertical force ``U (φ'² sin φ − φ'' cos φ)`` with
  rotor angle φ, that is ``U ω² sin ωt`` at constant speed; or a run-up between two frequencies;
- impact: half-sine force pulses (the paper: 10 kN, 0.1 s, every 1.5 s);
- base motion ``g(t) = A sin ωt`` (under the air springs, or of a wheelset);
- any sampled series (time, value), linearly interpolated, zero outside its span.
"""

from __future__ import annotations

import csv
import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from railvib.errors import ModelError, SpecError


class Excitation:
    """Base: one input's time history. Subclasses are frozen dataclasses with an ``input`` field."""

    input: str

    def values(self, t: np.ndarray) -> np.ndarray:  # pragma: no cover - abstract
        raise NotImplementedError

    def derivative(self, t: np.ndarray) -> np.ndarray:
        """Time derivative (for inputs that act through dampers); central differences by default."""
        t = np.asarray(t, float)
        h = 1e-6 * max(1.0, float(np.max(np.abs(t))) if t.size else 1.0)
        return (self.values(t + h) - self.values(t - h)) / (2 * h)

    @property
    def max_frequency(self) -> float:
        """Highest frequency the signal carries, Hz (for step-size checks)."""
        return 0.0


def _positive(name: str, value: float, unit: str = "") -> float:
    if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
        raise SpecError(f"{name}={value!r}{' ' + unit if unit else ''}: must be a finite number > 0")
    return float(value)


@dataclass(frozen=True)
class Unbalance(Excitation):
    """Rotating unbalance at constant speed: ``F = U (2π f)² sin(2π f t + phase)``."""

    input: str
    unbalance: float  # kg m
    frequency: float  # Hz
    phase: float = 0.0

    def __post_init__(self) -> None:
        _positive("U", self.unbalance, "kg m")
        _positive("f", self.frequency, "Hz")

    def amplitude(self) -> float:
        return self.unbalance * (2 * math.pi * self.frequency) ** 2

    def values(self, t):
        return self.amplitude() * np.sin(2 * math.pi * self.frequency * np.asarray(t, float) + self.phase)

    def derivative(self, t):
        w = 2 * math.pi * self.frequency
        return self.amplitude() * w * np.cos(w * np.asarray(t, float) + self.phase)

    @property
    def max_frequency(self) -> float:
        return self.frequency


@dataclass(frozen=True)
class RunUpUnbalance(Excitation):
    """Unbalance whose speed sweeps from ``f0`` to ``f1`` Hz over ``duration`` s (``law``: linear or log).

    The vertical force includes the angular-acceleration term: ``U (φ'² sin φ − φ'' cos φ)``. After
    ``duration`` the speed stays at ``f1``.
    """

    input: str
    unbalance: float
    f0: float
    f1: float
    duration: float
    law: str = "linear"

    def __post_init__(self) -> None:
        _positive("U", self.unbalance, "kg m")
        _positive("f0", self.f0, "Hz")
        _positive("f1", self.f1, "Hz")
        _positive("duration", self.duration, "s")
        if self.law not in ("linear", "log"):
            raise SpecError(f"law={self.law!r}: expected 'linear' or 'log'")

    def frequency(self, t: np.ndarray) -> np.ndarray:
        tau = np.clip(np.asarray(t, float), 0.0, self.duration) / self.duration
        if self.law == "linear":
            return self.f0 + (self.f1 - self.f0) * tau
        return self.f0 * (self.f1 / self.f0) ** tau

    def _angle(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        t = np.asarray(t, float)
        T, f0, f1 = self.duration, self.f0, self.f1
        tc = np.clip(t, 0.0, T)
        if self.law == "linear":
            phi = 2 * math.pi * (f0 * tc + (f1 - f0) * tc**2 / (2 * T))
            rate = (f1 - f0) / T
            fdot = np.where((t > 0) & (t < T), rate, 0.0)
        elif f1 == f0:
            phi, fdot = 2 * math.pi * f0 * tc, np.zeros_like(t)
        else:
            k = math.log(f1 / f0)
            phi = 2 * math.pi * f0 * T / k * (np.exp(k * tc / T) - 1.0)
            fdot = np.where((t > 0) & (t < T), self.frequency(t) * k / T, 0.0)
        phi = phi + 2 * math.pi * f1 * np.clip(t - T, 0.0, None)
        return phi, 2 * math.pi * self.frequency(t), 2 * math.pi * fdot

    def values(self, t):
        phi, w, wdot = self._angle(t)
        return self.unbalance * (w**2 * np.sin(phi) - wdot * np.cos(phi))

    @property
    def max_frequency(self) -> float:
        return max(self.f0, self.f1)


@dataclass(frozen=True)
class HalfSinePulses(Excitation):
    """Half-sine pulses of ``amplitude`` (N or m) lasting ``duration`` s, one every ``period`` s from ``start``."""

    input: str
    amplitude: float
    duration: float
    period: float
    start: float = 0.0
    count: int | None = None

    def __post_init__(self) -> None:
        _positive("amplitude", abs(self.amplitude) if self.amplitude else 0.0)
        _positive("duration", self.duration, "s")
        _positive("period", self.period, "s")
        if self.duration > self.period:
            raise SpecError(f"duration={self.duration:g} s: must not exceed period={self.period:g} s")

    def _phase(self, t):
        s = np.asarray(t, float) - self.start
        k = np.floor(s / self.period)
        local = s - k * self.period
        on = (s >= 0) & (local < self.duration)
        if self.count is not None:
            on &= k < self.count
        return local, on

    def values(self, t):
        local, on = self._phase(t)
        return np.where(on, self.amplitude * np.sin(math.pi * local / self.duration), 0.0)

    def derivative(self, t):
        local, on = self._phase(t)
        return np.where(on, self.amplitude * math.pi / self.duration * np.cos(math.pi * local / self.duration), 0.0)

    @property
    def max_frequency(self) -> float:
        # the half-sine's spectrum falls off as 1/f² beyond ~1.5/duration
        return 3.0 / self.duration


@dataclass(frozen=True)
class Sine(Excitation):
    """``A sin(2π f t)``: base motion under the air springs (m) or a force (N)."""

    input: str
    amplitude: float
    frequency: float

    def __post_init__(self) -> None:
        _positive("amplitude", self.amplitude)
        _positive("f", self.frequency, "Hz")

    def values(self, t):
        return self.amplitude * np.sin(2 * math.pi * self.frequency * np.asarray(t, float))

    def derivative(self, t):
        w = 2 * math.pi * self.frequency
        return self.amplitude * w * np.cos(w * np.asarray(t, float))

    @property
    def max_frequency(self) -> float:
        return self.frequency


@dataclass(frozen=True, eq=False)
class SampledSeries(Excitation):
    """A sampled series, linearly interpolated (first-order hold), zero outside its span."""

    input: str
    time: np.ndarray
    value: np.ndarray
    source: str = ""

    def values(self, t):
        return np.interp(np.asarray(t, float), self.time, self.value, left=0.0, right=0.0)

    def derivative(self, t):
        slope = np.diff(self.value) / np.diff(self.time)
        idx = np.searchsorted(self.time, np.asarray(t, float), side="right") - 1
        inside = (idx >= 0) & (idx < slope.size)
        return np.where(inside, slope[np.clip(idx, 0, slope.size - 1)], 0.0)

    @property
    def sample_rate(self) -> float:
        return 1.0 / float(np.median(np.diff(self.time)))

    @property
    def max_frequency(self) -> float:
        return self.sample_rate / 2


def read_series_csv(path: str | Path, input: str, rel_tol: float = 1e-3) -> SampledSeries:
    """A (time, value) series from a CSV file; a header row is allowed.

    The time column must rise with a constant step (within ``rel_tol`` of the median step): an
    uneven record is an error that names the worst step and where it is.
    """
    path = Path(path)
    if not path.is_file():
        raise SpecError(f"csv {str(path)!r}: file not found")
    rows = []
    with path.open(newline="", encoding="utf-8") as fh:
        for i, row in enumerate(csv.reader(fh)):
            if not row or row[0].strip().startswith("#"):
                continue
            try:
                rows.append((float(row[0]), float(row[1])))
            except (ValueError, IndexError):
                if rows:
                    raise SpecError(f"csv {str(path)!r}: line {i + 1} {row!r} is not two numbers (time, value)") from None
    if len(rows) < 2:
        raise SpecError(f"csv {str(path)!r}: expected at least two rows of (time, value), found {len(rows)}")
    data = np.asarray(rows)
    t, v = data[:, 0], data[:, 1]
    if not np.all(np.isfinite(data)):
        raise SpecError(f"csv {str(path)!r}: NaN or infinite values; expected finite numbers")
    dt = np.diff(t)
    if np.any(dt <= 0):
        j = int(np.argmax(dt <= 0))
        raise SpecError(f"csv {str(path)!r}: time is not increasing at row {j + 2} (t={t[j + 1]:g} s after {t[j]:g} s)")
    med = float(np.median(dt))
    dev = np.abs(dt - med) / med
    if dev.max() > rel_tol:
        j = int(np.argmax(dev))
        raise SpecError(f"csv {str(path)!r}: uneven sample rate, step {dt[j]:g} s at t={t[j]:g} s against "
                        f"{med:g} s elsewhere; expected a constant step")
    return SampledSeries(input, t, v, source=str(path))


def input_matrix(excitations: Sequence[Excitation], input_names: Sequence[str], t: np.ndarray
                 ) -> tuple[np.ndarray, np.ndarray]:
    """The superposed inputs ``w`` and ``w'``, shape (len(t), len(input_names))."""
    names = list(input_names)
    w = np.zeros((len(t), len(names)))
    wd = np.zeros_like(w)
    for ex in excitations:
        if ex.input not in names:
            from railvib.errors import nearest

            raise ModelError(f"excitation on {ex.input!r}: no such input; {nearest(ex.input, names)}")
        j = names.index(ex.input)
        w[:, j] += ex.values(t)
        wd[:, j] += ex.derivative(t)
    return w, wd
