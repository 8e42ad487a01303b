"""The peak of a frequency response over a grid, summing the modal series only where the peak can be.

:func:`grid_peak` gives ``max |H|`` over the grid of a :class:`~railvib.sweep.batch.StackedSystem` (the
grid's maximum, not an estimate): on each segment of :data:`SEGMENT` grid frequencies a bound of ``|H|``
says whether the segment can hold the peak, and only those that can are summed.
"""

from __future__ import annotations

import numpy as np

from railvib.analysis.frequency_response import MODAL_RTOL
from railvib.sweep.batch import _BLOCK, _CACHE, _N_CHECK, StackedSystem

SEGMENT = 16  # grid frequencies per segment


def grid_peak(stack: StackedSystem, o: int, i: int, omega: np.ndarray) -> tuple[np.ndarray, int]:
    """``max |H|`` over the grid ``omega`` per point, as ``frf_reduce(o, i, omega, max |H|)`` gives it, and
    the count of direct fallbacks; the modal sum is taken only where the peak can be.

    On each segment of :data:`SEGMENT` grid frequencies a pair's ``|β + iωα| / |c − ω² + iωd|`` is at
    most its numerator at the segment's top over its denominator's least value (a quadratic in ω²); their
    sum and the direct term bound ``|H|`` there. ``|H|`` taken exactly at the grid frequencies next to
    each pole is a lower bound of the peak, and the segments whose bound lies below it cannot hold it: the
    others are summed on every frequency. The result is the grid's maximum, not an estimate. The modal
    sum is checked against direct solves as :meth:`~railvib.sweep.batch.StackedSystem.frf_combine` checks it.
    """
    nf = omega.size
    if nf < 4 * SEGMENT or not np.all(np.diff(omega) > 0):
        return stack.frf_reduce(o, i, omega, lambda h: np.abs(h).max(axis=1))
    ca, cb, cc, cd, d, e = stack._pair_terms(o, i)
    bsz, kk = ca.shape
    starts = np.arange(0, nf, SEGMENT)
    seg = np.minimum(starts[:, None] + np.arange(SEGMENT), nf - 1)  # (segments, SEGMENT) grid indices
    lo2, hi = omega[starts] ** 2, omega[seg[:, -1]]
    check = np.unique(np.linspace(0, nf - 1, min(_N_CHECK, nf)).round().astype(int))
    out = np.empty(bsz)
    fallbacks = 0
    step = max(1, _BLOCK // max(1, starts.size * kk))
    for s0 in range(0, bsz, step):
        sl = slice(s0, min(bsz, s0 + step))
        terms = (ca[sl], cb[sl], cc[sl], cd[sl], d[sl], e[sl])
        b, c_, dd = cb[sl, None, :], cc[sl, None, :], cd[sl, None, :]
        x = np.clip(c_ - 0.5 * dd * dd, lo2[:, None], hi[:, None] ** 2)  # least |den|² at ω² = x
        with np.errstate(divide="ignore", invalid="ignore"):
            bound = (np.sqrt(ca[sl, None, :] ** 2 + (hi[:, None] * b) ** 2)
                     / np.sqrt((c_ - x) ** 2 + dd * dd * x)).sum(axis=-1)
        bound += (np.abs(d[sl]) + np.abs(e[sl].real))[:, None] * np.maximum(hi, 1.0)[None, :]
        near = np.searchsorted(omega, np.sqrt(np.abs(cc[sl])))  # the grid frequencies next to each pole
        probe = np.concatenate([np.clip(near, 0, nf - 1), np.clip(near - 1, 0, nf - 1),
                                np.broadcast_to(check, (near.shape[0], check.size))], axis=1)
        hp = _pair_sum(terms, omega[probe])
        low = np.abs(hp).max(axis=1)
        rows, segs = np.nonzero(~(bound < low[:, None] * (1 - 1e-9)))  # NaN bounds are summed too
        peak = low.copy()
        for r0 in range(0, rows.size, max(1, _CACHE // (SEGMENT * kk))):
            r, g = rows[r0:r0 + _CACHE // (SEGMENT * kk)], segs[r0:r0 + _CACHE // (SEGMENT * kk)]
            hs = _pair_sum(tuple(t[r] for t in terms), omega[seg[g]])
            np.maximum.at(peak, r, np.abs(hs).max(axis=1))
        ref = stack.frf_direct(o, i, omega[check], sl)
        diff = np.abs(hp[:, -check.size:] - ref).max(axis=1)
        with np.errstate(invalid="ignore", divide="ignore"):
            rel = np.where(peak > 0, diff / peak, np.where(diff > 0, np.inf, 0.0))
        bad = ~(np.nan_to_num(rel, nan=np.inf) <= MODAL_RTOL)
        if bad.any():
            peak[bad] = np.abs(stack.frf_direct(o, i, omega, np.flatnonzero(bad) + s0)).max(axis=1)
            fallbacks += int(bad.sum())
        out[sl] = peak
    return out, fallbacks


def _pair_sum(terms: tuple, w: np.ndarray) -> np.ndarray:
    """H (S, L) at the frequencies ``w`` (S, L) of rows whose pair terms ``(β, α, c, d, D, E)`` are (S, K)
    (and (S,) for the direct terms D, E): ``Σ (β + iωα) / (c − ω² + iωd) + D + iωE``."""
    beta, alpha, c, dd, d0, e0 = terms
    den_r = c[:, None, :] - (w * w)[..., None]
    den_i = dd[:, None, :] * w[..., None]
    g = den_r * den_r
    g += den_i * den_i
    np.reciprocal(g, out=g)
    den_r *= g
    den_i *= g
    coef = np.stack([beta, alpha], axis=-1)  # (S, K, 2)
    pr, pi = den_r @ coef, den_i @ coef
    h = np.empty(w.shape, complex)
    h.real = pr[..., 0] + w * pi[..., 1] + d0.real[:, None]
    h.imag = w * (pr[..., 1] + e0.real[:, None]) - pi[..., 0] + d0.imag[:, None]
    return h
