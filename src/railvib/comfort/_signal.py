"""Private input checks and window helpers shared by the comfort modules."""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from railvib.errors import AnalysisError, SpecError


def check_signal(acc: ArrayLike, fs: float, owner: str, min_duration: float = 0.0) -> tuple[NDArray[np.float64], float]:
    """A finite 1-D acceleration record and its sample rate; raise on bad input."""
    fs_v = float(fs)
    if not (math.isfinite(fs_v) and fs_v > 0):
        raise AnalysisError(f"{owner}: fs={fs!r} Hz must be a finite number > 0")
    x = np.asarray(acc, dtype=float)
    if x.ndim != 1 or x.size < 2:
        raise SpecError(f"{owner}: acceleration must be a 1-D array of ≥ 2 samples, got shape {x.shape}")
    if not np.all(np.isfinite(x)):
        raise SpecError(f"{owner}: acceleration contains non-finite values (first at sample {int(np.argmax(~np.isfinite(x)))})")
    duration = x.size / fs_v
    if duration < min_duration * (1 - 1e-9):
        raise AnalysisError(f"{owner}: record of {duration:g} s is shorter than the {min_duration:g} s needed")
    return x, fs_v


def check_psd(freq: ArrayLike, psd: ArrayLike, owner: str) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """A one-sided PSD on an increasing frequency grid; raise on bad input."""
    f = np.asarray(freq, dtype=float)
    g = np.asarray(psd, dtype=float)
    if f.ndim != 1 or f.shape != g.shape or f.size < 2:
        raise SpecError(f"{owner}: freq and psd must be 1-D of equal length ≥ 2, got {f.shape} and {g.shape}")
    if not (np.all(np.isfinite(f)) and np.all(np.isfinite(g))):
        raise SpecError(f"{owner}: freq and psd must be finite")
    if np.any(np.diff(f) <= 0) or f[0] < 0:
        raise SpecError(f"{owner}: freq must be ≥ 0 and strictly increasing")
    if np.any(g < 0):
        raise SpecError(f"{owner}: psd must be ≥ 0 (one-sided PSD)")
    return f, g


def check_positive(value: float, key: str, owner: str, unit: str = "s") -> float:
    v = float(value)
    if not (math.isfinite(v) and v > 0):
        raise AnalysisError(f"{owner}: {key}={value!r} {unit} must be a finite number > 0")
    return v


def block_rms(x: NDArray[np.float64], n: int) -> NDArray[np.float64]:
    """r.m.s. of consecutive, non-overlapping blocks of ``n`` samples (an incomplete tail is dropped)."""
    m = x.size // n
    return np.sqrt(np.mean(x[: m * n].reshape(m, n) ** 2, axis=1))


def moving_rms(x: NDArray[np.float64], n: int) -> NDArray[np.float64]:
    """r.m.s. over the last ``n`` samples, for each sample from index ``n-1`` on (linear integration)."""
    c = np.concatenate([[0.0], np.cumsum(x * x)])
    return np.sqrt(np.maximum(c[n:] - c[:-n], 0.0) / n)
