"""The modal sum of a real system's frequency response, in real arithmetic over the conjugate pairs.

A real first-order system diagonalised as ``ξ' = λ ξ + R w``, ``y = L ξ + D w + E w'`` has the
frequency response ``H(ω) = Σ_k r_k / (iω − λ_k) + D + iω E`` with the residues ``r_k = L_k R_k``
(p × m). Its complex poles come in conjugate pairs with conjugate residues, so each pair sums to::

    r/(iω − λ) + r̄/(iω − λ̄) = (iω α + β) g(ω),    α = 2 Re r,   β = −2 Re(r λ̄),
    g(ω) = 1 / (|λ|² − ω² − 2iω Re λ),

and a real pole is the same expression with half the weights (``α = r``, ``β = −r λ``; the
denominator is ``(iω − λ)²``). Only the poles with ``Im λ ≥ 0`` are evaluated, and the residues
``α``, ``β`` are real, so with ``G = [g; iω g; 1; iω]`` (K × nf, complex) and ``W = [β, α, D, E]``
(p·m × K, real)::

    H = W G,

one **real** matrix product on the interleaved real and imaginary parts of ``G``: half the
arithmetic of the complex product over all poles, and the result comes out in the ``(output, input,
frequency)`` layout the callers return.

The denominators ``1/g`` come from one small real matrix product of their coefficients with
``[1; iω; −ω²]`` (numpy's scattered writes into the real and imaginary parts of a complex array cost
twice as much); then one complex reciprocal and one product by ``iω`` per pole and frequency.

``G`` is written into a buffer each thread keeps (``_CHUNK_BYTES``, or 64 frequencies of a model
with more than a thousand poles; more frequencies are taken in chunks of that size): fresh pages of a
large temporary (a page fault each, and the zeroing behind it) cost more than the arithmetic at these
sizes, and one reciprocal, one product and one matrix product per chunk cost less than the same work
in blocks of a few hundred frequencies.
"""

from __future__ import annotations

import threading

import numpy as np

__all__ = ["evaluate", "modal_sum", "operands", "weights"]

_CHUNK_BYTES = 2 * 2**20  # G of one chunk of frequencies, the most a thread's buffer holds
_buffers = threading.local()  # each thread's G buffer (complex, grown to the largest chunk asked for)


def modal_sum(lam: np.ndarray, left: np.ndarray, right: np.ndarray, d: np.ndarray, e: np.ndarray,
              omega: np.ndarray) -> np.ndarray:
    """``H(ω) = Σ_k L_k R_k / (iω − λ_k) + D + iω E`` of a real system, as an array ``(p, m, nf)``.

    Parameters
    ----------
    lam
        Eigenvalues (N,) of a real state matrix: complex ones in exact conjugate pairs, as LAPACK's
        real eigensolver returns them.
    left, right
        ``L`` (p × N) and ``R`` (N × m), the output and input factors of the modes.
    d, e
        Real feedthrough matrices (p × m) of ``w`` and ``w'``.
    omega
        Circular frequencies (nf,) in rad/s.

    Returns
    -------
    numpy.ndarray
        ``H``, complex and C-contiguous ``(p, m, nf)``.

    Raises
    ------
    ValueError
        When the eigenvalues are not closed under conjugation (the state matrix was not real).
    """
    return evaluate(operands(lam, left, right, d, e), omega)


def operands(lam: np.ndarray, left: np.ndarray, right: np.ndarray, d: np.ndarray, e: np.ndarray) -> tuple:
    """The frequency-independent part of :func:`modal_sum` (arguments as there), which :func:`evaluate`
    takes: :func:`weights` of the poles with ``Im λ ≥ 0`` after checking that the others are their
    conjugates."""
    upper = lam.imag > 0
    if np.count_nonzero(upper) != np.count_nonzero(lam.imag < 0) or not np.array_equal(
            np.sort_complex(lam[upper]), np.sort_complex(np.conj(lam[lam.imag < 0]))):
        raise ValueError("modal_sum: the eigenvalues are not in conjugate pairs (expected a real state matrix)")
    keep = upper | (lam.imag == 0)
    lk = lam[keep]
    rf = right[keep] * (2.0 - (lk.imag == 0))[:, None]  # a pair counts both of its poles
    return weights(lk, left[:, keep], np.conj(rf).T, d, e)


