"""The check of a modal frequency response against direct solves at a few frequencies.

:func:`railvib.analysis.frequency_response.frf_array` sums complex modes; this module decides whether
that sum can be trusted. :func:`check_scale` takes what the check needs of the modes once per modal form
(remembered with it): the resolution limit of each (output, input) pair, the modes' frequencies where
the response peaks and the resonances ranked by how sensitive the sum is to them.
:func:`modal_discrepancy` then solves ``Z(ω) x = B0 + iω B1`` directly at ``_N_CHECK`` frequencies (the
grid's ends and the most sensitive resonances, :func:`check_points`) and returns the largest difference
relative to each pair's peak, and the pairs whose input does not reach their output (rounding noise in
both methods, below :data:`MODAL_ZERO` of what their modes could give).
"""

from __future__ import annotations

import math

import numpy as np

from railvib.core.system import LinearSystem, OutputSet

__all__ = ["MODAL_ZERO", "check_points", "check_scale", "check_solves", "modal_discrepancy"]

MODAL_ZERO = 1e-10
"""A pair whose modal sum and direct solves both stay below this fraction of what its modes could give
(``max_k |L_ik| max_k |R_kj| Σ_k 1/|iω − λ_k|`` at the check frequencies) is below resolution: returned
as 0.0 and left out of the check."""

_N_CHECK = 6  # check frequencies of the modal method
_TINY = float(np.finfo(float).tiny)
_max, _sum = np.maximum.reduce, np.add.reduce  # ndarray.max and .sum without their Python wrappers


def check_scale(wr: np.ndarray, wi: np.ndarray, lk: np.ndarray, lmag: np.ndarray, rmag: np.ndarray) -> tuple:
    """What :func:`modal_discrepancy` needs of the modes (λ = ``wr + i wi``, the kept poles ``lk`` and
    their ``|L_ik|`` (p × K) and ``|R_kj|`` (m × K)).

    ``MODAL_ZERO max_k |L_ik| max_k |R_kj|`` (p × m) and its largest value at any frequency (with
    ``Σ_k 1/|Re λ_k| ≥ Σ_k 1/|iω − λ_k|``); ``Re λ`` and ``Im λ`` of every mode; the kept poles'
    ``Im λ`` and ``|λ|`` (where a mode's response peaks); and the kept poles' ``Im λ``, the most
    sensitive first: the largest share, over the pairs, of a pole's resonance ``|r_k| / |Re λ_k|`` in
    the pair's largest one, times its quality factor ``|λ_k| / |Re λ_k|`` (how much a relative error
    of λ moves the response at the resonance).
    """
    limit0 = np.multiply.outer(_max(lmag, axis=1) * MODAL_ZERO, _max(rmag, axis=1))
    decay = np.abs(wr)
    reach_max = _sum(np.reciprocal(decay)) if np.count_nonzero(decay) == decay.size else math.inf  # an undamped mode: infinite
    mag = np.abs(lk)
    decay = np.maximum(np.abs(lk.real), 1e-12 * mag + _TINY)
    resonance = lmag[:, None, :] * (rmag / decay)  # (p, m, K)
    top = _max(resonance, axis=2, keepdims=True)
    resonance /= np.maximum(top, _TINY, out=top)
    sensitivity = _max(resonance, axis=(0, 1))  # the largest share
    sensitivity *= mag / decay  # a relative error of λ, times the quality factor
    # the peak's frequencies from the kept poles only: a conjugate's negative Im λ is off the grid, its |λ| the same
    im = lk.imag
    return (limit0, reach_max * limit0, wr, wi, np.concatenate((im, mag)), im[np.argsort(-sensitivity, kind="stable")])


