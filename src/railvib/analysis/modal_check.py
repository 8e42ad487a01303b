"""The check of a modal frequency response against direct solves at a few frequencies.

:func:`railvib.analysis.frequency_response.frf_array` sums complex modes; this module decides whether
that sum can be trusted. Once per modal form (remembered with it), :func:`check_scale` takes what the
check needs of the modes: the resolution limit of each (output, input) pair, the modes' frequencies
where the response peaks and the resonances ranked by how sensitive the sum is to them; and
:func:`check_matrices` stacks the system's matrices by power of ``iω``. :func:`modal_discrepancy` then
solves ``Z(ω) x = B0 + iω B1`` directly at ``_N_CHECK`` frequencies (the grid's ends and the most
sensitive resonances, :func:`check_points`; :func:`check_solves` forms every matrix at every one of
them in one product) and returns the largest difference relative to each pair's peak, and the pairs
whose input does not reach their output (rounding noise in both methods, below :data:`MODAL_ZERO` of
what their modes could give).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from railvib.core.system import LinearSystem, OutputSet

__all__ = ["MODAL_ZERO", "check_matrices", "check_points", "check_scale", "check_solves", "modal_discrepancy"]

MODAL_ZERO = 1e-10
"""A pair whose modal sum and direct solves both stay below this fraction of what its modes could give
(``max_k |L_ik| max_k |R_kj| Σ_k 1/|iω − λ_k|`` at the check frequencies) is below resolution: returned
as 0.0 and left out of the check."""

_N_CHECK = 6  # check frequencies of the modal method
_TINY = float(np.finfo(float).tiny)
_max, _sum = np.maximum.reduce, np.add.reduce  # ndarray.max and .sum without their Python wrappers
_any, _all = np.logical_or.reduce, np.logical_and.reduce


def check_scale(wr: np.ndarray, wi: np.ndarray, lk: np.ndarray, lmag: np.ndarray, rmag: np.ndarray) -> tuple:
    """What :func:`modal_discrepancy` needs of the modes (λ = ``wr + i wi``, the kept poles ``lk`` and
    their ``|L_ik|`` (p × K) and ``|R_kj|`` (m × K)).

    ``MODAL_ZERO max_k |L_ik| max_k |R_kj|`` (p × m) and its largest value at any frequency (with
    ``Σ_k 1/|Re λ_k| ≥ Σ_k 1/|iω − λ_k|``); ``Re λ`` and ``Im λ`` of every mode; the kept poles'
    ``Im λ`` and ``|λ|`` (where a mode's response peaks); and the kept poles (their indices), the most
    sensitive first: the largest share, over the pairs, of a pole's resonance ``|r_k| / |Re λ_k|`` in
    the pair's largest one, times its quality factor ``|λ_k| / |Re λ_k|`` (how much a relative error
    of λ moves the response at the resonance).
    """
    # _operand_kernel.c's operands() computes the same: a change here is a change there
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
    return (limit0, reach_max * limit0, wr, wi, np.concatenate((im, mag)),
            tuple(np.negative(sensitivity, out=sensitivity).argsort(kind="stable").tolist()))


def modal_discrepancy(omega: np.ndarray, h_modal: np.ndarray, scale: tuple) -> tuple[float, np.ndarray | None]:
    """Largest |H_modal − H_direct| at a few frequencies, relative to each pair's peak, and the pairs
    below resolution (``None`` where there are none).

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
    limit0, limit_max, lam_re, lam_im, targets, ranked, coef, dims = scale
    idx, sub = check_points(omega, targets, ranked)
    k = idx.size
    h_ref = check_solves(coef, dims, omega[idx])
    sampled = h_modal[..., sub]  # the check frequencies first
    peak = _max(np.abs(sampled), axis=-1)
    diff = sampled[..., :k]
    diff = _max(np.abs(np.subtract(diff, h_ref, out=diff)), axis=-1)
    zero = None
    if _any(peak <= limit_max, axis=None):  # a pair may be below resolution
        reach = _max(_sum(1.0 / np.hypot(omega[idx, None] - lam_im, lam_re), axis=1))
        limit = reach * limit0
        zero = (peak <= limit) & (_max(np.abs(h_ref), axis=-1) <= limit) & np.isfinite(limit)
        if zero.any():  # candidates: their peak over the whole grid decides
            zero[zero] = _max(np.abs(h_modal[zero]), axis=-1) <= limit[zero]
            diff[zero] = 0.0
        if not zero.any():
            zero = None
    # a zero peak with a zero difference is no discrepancy; with any, an infinite one
    rel = float(_max(np.divide(diff, np.maximum(peak, _TINY), out=diff), axis=None))
    if math.isnan(rel) or not math.isfinite(_sum(peak, axis=None)):
        rel = math.inf
    return rel, zero