def weights(lk: np.ndarray, lc: np.ndarray, zc: np.ndarray, d: np.ndarray, e: np.ndarray) -> tuple:
    """:func:`evaluate`'s operands from the poles with ``Im λ ≥ 0`` only (each pair's upper pole and
    the real poles, ``lk``, K) and their factors: ``L = lc`` (p × K, complex) and ``h R = conj(zc)``
    (``zc`` m × K, complex) with ``h = 2`` for a pair (it counts both of its poles) and 1 for a real
    pole. With ``L = lx + i ly`` and ``zc = zr + i zi`` the weights are ``α = h Re r = lx zr + ly zi``,
    ``τ = h Im r = ly zr − lx zi`` (one complex product ``L conj(zc)``) and
    ``β = −h Re(r λ̄) = −(α Re λ + τ Im λ)`` for each pole's outer products.

    Returns ``W`` (p·m × 2K + 1, or 2K + 2 with ``E``), the coefficients of the poles' denominators
    (:func:`_denominators`) and the shape ``(p, m)``.
    """
    # _operand_kernel.c's operands() computes the same (and _denominators'): a change here is a change there
    p, nm = d.shape
    nk = lk.size
    has_e = np.count_nonzero(e) > 0  # NaN counts, as any() would
    kk = 2 * nk + 1 + has_e
    w = np.empty((p * nm, kk))
    w3 = w.reshape(p, nm, kk)  # (output, input, column): each pole's weights are written in place
    r = lc[:, None, :] * np.conj(zc)  # α + iτ, (p, m, K)
    w3[:, :, nk:2 * nk] = r.real
    np.negative((r * np.conj(lk)).real, out=w3[:, :, :nk])  # β = −Re(r λ̄) = −(α Re λ + τ Im λ)
    w3[:, :, 2 * nk] = d
    if has_e:
        w3[:, :, 2 * nk + 1] = e
    return w, _denominators(lk), (p, nm)


def _denominators(lk: np.ndarray) -> np.ndarray:
    """Coefficients (K × 3) of ``1/g = |λ|² − ω² − 2iω Re λ`` in the interleaved real and imaginary
    parts of ``[1; iω; −ω²]`` (:func:`_powers`). Each part has at most two non-zero terms, so the
    product rounds as their direct evaluation."""
    den = np.empty((lk.size, 3))
    re, im = lk.real, lk.imag
    np.add(re * re, im * im, out=den[:, 0])
    np.multiply(re, -2.0, out=den[:, 1])
    den[:, 2] = 1.0
    return den


def _powers(iw: np.ndarray) -> np.ndarray:
    """``[1; iω; −ω²]`` (3 × 2nf) from ``iω``: real and imaginary parts interleaved, a complex array's
    real view (``iω · iω`` is ``−ω²`` exactly, with a zero imaginary part)."""
    pw = np.empty((3, iw.size), complex)
    pw[0] = 1.0
    pw[1] = iw
    np.multiply(iw, iw, out=pw[2])
    return pw.view(float)


def _buffer(size: int) -> np.ndarray:
    """This thread's complex buffer of at least ``size`` elements (its contents are left as they were)."""
    buf = getattr(_buffers, "g", None)
    if buf is None or buf.size < size:
        buf = _buffers.g = np.empty(size, complex)
    return buf


def evaluate(ops: tuple, omega: np.ndarray) -> np.ndarray:
    """``H`` (p, m, nf) at ``omega`` from :func:`operands`: ``W G`` in chunks of frequencies.

    In each chunk, one small real product writes ``1/g`` into ``G``, one reciprocal turns it into
    ``g`` in place, one product gives ``iω g`` and one real matrix product ``W G`` the chunk of ``H``.
    """
    w, den, (p, nm) = ops
    nk, kk, nf = den.shape[0], w.shape[1], omega.size
    h = np.empty((p * nm, nf), complex)
    hv = h.view(float)
    chunk = min(nf, max(64, _CHUNK_BYTES // (16 * kk)))
    g = _buffer(kk * chunk)[:kk * chunk].reshape(kk, chunk)  # every row is written before it is read
    gv = g.view(float)
    g[2 * nk] = 1.0
    iw = 1j * omega
    has_e = kk == 2 * nk + 2
    for start in range(0, nf, chunk):
        stop = min(nf, start + chunk)
        n = stop - start
        pole = g[:nk, :n]
        np.matmul(den, _powers(iw[start:stop]), out=gv[:nk, :2 * n])  # 1/g
        np.reciprocal(pole, out=pole)
        np.multiply(pole, iw[start:stop], out=g[nk:2 * nk, :n])
        if has_e:
            g[2 * nk + 1, :n] = iw[start:stop]
        np.matmul(w, gv[:, :2 * n], out=hv[:, 2 * start:2 * stop])
    return h.reshape(p, nm, nf)