def modal_discrepancy(system, out, cols, omega, h_modal, scale) -> tuple[float, np.ndarray]:
    """Largest |H_modal − H_direct| at a few frequencies, relative to each pair's peak, and the pairs
    below resolution.

    ``h_modal`` is (p, m, nf); ``scale`` is :func:`check_scale`'s. The peak of a pair is its largest
    ``|H_modal|`` at the check frequencies and at the two frequencies of the grid on either side of
    each mode's ``Im λ`` and ``|λ|``, where the response of a mode peaks: never above the peak over the
    whole grid, so the check is never more lenient than against that one. A modal sum that is not
    finite there fails it (``H_modal = W G`` is finite wherever ``W`` is and no ``1/g`` is zero, which
    happens only at an undamped mode's ``|λ|``). A pair is below resolution when its modal sum over all
    frequencies and its direct solves at the check frequencies both stay under ``MODAL_ZERO`` of what
    its modes could give at the check frequencies if each linked its output to its input,
    ``max_k |L_ik| max_k |R_kj| max_ω Σ_k 1/|iω − λ_k|``: its input does not reach its output (a
    symmetric vehicle's vertical output and lateral input) and both methods return rounding noise.
    Those pairs are left out of the discrepancy.
    """
    limit0, limit_max, lam_re, lam_im, targets, resonances = scale
    idx, sub = check_points(omega, targets, resonances)
    k = idx.size
    h_ref = check_solves(system, out, cols, omega[idx])
    sampled = h_modal[..., sub]  # the check frequencies first
    peak = _max(np.abs(sampled), axis=-1)
    diff = sampled[..., :k]
    diff = _max(np.abs(np.subtract(diff, h_ref, out=diff)), axis=-1)
    zero = None
    if (peak <= limit_max).any():  # a pair may be below resolution
        reach = _max(_sum(1.0 / np.hypot(omega[idx, None] - lam_im, lam_re), axis=1))
        limit = reach * limit0
        zero = (peak <= limit) & (_max(np.abs(h_ref), axis=-1) <= limit) & np.isfinite(limit)
        if zero.any():  # candidates: their peak over the whole grid decides
            zero[zero] = _max(np.abs(h_modal[zero]), axis=-1) <= limit[zero]
            diff[zero] = 0.0
    # a zero peak with a zero difference is no discrepancy; with any, an infinite one
    rel = float(_max(diff / np.maximum(peak, _TINY), axis=None))
    if math.isnan(rel) or not math.isfinite(_sum(peak, axis=None)):
        rel = math.inf
    return rel, (np.zeros(peak.shape, bool) if zero is None else zero)


def check_points(omega: np.ndarray, targets: np.ndarray, resonances: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The check frequencies' indices and those of the peak's samples (the check frequencies first).

    The check frequencies are the grid's first and last and the grid frequencies nearest the
    ``resonances`` (the most important first) inside the grid, ``_N_CHECK`` in all, topped up with
    evenly spaced ones: a modal sum is most sensitive to its poles at their resonances, where a pole
    off by 1e-6 of its value moves the response by a thousand times more than far from it. The
    samples of the peak are the two grid frequencies on either side of each of ``targets``. The grid
    may be in any order.
    """
    nf = omega.size
    order, om = None, omega
    if nf > 1 and not (omega[1:] >= omega[:-1]).all():
        order = np.argsort(omega)
        om = omega[order]
    i = np.searchsorted(om, targets)
    near = np.concatenate([np.maximum(i - 1, 0), np.minimum(i, nf - 1)])
    if nf <= _N_CHECK:
        idx = np.arange(nf)
    else:
        inside = resonances[(resonances >= om[0]) & (resonances <= om[-1])]
        j = np.minimum(np.searchsorted(om, inside), nf - 1)
        j -= (inside - om[np.maximum(j - 1, 0)]) < (om[j] - inside)  # the nearer neighbour
        chosen = [0, nf - 1]
        for jj in (j if order is None else order[j]).tolist():
            if len(chosen) == _N_CHECK:
                break
            if jj not in chosen:
                chosen.append(jj)
        if len(chosen) < _N_CHECK:
            for jj in np.linspace(0, nf - 1, _N_CHECK).round().astype(int).tolist():
                if len(chosen) < _N_CHECK and jj not in chosen:
                    chosen.append(jj)
        idx = np.array(chosen)
    return idx, np.concatenate([idx, near if order is None else order[near]])


def check_solves(system: LinearSystem, out: OutputSet, cols: list[int], omega: np.ndarray) -> np.ndarray:
    """H (p, m, k) at a few frequencies by dense solves of ``Z(ω) x = B0 + iω B1`` (no hysteretic
    terms: those systems never reach the modal check)."""
    b0, b1, td, tv = system.b0, system.b1, out.td, out.tv
    if cols != list(range(b0.shape[1])):
        b0, b1, td, tv = b0[:, cols], b1[:, cols], td[:, cols], tv[:, cols]
    w = omega[:, None, None]
    w2 = -(w * w)
    z = np.empty((omega.size, system.n, system.n), complex)
    np.multiply(w2, system.m, out=z.real)
    z.real += system.k
    np.multiply(w, system.c, out=z.imag)
    rhs = np.empty((omega.size, *b0.shape), complex)
    rhs.real[:] = b0
    np.multiply(w, b1, out=rhs.imag)
    s = np.empty((omega.size, *out.sd.shape), complex)  # Sd + iω Sv − ω² Sa
    np.multiply(w2, out.sa, out=s.real)
    s.real += out.sd
    np.multiply(w, out.sv, out=s.imag)
    h = s @ np.linalg.solve(z, rhs)
    h.real += td
    h.imag += w * tv
    return h.transpose(1, 2, 0)