def check_points(omega: np.ndarray, targets: np.ndarray, ranked: Sequence[int]) -> tuple[np.ndarray, np.ndarray]:
    """The check frequencies' indices and those of the peak's samples (the check frequencies first).

    ``targets`` are the kept poles' ``Im λ`` (K) then their ``|λ|`` (K); ``ranked`` the kept poles
    (indices into the first half), the most sensitive first. The check frequencies are the grid's
    first and last and the grid frequencies nearest the ranked poles' ``Im λ`` inside the grid,
    ``_N_CHECK`` in all, topped up with evenly spaced ones: a modal sum is most sensitive to its poles
    at their resonances, where a pole off by 1e-6 of its value moves the response by a thousand times
    more than far from it. The samples of the peak are the two grid frequencies on either side of each
    of ``targets``. The grid may be in any order.
    """
    nf = omega.size
    order, om = None, omega
    if nf > 1 and not _all(omega[1:] >= omega[:-1]):
        order = np.argsort(omega)
        om = omega[order]
    near = om.searchsorted(targets)
    near = np.concatenate((near - 1, near))  # the grid frequencies below and above each target
    np.minimum(np.maximum(near, 0, out=near), nf - 1, out=near)
    pos = near.tolist()
    if nf <= _N_CHECK:
        idx = list(range(nf))
    else:
        idx = [0, nf - 1]
        nt, tg, at = targets.size, targets.tolist(), om[near].tolist()  # the targets, their neighbours' frequencies
        first, last = float(om[0]), float(om[-1])
        for kk in ranked:
            r = tg[kk]
            if not first <= r <= last:
                continue
            jj = pos[kk] if (r - at[kk]) < (at[nt + kk] - r) else pos[nt + kk]  # the nearer neighbour
            if order is not None:
                jj = int(order[jj])
            if jj not in idx:
                idx.append(jj)
                if len(idx) == _N_CHECK:
                    break
        if len(idx) < _N_CHECK:
            for jj in np.linspace(0, nf - 1, _N_CHECK).round().astype(int).tolist():
                if len(idx) < _N_CHECK and jj not in idx:
                    idx.append(jj)
    k = len(idx)
    sub = np.empty(k + near.size, near.dtype)
    sub[:k] = idx
    sub[k:] = near if order is None else order[near]
    return sub[:k], sub


def check_matrices(system: LinearSystem, out: OutputSet, cols: list[int]) -> tuple[np.ndarray, tuple[int, int, int]]:
    """What :func:`check_solves` needs of the system: ``[K B0 Sd Td; C B1 Sv Tv; M 0 Sa 0]`` (3 × X,
    complex), the coefficients of ``1, iω, (iω)²`` in ``Z(ω)``, ``B0 + iω B1``, ``Sd + iω Sv − ω² Sa``
    and ``Td + iω Tv`` side by side, and ``(n, p, m)``. No hysteretic terms: those systems never reach
    the modal check."""
    # _operand_kernel.c's check_stack() writes the same: a change here is a change there
    b0, b1, td, tv = system.b0, system.b1, out.td, out.tv
    if cols != list(range(b0.shape[1])):
        b0, b1, td, tv = b0[:, cols], b1[:, cols], td[:, cols], tv[:, cols]
    n, (p, m) = system.n, td.shape
    e1, e2, e3 = _ends(n, p, m)
    coef = np.zeros((3, e3 + p * m), complex)
    re = coef.real  # slices written in place: fewer calls than concatenating the blocks
    re[0, :e1], re[1, :e1], re[2, :e1] = system.k.reshape(-1), system.c.reshape(-1), system.m.reshape(-1)
    re[0, e1:e2], re[1, e1:e2] = b0.reshape(-1), b1.reshape(-1)
    re[0, e2:e3], re[1, e2:e3], re[2, e2:e3] = out.sd.reshape(-1), out.sv.reshape(-1), out.sa.reshape(-1)
    re[0, e3:], re[1, e3:] = td.reshape(-1), tv.reshape(-1)
    return coef, (n, p, m)


def _ends(n: int, p: int, m: int) -> tuple[int, int, int]:
    """Where ``Z`` (n × n), ``B`` (n × m) and the output rows (p × n) end in a row of the check's stack
    (the feedthrough, p × m, follows)."""
    return n * n, n * (n + m), n * (n + m) + p * n


def check_solves(coef: np.ndarray, dims: tuple[int, int, int], omega: np.ndarray) -> np.ndarray:
    """H (p, m, k) at a few frequencies by dense solves of ``Z(ω) x = B0 + iω B1``
    (``coef`` and ``dims`` from :func:`check_matrices`): every matrix at every frequency is one
    product of the powers of ``iω`` with ``coef``."""
    n, p, m = dims
    s = 1j * omega
    pw = np.empty((omega.size, 3), complex)
    pw[:, 0] = 1.0
    pw[:, 1] = s
    pw[:, 2] = s * s  # −ω² with a zero imaginary part
    mats = pw @ coef  # (k, X): Z, B0 + iω B1, the output rows and the feedthrough at each frequency
    e1, e2, e3 = _ends(n, p, m)
    x = np.linalg.solve(mats[:, :e1].reshape(-1, n, n), mats[:, e1:e2].reshape(-1, n, m))
    h = mats[:, e2:e3].reshape(-1, p, n) @ x
    h += mats[:, e3:].reshape(-1, p, m)
    return h.transpose(1, 2, 0)
