"""Time response of a :class:`~railvib.core.system.LinearSystem` by exact discretisation.

The first-order form ``x' = A x + B w``, ``y = C x + D w + E w'`` (see
:meth:`~railvib.core.system.LinearSystem.state_space`) is discretised exactly for an input that is
linear between samples (first-order hold, FOH). One matrix exponential of the augmented matrix::

    expm([[A h, B h, 0], [0, 0, I], [0, 0, 0]]) = [[Φ, Γ1, Γ2], [0, I, I], [0, 0, I]]

gives ``x[k+1] = Φ x[k] + (Γ1 − Γ2) w[k] + Γ2 w[k+1]``. The result is exact for piecewise-linear
inputs at any step (stable at any step, no period error); the step only decides how well the
samples resolve the response, which :func:`check_time_step` checks.

The recursion is sequential in time. It is evaluated in blocks of ``L`` steps: inside a block
the outputs are ``y[bL+j] = C Φ^j x[bL] + Σ_i H(j, i) w[bL+i]`` with Markov parameters
``H = C Φ^d Γ``, so the forced part of all blocks is **one** matrix product with a lower
block-Toeplitz matrix, the free part another, and Python only loops over the ``nt / L`` block-start
states. The full state history is never stored, the work is O(nt (L p m + N (p + m))), and the
result is the same as the step-by-step recursion (``block_size=1``) to rounding. All load cases
(a trailing case axis of ``w``) share the products.

``w'`` (needed only by outputs with an ``E w'`` feedthrough, e.g. the force in a damper that touches
a prescribed displacement): give ``w_dot``, or it is taken as :func:`numpy.gradient` of the samples
(central differences, the mean of the FOH slopes either side of a sample; one-sided at the ends).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import scipy.linalg
import xarray as xr

from railvib.analysis.first_order import state_space as _state_space
from railvib.analysis.frequency_response import _check_outputs, _input_columns
from railvib.core.system import LinearSystem, OutputSet
from railvib.errors import AnalysisError

__all__ = ["check_time_step", "foh_discretise", "time_response"]


def foh_discretise(a: np.ndarray, b: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Exact FOH discretisation: ``x[k+1] = Φ x[k] + Γa w[k] + Γb w[k+1]``.

    Parameters
    ----------
    a, b
        Continuous state matrices (N x N, N x m).
    dt
        Time step in s.

    Returns
    -------
    phi, gamma_a, gamma_b
        ``Φ`` (N x N), ``Γa = Γ1 − Γ2`` and ``Γb = Γ2`` (N x m).
    """
    n, m = b.shape
    big = np.zeros((n + 2 * m, n + 2 * m), dtype=np.result_type(a, b, float))
    big[:n, :n] = a * dt
    big[:n, n:n + m] = b * dt
    big[n:n + m, n + m:] = np.eye(m)
    e = scipy.linalg.expm(big)
    phi, g1, g2 = e[:n, :n], e[:n, n:n + m], e[:n, n + m:]
    return phi, g1 - g2, g2


def _times(arr: np.ndarray, mat: np.ndarray) -> np.ndarray:
    """``arr @ mat.T`` over the last axis as one matrix product (``arr`` (..., k), ``mat`` (r, k))."""
    return (arr.reshape(-1, arr.shape[-1]) @ mat.T).reshape(*arr.shape[:-1], mat.shape[0])


def _default_block_size(nt: int, nn: int, p: int, m: int) -> int:
    """Balance the block-Toeplitz product (nt·L·p·m flops) against the Python loop over nt/L blocks."""
    per_block = 3e-6 + 2e-10 * nn * nn  # seconds per chained block (loop overhead + one product)
    per_flop = 1e-10
    size = np.sqrt(per_block / (per_flop * 2 * p * m))
    return int(np.clip(size, 8, 512))


