"""The uniform free–free Euler–Bernoulli beam: exact roots and mode shapes (the paper's Eq. 4–6).

Mode n satisfies cos(βL)·cosh(βL) = 1. Its shape, normalised so that ∫₀ᴸ φ² dx = L (modal mass
equals the beam mass, φ(0) = φ(L) = 2), is

    φ(x) = cosh βx + cos βx − σ (sinh βx + sin βx),  σ = (cosh βL − cos βL)/(sinh βL − sin βL).

The hyperbolic part is evaluated as  e^(−βx)(1+σ)/2 + e^(β(x−L))·r  with  r = e^(βL)(1−σ)/2  written
without overflow, so the shapes stay exact for any mode number (the textbook form loses all digits
beyond the sixth mode).
"""

from __future__ import annotations

import functools
import math

import numpy as np


def free_free_roots(n_modes: int) -> np.ndarray:
    """β_n·L of the first ``n_modes`` flexible modes (4.730041, 7.853205, …)."""
    return np.array(_roots(n_modes))


@functools.lru_cache(maxsize=64)
def _roots(n_modes: int) -> tuple[float, ...]:
    """βL of the first ``n_modes`` free–free bending modes: the roots of ``cos x cosh x = 1``."""
    # computed once per count: every model build asks for them at every point of the carbody. Newton's
    # method kept inside a bracket: scipy.optimize would cost 0.3-0.5 s to import for these few numbers
    return tuple(_bracketed_root((n + 0.5) * math.pi) for n in range(1, n_modes + 1))


def _bracketed_root(guess: float) -> float:
    """The root of ``cos x − 1/cosh x`` within ±0.1 of ``guess`` (there is one for every ``(n + ½)π``, n ≥ 1)."""
    f = lambda x: math.cos(x) - 1.0 / math.cosh(x)
    lo, hi = guess - 0.1, guess + 0.1
    f_lo = f(lo)
    x = guess
    for _ in range(100):
        fx = f(x)
        if fx == 0.0:
            return x
        if (fx < 0) == (f_lo < 0):  # keep the sign change inside [lo, hi]
            lo, f_lo = x, fx
        else:
            hi = x
        step = fx / (-math.sin(x) + math.tanh(x) / math.cosh(x))
        nxt = x - step
        if not lo < nxt < hi:  # Newton left the bracket: bisect
            nxt = 0.5 * (lo + hi)
        if abs(nxt - x) <= 4e-16 * abs(x):
            x = nxt
            break
        x = nxt
    # the representable number nearest the root: the least |f| within two steps of a unit in the last place
    near = [x]
    for direction in (math.inf, -math.inf):
        y = x
        for _ in range(2):
            y = math.nextafter(y, direction)
            near.append(y)
    return min(near, key=lambda y: abs(f(y)))


def _sigma_parts(bl: float) -> tuple[float, float]:
    """σ and r = e^(βL)(1−σ)/2, both without overflow."""
    em = math.exp(-bl)
    denom = 1.0 - em * em - 2.0 * em * math.sin(bl)  # = 2 e^(−βL)(sinh βL − sin βL)
    sigma = (1.0 + em * em - 2.0 * em * math.cos(bl)) / denom
    r = (math.cos(bl) - math.sin(bl) - em) / denom
    return sigma, r


def mode_shapes(x: np.ndarray, length: float, n_modes: int, derivative: int = 0) -> np.ndarray:
    """Free–free mode shapes φ_n(x) (or their ``derivative``-th x-derivative), shape (len(x), n_modes)."""
    x = np.atleast_1d(np.asarray(x, float))
    out = np.empty((x.size, n_modes))
    for j, bl in enumerate(free_free_roots(n_modes)):
        beta = bl / length
        sigma, r = _sigma_parts(bl)
        bx = beta * x
        d = derivative % 4
        # trigonometric part: cos βx − σ sin βx and its derivatives
        trig = [np.cos(bx) - sigma * np.sin(bx), -np.sin(bx) - sigma * np.cos(bx),
                -np.cos(bx) + sigma * np.sin(bx), np.sin(bx) + sigma * np.cos(bx)][d]
        # hyperbolic part: a e^(−βx) + r e^(β(x−L)), a = (1+σ)/2; derivatives alternate sign on e^(−βx)
        hyp = (-1) ** derivative * 0.5 * (1 + sigma) * np.exp(-bx) + r * np.exp(bx - bl)
        out[:, j] = beta**derivative * (trig + hyp)
    return out


def natural_frequencies(mass: float, length: float, bending_stiffness: float, n_modes: int) -> np.ndarray:
    """Bending frequencies f_n = (β_n L)² / (2π L²) · √(EI·L/m) in Hz."""
    bl = free_free_roots(n_modes)
    return bl**2 / (2 * math.pi * length**2) * math.sqrt(bending_stiffness * length / mass)


def kelvin_voigt_damping_ratios(mass: float, length: float, bending_stiffness: float,
                                structural_damping: float, n_modes: int) -> np.ndarray:
    """ζ_n = μI β_n⁴ / (2 ρA ω_n) for the paper's Kelvin–Voigt term μI (Eq. 6)."""
    bl = free_free_roots(n_modes)
    beta4 = (bl / length) ** 4
    omega = 2 * math.pi * natural_frequencies(mass, length, bending_stiffness, n_modes)
    return structural_damping * beta4 / (2 * (mass / length) * omega)