def _block_recursion(phi: np.ndarray, ga: np.ndarray, gb: np.ndarray, c: np.ndarray, wr: np.ndarray,
                     x0: np.ndarray, size: int) -> np.ndarray:
    """Outputs ``C x[k]`` (nt, ncases, p) of ``x[k+1] = Φ x[k] + Γa w[k] + Γb w[k+1]`` in blocks of ``size``.

    Inside a block starting at ``X = x[bL]`` the outputs are ``y[bL+j] = C Φ^j X + Σ_i H(j, i) w[bL+i]``,
    with ``H(j, i) = C Φ^(j-1-i) Γa [i < j] + C Φ^(j-i) Γb [1 <= i <= j]``: the forced part of every block
    is one matrix product with the same (size·m x size·p) lower block-Toeplitz matrix, the free part one
    product with ``[C Φ^j]``, and only the block-start states are chained in a Python loop (nt / size steps).
    """
    nt, nc, m = wr.shape
    nn, p = phi.shape[0], c.shape[0]
    size = max(1, min(size, nt))
    nb = -(-nt // size)
    wp = np.zeros((nb * size + 1, nc, m))
    wp[:nt] = wr
    # powers: C Φ^j (j < size) and Φ^k Γ (k <= size)
    c_pow = np.empty((size, p, nn))
    c_pow[0] = c
    for j in range(1, size):
        c_pow[j] = c_pow[j - 1] @ phi
    g_pow = np.empty((size + 1, nn, 2 * m))
    g_pow[0] = np.hstack([ga, gb])
    for k in range(1, size + 1):
        g_pow[k] = phi @ g_pow[k - 1]
    markov = np.concatenate([c @ g_pow[:size], np.zeros((1, p, 2 * m))])  # (size + 1, p, 2m), last = 0
    jj, ii = np.meshgrid(np.arange(size), np.arange(size), indexing="ij")
    d = jj - ii
    coef = (markov[np.where(d >= 1, d - 1, size), :, :m]
            + markov[np.where((d >= 0) & (ii >= 1), d, size), :, m:])  # (j, i, p, m)
    toeplitz = coef.transpose(1, 3, 0, 2).reshape(size * m, size * p)
    rows = np.arange(size)
    g_state = g_pow[size - 1 - rows, :, :m] + np.where((rows >= 1)[:, None, None], g_pow[size - rows, :, m:], 0.0)
    g_state = g_state.transpose(0, 2, 1).reshape(size * m, nn)
    blocks = wp[:nb * size].reshape(nb, size, nc, m).transpose(0, 2, 1, 3).reshape(nb * nc, size * m)
    forced = blocks @ toeplitz  # (nb*nc, size*p)
    drive = (blocks @ g_state).reshape(nb, nc, nn) + wp[size::size] @ gb.T  # state change over each block
    phi_lt = np.linalg.matrix_power(phi, size).T
    start = np.empty((nb, nc, nn))
    x = np.asarray(x0, dtype=float)
    for blk in range(nb):
        start[blk] = x
        x = x @ phi_lt + drive[blk]
    free = start.reshape(nb * nc, nn) @ c_pow.transpose(2, 0, 1).reshape(nn, size * p)
    y = (forced + free).reshape(nb, nc, size, p).transpose(0, 2, 1, 3).reshape(nb * size, nc, p)
    return y[:nt]


def check_time_step(system: LinearSystem, dt: float, *, max_frequency: float | None = None,
                    samples_per_period: float = 10.0) -> float:
    """Raise :class:`AnalysisError` if ``dt`` resolves the highest relevant mode too coarsely.

    The relevant mode is the highest undamped natural frequency ``f`` of the system (at or below
    ``max_frequency`` when given: modes above the band of interest, such as stiff contact or FE
    modes, need not be resolved). ``dt`` must give at least ``samples_per_period`` samples per
    period of that mode, ``dt <= 1 / (samples_per_period f)``. This is about resolving the output
    (10 samples give peaks within about 5 %); the discretisation itself is exact and stable.

    Returns
    -------
    float
        The frequency ``f`` (Hz) that was checked (0 if no mode lies at or below the limit).
    """
    if not (np.isfinite(dt) and dt > 0):
        raise AnalysisError(f"dt={dt!r} s: expected a finite time step > 0")
    lam = scipy.linalg.eigvals(system.k, system.m)
    lam = lam[np.isfinite(lam)]
    freqs = np.sqrt(np.clip(lam.real, 0.0, None)) / (2 * np.pi)
    if max_frequency is not None:
        freqs = freqs[freqs <= max_frequency]
    f = float(freqs.max()) if freqs.size else 0.0
    if f > 0 and dt * f * samples_per_period > 1.0 + 1e-12:
        raise AnalysisError(
            f"dt={dt:.6g} s gives {1 / (dt * f):.3g} samples per period of the {f:.4g} Hz mode; "
            f"expected dt <= {1 / (samples_per_period * f):.6g} s ({samples_per_period:g} samples per period)")
    return f


def _uniform_step(t: np.ndarray) -> float:
    if t.ndim != 1 or t.size < 2 or not np.all(np.isfinite(t)):
        raise AnalysisError(f"t: expected a 1-D array of at least 2 finite times, got shape {t.shape}")
    dt = (t[-1] - t[0]) / (t.size - 1)
    if not dt > 0 or np.max(np.abs(np.diff(t) - dt)) > 1e-6 * dt:
        raise AnalysisError(f"t: expected uniformly increasing times; steps range from {np.diff(t).min():.6g} "
                            f"to {np.diff(t).max():.6g} s")
    return float(dt)


def time_response(
    system: LinearSystem,
    outputs: OutputSet,
    t: np.ndarray,
    w: np.ndarray,
    w_dot: np.ndarray | None = None,
    x0: np.ndarray | None = None,
    *,
    inputs: Sequence[str] | None = None,
    block_size: int | None = None,
) -> xr.Dataset:
    """Response of ``outputs`` to sampled inputs ``w`` (first-order hold between samples).

    Parameters
    ----------
    system
        The linear system.
    outputs
        The outputs (p rows).
    t
        Uniform sample times (nt,) in s.
    w
        Input samples (nt, m) in N or m, columns in the order of ``inputs``; an extra trailing axis
        (nt, m, ncases) runs several load cases in one recursion.
    w_dot
        Input rates (same shape as ``w``), used only for the ``E w'`` feedthrough; ``None`` takes
        :func:`numpy.gradient` of ``w``.
    x0
        Initial ``[q, q']`` (2n,) or (2n, ncases) at ``t[0]``; ``None`` starts at rest. With internal
        states q holds them too and q' only the second-order DOFs (``system.n_state`` values).
    inputs
        Names of the inputs that ``w``'s columns drive (keyword); ``None`` for all, in the system's order.
    block_size
        Steps per block of the recursion (keyword; see the module notes); ``None`` picks one from the
        model size. ``1`` is the plain step-by-step recursion. The result does not depend on it.

    Returns
    -------
    xarray.Dataset
        Variable ``y`` with dims ``time, output`` (plus ``case`` for a 3-D ``w``); coordinates
        ``time`` (s), ``quantity`` and ``unit`` per output; ``attrs`` with the step, hold and block size.
    """
    t = np.asarray(t, dtype=float)
    dt = _uniform_step(t)
    cols = _input_columns(system, inputs)
    _check_outputs(system, outputs)
    nt, nm, n = t.size, len(cols), system.n
    w = np.asarray(w, dtype=float)
    cases = w.ndim == 3
    if w.ndim not in (2, 3) or w.shape[:2] != (nt, nm):
        raise AnalysisError(f"w: shape {w.shape}, expected ({nt}, {nm}) or ({nt}, {nm}, ncases) for "
                            f"{nt} times and inputs {', '.join(system.inputs[j].name for j in cols)}")
    w3 = w if cases else w[:, :, None]
    nc = w3.shape[2]
    wr = np.ascontiguousarray(w3.transpose(0, 2, 1))  # (nt, ncases, m): rows for matrix products
    sub = OutputSet(outputs.names, outputs.quantities, outputs.sd, outputs.sv, outputs.sa,
                    outputs.td[:, cols], outputs.tv[:, cols])
    ss = _state_space(system, sub, cols)
    ns, nx = system.n_second, system.n_state
    x_phys = np.zeros((nx, nc))
    if x0 is not None:
        x0a = np.asarray(x0, dtype=float)
        x0a = x0a[:, None] if x0a.ndim == 1 else x0a
        if x0a.shape not in ((nx, 1), (nx, nc)):
            raise AnalysisError(f"x0: shape {np.shape(x0)}, expected ({nx},) or ({nx}, {nc}) = [q, q'] "
                                f"(q' of the {ns} second-order DOFs)")
        x_phys = x_phys + x0a
        x_phys[n:] -= ss.b[:ns] @ w3[0]  # state velocity v = q' - M^-1 B1 w
    if block_size is None:
        block_size = _default_block_size(nt, nx, len(outputs.names), nm)
    elif not (isinstance(block_size, (int, np.integer)) and block_size >= 1):
        raise AnalysisError(f"block_size={block_size!r}: expected an integer >= 1")
    phi, ga, gb = foh_discretise(ss.a, ss.b, dt)
    y = _block_recursion(phi, ga, gb, ss.c, wr, x_phys.T, int(block_size))
    attrs: dict[str, object] = {"dt": dt, "hold": "first-order (linear between samples)",
                                "block_size": int(block_size)}
    if system.hysteretic:
        attrs["hysteretic"] = "left out: hysteretic damping is frequency-domain only (use a Zener rubber model)"
    y += _times(wr, ss.d)
    if np.any(ss.e):
        if w_dot is None:
            wd = np.gradient(w3, dt, axis=0)
            attrs["w_dot"] = "numpy.gradient of the samples"
        else:
            wd = np.asarray(w_dot, dtype=float)
            if wd.shape != w.shape:
                raise AnalysisError(f"w_dot: shape {wd.shape}, expected {w.shape} like w")
            wd = wd if cases else wd[:, :, None]
            attrs["w_dot"] = "given"
        y += _times(np.ascontiguousarray(wd.transpose(0, 2, 1)), ss.e)
    y = y.transpose(0, 2, 1)
    return _dataset(outputs, t, y if cases else y[:, :, 0], cases, attrs)


def _dataset(outputs: OutputSet, t: np.ndarray, y: np.ndarray, cases: bool, attrs) -> xr.Dataset:
    dims = ("time", "output", "case") if cases else ("time", "output")
    coords = {
        "time": ("time", t, {"units": "s"}),
        "output": ("output", list(outputs.names)),
        "quantity": ("output", list(outputs.quantities)),
        "unit": ("output", list(outputs.units)),
    }
    if cases:
        coords["case"] = ("case", np.arange(y.shape[2]))
    return xr.Dataset({"y": (dims, y, {"long_name": "response", "units": "see coordinate unit"})},
                      coords=coords, attrs={"analysis": "time response", **attrs})
