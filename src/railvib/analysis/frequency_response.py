"""Frequency response functions of a :class:`~railvib.core.system.LinearSystem`.

For harmonic inputs ``w = W e^{iωt}`` the outputs are ``y = H(ω) W`` with, from the equation of
motion ``M q'' + C q' + K q = B0 w + B1 w'``::

    Z(ω) = K + iω C − ω² M,    X = Z⁻¹ (B0 + iω B1),
    H(ω) = (Sd + iω Sv − ω² Sa) X + Td + iω Tv.

Two methods give the same ``H``:

``"direct"``
    One complex dense solve per frequency, done as stacked :func:`numpy.linalg.solve` calls on
    ``(frequency, n, n)`` blocks. The reference path: exact up to rounding, O(nf n³).
``"modal"`` (default)
    Superposition of complex modes, O(n³) once plus O(nf · n · p · m): the residues (p·m × n, real)
    times the pole terms of the upper-half-plane poles (n × nf), one real matrix product over each
    conjugate pair's ``(iω α + β) / (|λ|² − ω² − 2iω Re λ)`` (:mod:`railvib.analysis.modal_sum`).
    Which first-order form is diagonalised depends on the mass matrix:

    - **diagonal** (lumped and modal bodies: rigid bodies and free–free beam modes of unit modal
      mass, every built-in vehicle): the physical state ``x = [q, q' − M⁻¹B1 w]``, M⁻¹ a row
      scaling, balanced by a diagonal similarity (LAPACK ``dgebal``). Measured on random networks
      of 10–100 DOFs (masses 50 kg – 50 t, springs 1e5 – 1e8 N/m) it is as accurate as the modal
      state below or more (1e-12 – 8e-11 of the peak against 1e-11 – 3e-10), and it needs no
      generalised eigenproblem;
    - **full and symmetric with K** (FE carbodies reduced by Guyan or Craig–Bampton): the real
      undamped modes ``Φ`` (``ΦᵀMΦ = I``, ``ΦᵀKΦ = Ω²``) first transform the system; the damping is
      kept as the **full** projected matrix ``ΦᵀCΦ`` (suspension dampers couple the modes), and the
      first-order form in the scaled modal state ``x = [Ω η, η' − ΦᵀB1 w]`` is diagonalised: scaling
      the displacement part by ``Ω`` keeps the eigenvector matrix close to unitary for light damping
      (diagonalising the raw state matrix of an FE model lost digits);
    - otherwise: the balanced state matrix of :meth:`~railvib.core.system.LinearSystem.state_space`.

    The residues come from LAPACK's real eigenvectors (a conjugate pair's ``x ± iy`` is two real
    columns) and one real LU factorisation, which also gives the condition estimate.

    The modal result is checked (:mod:`railvib.analysis.modal_check`): when the eigenvector matrix
    has a condition number above ``MODAL_MAX_CONDITION`` (near-defective modes: critical damping,
    undamped rigid-body modes), or
    when direct solves at six check frequencies (the grid's ends and the resonances the sum is most
    sensitive to) differ by more than ``MODAL_RTOL`` of the peak ``|H|`` (sampled where the modes
    peak), the function falls back to ``"direct"`` and says so in ``attrs``. A pair whose input does
    not reach its output (a symmetric vehicle's vertical output and lateral input) is rounding noise
    in both methods: below ``MODAL_ZERO`` of what its modes could give, it is returned as 0.0 and left
    out of the check (``attrs["modal_zero_pairs"]`` counts them).

Internal states (Maxwell branches, see :mod:`railvib.core.system`) are a first-order part of the
state: ``"direct"`` solves the augmented ``Z(ω)`` (the branch rows are ``k + iωc`` on the stroke, which
eliminated give the branch's dynamic stiffness ``k iωc / (k + iωc)``); ``"modal"`` transforms the
second-order DOFs by their undamped modes, keeps the strokes physical and balances the result.

Hysteretic damping (``system.kh``, ``b0h``, and the outputs' ``sh``, ``th``: the loss part of mounts
with a loss factor) enters ``Z(ω)`` as ``i Kh``: complex stiffness, so those systems are solved by
``"direct"`` (the modal method falls back and says so).

:func:`frf_array` is the array path for scripts and batches (the same numbers, no Dataset): ``H`` as
a complex array ``(output, input, frequency)``; :func:`frequency_response` wraps it with labels and units.
The undamped modes, the complex modes and the modal sum's operands are remembered by the content of the
matrices they come from (:mod:`railvib.analysis.eigen_memo`): the same system asked again, for other
frequencies or other outputs, skips its eigensolutions; a changed matrix is a new key.

Accuracy is relative to the peak of each (output, input) pair over the frequencies asked for:
deep in a roll-off (a long chain's transmissibility falls far below the peak) the modal sum of
residues cannot resolve values below about ``1e-12`` of the peak; ask for ``"direct"`` there.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import scipy.linalg
import xarray as xr

from railvib.analysis import eigen_memo, modal_check, modal_sum
from railvib.analysis.modal_check import MODAL_ZERO
from railvib.core import coupling
from railvib.core.system import LinearSystem, OutputSet
from railvib.errors import AnalysisError, ModelError

_lapack = scipy.linalg.lapack  # the LAPACK wrappers, resolved once: a first call makes a dozen of these calls
_sygvd, _geev_f, _getrf, _getrs, _gecon, _lange, _gebal = (
    _lapack.dsygvd, _lapack.dgeev, _lapack.dgetrf, _lapack.dgetrs, _lapack.dgecon, _lapack.dlange, _lapack.dgebal)

__all__ = ["MODAL_MAX_CONDITION", "MODAL_RTOL", "MODAL_ZERO", "ModalForm", "frequency_response", "frf_array", "modal_form"]

_max = np.maximum.reduce  # ndarray.max without its Python wrapper

MODAL_MAX_CONDITION = 1e8
"""Largest condition number of the (column-normalised) eigenvector matrix the modal method accepts
(LAPACK's 1-norm estimate for the real matrix ``[Re v, Im v]``, see :func:`_condition`)."""

MODAL_RTOL = 1e-8
"""Largest discrepancy, relative to the peak ``|H|``, between modal and direct at the check frequencies."""

_CHUNK_BYTES = 64 * 2**20  # memory per frequency block of intermediate arrays
_PART_MAX_DOFS = 128  # systems up to this size are split into their connected parts (a few dense products)


@dataclass(frozen=True, eq=False)
class ModalForm:
    """A first-order system diagonalised as ``x = V ξ``: ``ξ' = λ ξ + R w``, ``y = L ξ + D w + E w'``.

    Attributes
    ----------
    lam
        Complex eigenvalues (N,) in rad/s.
    vectors
        Eigenvectors ``V`` (N x N) of the (scaled) state matrix ``a`` (columns of unit norm).
    a, b, c, d, e
        The real first-order form the modes diagonalise; ``x' = a x + b w``, ``y = c x + d w + e w'``.
    left, right
        ``L = c V`` (p x N) and ``R = V⁻¹ b`` (N x m).
    condition
        Condition number of ``V`` (1-norm, LAPACK's estimate).
    basis
        ``"undamped modes"`` (scaled modal state) or ``"state space"`` (balanced physical state).
    """

    lam: np.ndarray
    vectors: np.ndarray
    a: np.ndarray
    b: np.ndarray
    c: np.ndarray
    d: np.ndarray
    e: np.ndarray
    left: np.ndarray
    right: np.ndarray
    condition: float
    basis: str


def _is_symmetric(a: np.ndarray) -> bool:
    """Symmetric to 1e-12 of the largest entry (assembled matrices carry rounding in their off-diagonals)."""
    if (a == a.T).all():
        return True
    asym = a - a.T
    return bool(_max(np.abs(asym, out=asym), axis=None) <= 1e-12 * max(_max(np.abs(a), axis=None), 1e-300))


def _first_order(system: LinearSystem, out: OutputSet, cols: list[int], idx: np.ndarray | None = None) -> tuple:
    """The real first-order form ``a, b, c, d, e`` the modes diagonalise, the modes of ``a``
    (:func:`_real_modes`) and its basis (see the module notes for which system gets which).

    ``idx``: the DOFs the form keeps (:func:`_observed_part`); ``None`` for all. The general state
    space (a mass matrix neither diagonal nor symmetric with K) keeps every DOF.
    """
    if system.n_internal:
        form, basis = _undamped_first_order_internal(system, out, cols), "undamped modes"
    else:
        arrays = _part_arrays(system, out, cols, idx)
        form, basis = _lumped_first_order(*arrays), "state space"
        if form is None:
            form, basis = _undamped_first_order(*arrays), "undamped modes"
    if form is not None:
        return (*form, basis)
    sub = OutputSet(out.names, out.quantities, out.sd, out.sv, out.sa, out.td[:, cols], out.tv[:, cols])
    ss = _state_space(system, sub, cols)
    a, (scale, _perm) = scipy.linalg.matrix_balance(ss.a, permute=False, separate=True)
    modes = eigen_memo.memo("modes of a real state matrix", (a,), lambda: _real_modes(a))
    return a, ss.b / scale[:, None], ss.c * scale[None, :], ss.d, ss.e, modes, "state space"


def _lumped_first_order(m, c, k, b0, b1, sd, sv, sa, td, tv):
    """The balanced state space of a system whose mass matrix is diagonal and positive, and its modes;
    ``None`` for any other mass matrix (arguments: :func:`_part_arrays`).

    ``x = [q, q' − M⁻¹B1 w]`` as :meth:`~railvib.core.system.LinearSystem.state_space`, with M⁻¹ a
    row scaling, then balanced by a diagonal similarity (LAPACK ``dgebal``, scaling only: exact in
    floating point) as :func:`scipy.linalg.matrix_balance` does.
    """
    n = m.shape[0]
    mass = np.diagonal(m)
    if np.count_nonzero(m) != n or np.count_nonzero(mass > 0) != n:  # n non-zeros, all positive on the diagonal
        return None
    inv = 1.0 / mass[:, None]
    a = np.zeros((2 * n, 2 * n))
    a.reshape(-1)[n:n * (2 * n + 1):2 * n + 1] = 1.0  # the identity of the upper right block
    lower = a[n:]
    np.multiply(np.concatenate((k, c), axis=1), -inv, out=lower)  # [−M⁻¹K, −M⁻¹C]
    b = np.empty((2 * n, b0.shape[1]))
    mb1 = np.multiply(b1, inv, out=b[:n])
    bv = np.matmul(lower[:, n:], mb1, out=b[n:])
    bv += b0 * inv  # M⁻¹B0 − M⁻¹C M⁻¹B1
    cc = np.concatenate((sd, sv), axis=1)
    cc += sa @ lower
    d = np.concatenate((sv, sa), axis=1) @ b  # Sv M⁻¹B1 + Sa (M⁻¹B0 − M⁻¹C M⁻¹B1)
    d += td
    e = sa @ mb1
    e += tv
    a, _, _, scale, info = _gebal(a, scale=1, permute=0, overwrite_a=1)  # a is this function's own
    if info != 0:
        return None
    b /= scale[:, None]
    cc *= scale
    return a, b, cc, d, e, _real_modes(a)


def _part_arrays(system: LinearSystem, out: OutputSet, cols: list[int], idx: np.ndarray | None) -> tuple:
    """``M, C, K, B0, B1`` and the outputs' ``Sd, Sv, Sa, Td, Tv`` on the DOFs ``idx`` (all for ``None``)
    and the input columns ``cols``."""
    m, c, k, b0, b1, sd, sv, sa, td, tv = (system.m, system.c, system.k, system.b0, system.b1,
                                           out.sd, out.sv, out.sa, out.td, out.tv)
    if cols != list(range(b0.shape[1])):
        b0, b1, td, tv = b0[:, cols], b1[:, cols], td[:, cols], tv[:, cols]
    if idx is not None:
        m, c, k = m.take(idx, 0).take(idx, 1), c.take(idx, 0).take(idx, 1), k.take(idx, 0).take(idx, 1)
        b0, b1, sd, sv, sa = b0.take(idx, 0), b1.take(idx, 0), sd.take(idx, 1), sv.take(idx, 1), sa.take(idx, 1)
    return m, c, k, b0, b1, sd, sv, sa, td, tv


def _undamped_first_order(m, c, k, b0, b1, sd, sv, sa, td, tv):
    """Scaled first-order form in undamped modal coordinates and its modes, or ``None`` if M, K are
    unsuitable (arguments: :func:`_part_arrays`)."""
    try:  # remembered with the operands they give (frf_array), not on their own: one memory, one key
        w2, phi, s, cm, a, *modes = _undamped_modes(m, c, k)
    except np.linalg.LinAlgError:  # M not positive definite
        return None
    if a is None:
        return None
    n, p, nm = phi.shape[0], sd.shape[0], b0.shape[1]
    # b = [S p1; p0 − ΦᵀCΦ p1], c = [(dd − da Ω²) / S, dv − da ΦᵀCΦ]: written in place, the same
    # operations in the same order as the expressions
    p01 = phi.T @ np.concatenate((b0, b1), axis=1)
    p0, p1 = p01[:, :nm], p01[:, nm:]
    dva = np.concatenate((sd, sv, sa)) @ phi
    dd, dv, da = dva[:p], dva[p:2 * p], dva[2 * p:]
    b = np.empty((2 * n, nm))
    np.multiply(s[:, None], p1, out=b[:n])
    bv = b[n:]
    np.matmul(cm, p1, out=bv)
    np.subtract(p0, bv, out=bv)
    c = np.empty((p, 2 * n))
    cd, cv = c[:, :n], c[:, n:]
    np.multiply(da, w2, out=cd)
    np.subtract(dd, cd, out=cd)
    cd /= s
    np.matmul(da, cm, out=cv)
    np.subtract(dv, cv, out=cv)
    d = dv @ p1
    np.add(td, d, out=d)
    d += da @ bv
    e = da @ p1
    np.add(tv, e, out=e)
    return a, b, c, d, e, tuple(modes)


def _undamped_modes(m: np.ndarray, c: np.ndarray, k: np.ndarray) -> tuple:
    """The system's part of :func:`_undamped_first_order`: ``Ω²``, ``Φ``, the scaling ``s``, ``ΦᵀCΦ``,
    the state matrix and its :func:`_real_modes` (all ``None`` where M or K is not symmetric)."""
    if not (_is_symmetric(m) and _is_symmetric(k)):
        return (None,) * 11
    w2, phi, info = _sygvd(k, m)  # scipy.linalg.eigh(k, m)'s call, without its checks
    if info != 0:
        raise np.linalg.LinAlgError(f"dsygvd failed (info={info}): M is not positive definite")
    n = m.shape[0]
    omega = np.sqrt(np.maximum(w2, 0.0))
    # rigid-body modes stay unscaled (dsygvd's eigenvalues ascend: the last is the largest)
    s = np.where(omega > 1e-9 * max(omega[-1], 1e-300), omega, 1.0)
    cm = phi.T @ c @ phi
    a = np.zeros((2 * n, 2 * n))
    flat = a.reshape(-1)
    flat[n:n * (2 * n + 1):2 * n + 1] = s  # the diagonal of the upper right block
    flat[2 * n * n:2 * n * n + n * (2 * n + 1):2 * n + 1] = -w2 / s  # of the lower left block
    np.negative(cm, out=a[n:, n:])
    return w2, phi, s, cm, a, *_real_modes(a)


def _undamped_first_order_internal(system: LinearSystem, out: OutputSet, cols: list[int]):
    """As :func:`_undamped_first_order` with internal states: ``x = [Ω η, u, η' − ΦᵀB1 w]``, balanced.

    ``Φ`` are the undamped modes of the second-order DOFs with the branches' springs held at the
    stroke ``u = 0`` (``Kss``); the internal states stay physical, and a diagonal balancing (exact in
    floating point) evens out their scale against the modal ones.
    """
    try:
        blk = system.internal_blocks()
    except ModelError:  # the structure is checked (with its message) where the state space is built
        return None
    ms, kss = blk["Ms"], blk["Kss"]
    if not (_is_symmetric(ms) and _is_symmetric(kss)):
        return None
    try:
        w2, phi = eigen_memo.memo("undamped modes", (kss, ms), lambda: scipy.linalg.eigh(kss, ms))
    except np.linalg.LinAlgError:
        return None
    ns, nu = system.n_second, system.n_internal
    if np.any(out.sa[:, ns:]):
        return None
    omega = np.sqrt(np.clip(w2, 0.0, None))
    s = np.where(omega > 1e-9 * max(omega.max(), 1e-300), omega, 1.0)
    cm = phi.T @ blk["Cs"] @ phi
    p0, p1 = phi.T @ blk["B0s"][:, cols], phi.T @ blk["B1s"][:, cols]
    cu_k = np.linalg.solve(blk["Cu"], np.hstack([blk["Kus"] @ phi, blk["Kuu"], blk["B0u"][:, cols]]))
    a = np.zeros((2 * ns + nu, 2 * ns + nu))
    a[:ns, ns + nu:] = np.diag(s)
    a[ns:ns + nu, :ns] = -cu_k[:, :ns] / s
    a[ns:ns + nu, ns:ns + nu] = -cu_k[:, ns:ns + nu]
    a[ns + nu:, :ns] = -np.diag(w2 / s)
    a[ns + nu:, ns:ns + nu] = -phi.T @ blk["Ksu"]
    a[ns + nu:, ns + nu:] = -cm
    bu = cu_k[:, ns + nu:]
    bv = p0 - cm @ p1
    b = np.vstack([s[:, None] * p1, bu, bv])
    dd, dv, da = out.sd[:, :ns] @ phi, out.sv[:, :ns] @ phi, out.sa[:, :ns] @ phi
    du, dvu = out.sd[:, ns:], out.sv[:, ns:]
    c = np.hstack([dd / s, du, dv]) + dvu @ a[ns:ns + nu] + da @ a[ns + nu:]
    d = out.td[:, cols] + dv @ p1 + dvu @ bu + da @ bv
    e = out.tv[:, cols] + da @ p1
    a_bal, (scale, _perm) = scipy.linalg.matrix_balance(a, permute=False, separate=True)
    modes = eigen_memo.memo("modes of a real state matrix", (a_bal,), lambda: _real_modes(a_bal))
    return a_bal, b / scale[:, None], c * scale[None, :], d, e, modes


def modal_form(system: LinearSystem, outputs: OutputSet, inputs: Sequence[str] | None = None) -> ModalForm:
    """Diagonalise the first-order form of ``system`` for ``outputs`` and ``inputs`` (see module notes).

    Parameters
    ----------
    system
        The linear system.
    outputs
        Outputs (p rows).
    inputs
        Input names (columns of ``w``); ``None`` for all inputs in the system's order.

    Returns
    -------
    ModalForm
        The complex modes with their output (left) and input (right) factors.
    """
    cols = _input_columns(system, inputs)
    _check_outputs(system, outputs)
    a, b, c, d, e, (wr, wi, vr, cond, lu, piv), basis = _first_order(system, outputs, cols)
    v = _complex_vectors(wi, vr)
    if lu is None:
        right = np.full(b.shape, np.nan, complex)
    else:  # V = VR T with T's 2 x 2 blocks [[1, 1], [i, -i]] on each pair: V⁻¹ b = T⁻¹ VR⁻¹ b
        z = _getrs(lu, piv, b)[0]
        right = z.astype(complex)
        first = np.flatnonzero(wi > 0)
        right[first] = 0.5 * (z[first] - 1j * z[first + 1])
        right[first + 1] = np.conj(right[first])
    return ModalForm(wr + 1j * wi, v, np.array(a), b, c, d, e, c @ v, right, cond, basis)


def _modal_operands(system: LinearSystem, outputs: OutputSet, cols: list[int]) -> tuple:
    """The modal form's basis and condition number, what the check needs of it
    (:func:`railvib.analysis.modal_check.check_scale`)
    and the operands of the modal sum (none of these where the eigenvector matrix could not be
    factorised).

    The factors of the poles with ``Im λ ≥ 0`` come from LAPACK's real eigenvectors: a pair's
    ``v = x + iy`` is two real columns, so ``L = c x + i c y`` and, with ``z = VR⁻¹ b`` from the real LU
    the condition estimate needed anyway, ``R = (z_x − i z_y) / 2``. Where every pole is in a pair,
    ``L`` and ``z_x + i z_y`` are complex views of ``c VR`` and ``z``.
    """
    _, b, c, d, e, (wr, wi, vr, cond, lu, piv), basis = _first_order(system, outputs, cols,
                                                                     _observed_part(system, outputs, cols))
    if lu is None:
        return basis, cond
    z = _getrs(lu, piv, b)[0]
    lv = c @ vr
    if wi.size % 2 == 0 and (wi[::2] > 0).all():  # pairs only (LAPACK puts the upper pole first)
        # c x + i c y and z_x + i z_y as views (dgetrs returns z in Fortran order: no copy here)
        lc, zc = lv.view(complex), np.ascontiguousarray(z.T).view(complex)
        lk = wr[::2] + 1j * wi[::2]
        rmag = np.abs(zc)
        rmag *= 0.5
    else:
        keep = (wi >= 0).nonzero()[0]  # a pair's upper pole comes first, its conjugate next
        pair = wi[keep] > 0
        nxt = keep + pair
        lc = lv[:, keep] + 1j * (lv[:, nxt] * pair)
        zc = (z[keep] + 1j * (z[nxt] * pair[:, None])).T
        lk = wr[keep] + 1j * wi[keep]
        rmag = np.abs(zc) * (1.0 - 0.5 * pair)
    return (basis, cond, *modal_check.check_scale(wr, wi, lk, np.abs(lc), rmag),
            *modal_sum.weights(lk, lc, zc, d, e))


def _observed_part(system: LinearSystem, outputs: OutputSet, cols: list[int]) -> np.ndarray | None:
    """The DOFs that carry the response (ascending indices), or ``None`` for all: the connected parts of
    the M, C, K coupling graph holding both a DOF the inputs ``cols`` act on and a DOF the outputs read.

    A part the inputs do not reach stays at rest, and a part no output reads adds nothing, so the response
    is the same on the smaller system (the vertical model's bogie pitch is its own part, read by no
    carbody or unit output). Systems with internal states, and those over ``_PART_MAX_DOFS`` DOFs, keep
    every DOF.
    """
    n = system.n
    if system.n_internal or not 2 <= n <= _PART_MAX_DOFS:
        return None
    # any() is True for a non-zero entry (NaN included), as ``!= 0`` is
    links = np.logical_or.reduce(np.concatenate((system.m, system.c, system.k)).reshape(3, n, n), axis=0)
    b0, b1 = system.b0, system.b1
    if cols != list(range(b0.shape[1])):
        b0, b1 = b0[:, cols], b1[:, cols]
    ends = np.empty((n, 2), bool)  # the DOFs the inputs load and those the outputs read
    np.logical_or.reduce(np.concatenate((b0, b1), axis=1), axis=1, out=ends[:, 0])
    np.logical_or.reduce(np.concatenate((outputs.sd, outputs.sv, outputs.sa)), axis=0, out=ends[:, 1])
    both = coupling.reach(links) @ ends
    keep = both[:, 0] & both[:, 1]  # the part reaches both
    kept = np.count_nonzero(keep)
    if kept == 0 or kept == n:
        return None
    return keep.nonzero()[0]


def _real_modes(a: np.ndarray) -> tuple:
    """``dgeev``'s eigenvalues (real and imaginary parts) and real eigenvector matrix ``VR`` of ``a``
    (unit columns: a pair's ``x + iy`` has ``|x|² + |y|² = 1``), and :func:`_condition` of ``VR``."""
    wr, wi, vr = _geev(a)
    return (wr, wi, vr, *_condition(vr))


@functools.lru_cache(maxsize=64)
def _geev_lwork(n: int) -> int:
    """LAPACK's optimal workspace of ``dgeev`` (right vectors) for order ``n``, as scipy.linalg.eig asks it."""
    work, info = scipy.linalg.lapack.dgeev_lwork(n, compute_vl=0)
    return max(1, int(work.real)) if info == 0 else max(1, 4 * n)


def _geev(a: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``dgeev`` of a real matrix as ``scipy.linalg.eig`` calls it: ``wr``, ``wi`` and ``VR``."""
    wr, wi, _, vr, info = _geev_f(a, compute_vl=0, lwork=_geev_lwork(a.shape[0]))
    if info != 0:
        raise np.linalg.LinAlgError(f"eig algorithm (dgeev) did not converge (info={info})")
    return wr, wi, vr


def _complex_vectors(wi: np.ndarray, vr: np.ndarray) -> np.ndarray:
    """The complex eigenvectors from ``dgeev``'s real ``VR``: a pair's columns hold Re and Im of its first."""
    v = vr.astype(complex)
    first = np.flatnonzero(wi > 0)
    v.imag[:, first] = vr[:, first + 1]
    v[:, first + 1] = np.conj(v[:, first])
    return v


def _eig(a: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Eigenvalues and right eigenvectors of a real matrix: ``scipy.linalg.eig(a)``'s numbers (the same
    ``dgeev`` call) without its wrapper's checks and per-pair loop."""
    wr, wi, vr = _geev(a)
    return wr + 1j * wi, _complex_vectors(wi, vr)


def _condition(v: np.ndarray) -> tuple[float, np.ndarray | None, np.ndarray | None]:
    """The 1-norm condition number of the real eigenvector matrix ``v`` (LAPACK's estimate from the LU
    factors) and the factors.

    ``V = VR T`` with ``T``'s blocks ``[[1, 1], [i, −i]] = √2 × unitary`` on the pairs, so the 2-norm
    condition numbers of ``V`` and ``VR`` agree to within ``√2``, and the 1-norm estimate is within a
    factor ``n`` of them, far inside the orders of magnitude :data:`MODAL_MAX_CONDITION` separates. One
    real LU factorisation serves the estimate and ``VR⁻¹ b``. The factors are ``None`` where ``v`` is
    singular, non-finite or conditioned beyond 1e15.
    """
    anorm = _lange("1", v)  # not finite where v is not (LAPACK propagates NaN)
    if not math.isfinite(anorm):
        return math.inf, None, None
    lu, piv, info = _getrf(v)
    if info != 0:
        return math.inf, None, None
    rcond, _ = _gecon(lu, anorm, norm="1")
    cond = math.inf if rcond <= 0 else float(1.0 / rcond)
    if not cond < 1e15:
        return cond, None, None
    return cond, lu, piv


def _state_space(system: LinearSystem, outputs: OutputSet, cols: list[int]):
    """``system.state_space`` for a subset of the inputs."""
    sub = LinearSystem(system.dofs, system.dof_body, system.dof_motion, system.m, system.c, system.k,
                       tuple(system.inputs[j] for j in cols), system.b0[:, cols], system.b1[:, cols],
                       n_internal=system.n_internal)
    return sub.state_space(outputs)


def _input_columns(system: LinearSystem, inputs: Sequence[str] | None) -> list[int]:
    if inputs is None:
        cols = list(range(len(system.inputs)))
    elif isinstance(inputs, str):
        raise AnalysisError(f"inputs={inputs!r}: expected a sequence of input names, not one string")
    else:
        names = [i.name for i in system.inputs]
        try:
            cols = [names.index(name) for name in inputs]
        except ValueError:  # the system's own error names the valid inputs
            cols = [system.input_index(name) for name in inputs]
    if not cols:
        raise AnalysisError("inputs: expected at least one input; the system has none or none were named")
    return cols


def _check_outputs(system: LinearSystem, outputs: OutputSet) -> None:
    n, m = system.n, len(system.inputs)
    for name, mat, width in (("sd", outputs.sd, n), ("sv", outputs.sv, n), ("sa", outputs.sa, n),
                             ("td", outputs.td, m), ("tv", outputs.tv, m)):
        if mat.ndim != 2 or mat.shape != (len(outputs.names), width):
            raise AnalysisError(f"outputs.{name}: shape {mat.shape}, expected ({len(outputs.names)}, {width}) "
                                f"for {n} DOFs and {m} inputs")


def _direct(system: LinearSystem, out: OutputSet, cols: list[int], omega: np.ndarray) -> np.ndarray:
    """H as (nf, p, m) by stacked dense solves."""
    n, p, nm = system.n, len(out.names), len(cols)
    b0, b1, td, tv = system.b0, system.b1, out.td, out.tv
    if cols != list(range(b0.shape[1])):
        b0, b1, td, tv = b0[:, cols], b1[:, cols], td[:, cols], tv[:, cols]
    kh = b0h = None
    if system.hysteretic:
        kh, b0h = system.kh, (None if system.b0h is None else system.b0h[:, cols])
    h = np.empty((omega.size, p, nm), complex)
    step = max(1, _CHUNK_BYTES // (16 * (2 * n * n + 2 * n * nm)))
    for start in range(0, omega.size, step):
        sl = slice(start, min(omega.size, start + step))
        w = omega[sl, None, None]
        z = np.empty((w.shape[0], n, n), complex)  # K - ω² M + iω C, written in place
        np.multiply(-(w**2), system.m, out=z.real)
        z.real += system.k
        np.multiply(w, system.c, out=z.imag)
        rhs = b0[None] + 1j * w * b1[None]
        if kh is not None:
            z.imag += kh
        if b0h is not None:
            rhs = rhs + 1j * b0h[None]
        x = np.linalg.solve(z, rhs)
        h[sl] = out.sd @ x + 1j * w * (out.sv @ x) - w**2 * (out.sa @ x) + td[None] + 1j * w * tv[None]
        if out.sh is not None:
            h[sl] += 1j * (out.sh @ x + out.th[:, cols][None])
    return h


def _modal_key(system: LinearSystem, outputs: OutputSet, cols: list[int]) -> tuple[np.ndarray, ...]:
    """Every array the modal form of ``system`` for ``outputs`` and the input columns depends on."""
    return (system.m, system.c, system.k, system.b0, system.b1, np.array([system.n_internal, *cols]),
            outputs.sd, outputs.sv, outputs.sa, outputs.td, outputs.tv)


def frf_array(
    system: LinearSystem,
    inputs: Sequence[str] | None,
    outputs: OutputSet,
    freq: np.ndarray,
    method: str = "modal",
) -> np.ndarray:
    """Complex frequency response ``H`` as an array ``(output, input, frequency)``: the fast path.

    The numbers of :func:`frequency_response` (same methods, checks and fall-back) without building a
    Dataset, for scripts and batches that index the array themselves. Parameters as there.

    Returns
    -------
    numpy.ndarray
        Complex (p, m, nf): ``H[i, j, k]`` is output ``outputs.names[i]`` per unit of input ``inputs[j]``
        at ``freq[k]`` (SI units, see :func:`frequency_response` for the unit of each pair).

    Examples
    --------
    >>> out = system.output_set(["acceleration:carbody@12.5"])  # doctest: +SKIP
    >>> h = frf_array(system, ["force:transformer"], out, np.linspace(0.5, 80, 2000))  # doctest: +SKIP
    """
    f, cols = _frequencies(freq), _input_columns(system, inputs)
    _check_outputs(system, outputs)
    h, _ = _response(system, outputs, cols, 2 * np.pi * f, method)
    return h


def _frequencies(freq) -> np.ndarray:
    f = np.asarray(freq, dtype=float)
    if f.ndim != 1 or f.size == 0 or not (np.minimum.reduce(f) >= 0.0 and np.maximum.reduce(f) < math.inf):  # NaN fails both
        raise AnalysisError(f"freq: expected a non-empty 1-D array of finite frequencies >= 0 Hz, got shape {f.shape}")
    return f


def _response(system: LinearSystem, outputs: OutputSet, cols: list[int], omega: np.ndarray,
              method: str) -> tuple[np.ndarray, dict[str, object]]:
    """H as (p, m, nf) and the attributes saying how it was computed."""
    if method not in ("modal", "direct"):
        raise AnalysisError(f"method={method!r}: expected 'modal' or 'direct'")
    attrs: dict[str, object] = {"method_requested": method}
    h = None
    if method == "modal" and (system.hysteretic or outputs.sh is not None):
        attrs["fallback"] = "hysteretic damping (complex stiffness) has no real modal form; used direct solves"
    elif method == "modal":
        # the modes and the modal sum's operands are remembered by content: a system asked again
        # (other frequencies) costs only the sum and its check
        basis, condition, *ops = eigen_memo.memo("modal sum operands", _modal_key(system, outputs, cols),
                                                lambda: _modal_operands(system, outputs, cols))
        scale, ops = ops[:6], ops[6:]
        attrs.update(modal_basis=basis, eigenvector_condition=condition)
        if not condition <= MODAL_MAX_CONDITION:
            attrs["fallback"] = (f"eigenvector condition number {condition:.3g} > {MODAL_MAX_CONDITION:.0e}; "
                                 "used direct solves")
        else:
            with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
                h_modal = modal_sum.evaluate(ops, omega)
                err, zero = modal_check.modal_discrepancy(system, outputs, cols, omega, h_modal, scale)
            attrs["modal_check_discrepancy"] = err
            if err <= MODAL_RTOL:
                h = h_modal
                if zero.any():  # rounding noise of modes that do not link the pair
                    h[zero] = 0.0
                    attrs["modal_zero_pairs"] = int(zero.sum())
            else:
                attrs["fallback"] = (f"modal and direct differ by {err:.3g} of the peak at check frequencies "
                                     f"(> {MODAL_RTOL:.0e}); used direct solves")
    if h is None:
        h = _direct(system, outputs, cols, omega).transpose(1, 2, 0)
    attrs["method"] = "modal" if (method == "modal" and "fallback" not in attrs) else "direct"
    return h, attrs


def frequency_response(
    system: LinearSystem,
    inputs: Sequence[str] | None,
    outputs: OutputSet,
    freq: np.ndarray,
    method: str = "modal",
) -> xr.Dataset:
    """Complex frequency response ``H`` of ``outputs`` to ``inputs`` at frequencies ``freq``.

    Parameters
    ----------
    system
        The linear system.
    inputs
        Names of the inputs (the ``input`` dimension); ``None`` for all, in the system's order.
    outputs
        The outputs (the ``output`` dimension), e.g. ``system.output_set([...])``.
    freq
        Frequencies in Hz, 1-D, finite and ≥ 0 (a zero frequency needs a system without rigid-body modes).
    method
        ``"modal"`` (default; falls back to ``"direct"`` when its accuracy cannot be ensured) or ``"direct"``.

    Returns
    -------
    xarray.Dataset
        Variable ``H`` (complex, dims ``output, input, frequency``) with the unit of each pair in the
        coordinate ``unit`` (``"m/s^2/N"``, ``"m/m"``), coordinates ``frequency`` (Hz), ``omega`` (rad/s),
        ``quantity``, ``output_unit``, ``input_kind`` and ``input_unit``. ``attrs`` hold the method used,
        the one asked for, and for the modal method the eigenvector condition number, the check
        discrepancy, the number of pairs below resolution returned as 0.0 (``modal_zero_pairs``, where
        any) and, where it happened, the reason for falling back to direct solves.

    Raises
    ------
    AnalysisError
        On a bad method, frequency vector, or outputs that do not fit the system.

    See Also
    --------
    frf_array : the same ``H`` as a plain array, without the Dataset.
    """
    if method not in ("modal", "direct"):
        raise AnalysisError(f"method={method!r}: expected 'modal' or 'direct'")
    f, cols = _frequencies(freq), _input_columns(system, inputs)
    _check_outputs(system, outputs)
    omega = 2 * np.pi * f
    h, attrs = _response(system, outputs, cols, omega, method)
    return _dataset(system, outputs, cols, f, omega, h, attrs)


def _dataset(system, outputs, cols, f, omega, h, attrs) -> xr.Dataset:
    ins = [system.inputs[j] for j in cols]
    unit = np.array([[f"{ou}/{i.unit}" for i in ins] for ou in outputs.units], dtype=str)
    ds = xr.Dataset(
        {"H": (("output", "input", "frequency"), np.ascontiguousarray(h),
               {"long_name": "frequency response", "units": "output unit per input unit (see coordinate unit)"})},
        coords={
            "output": ("output", list(outputs.names)),
            "input": ("input", [i.name for i in ins]),
            "frequency": ("frequency", f, {"units": "Hz"}),
            "omega": ("frequency", omega, {"units": "rad/s"}),
            "quantity": ("output", list(outputs.quantities)),
            "output_unit": ("output", list(outputs.units)),
            "input_kind": ("input", [i.kind for i in ins]),
            "input_unit": ("input", [i.unit for i in ins]),
            "unit": (("output", "input"), unit),
        },
        attrs={"analysis": "frequency response", "convention": "w = W exp(i omega t), y = H W", **attrs},
    )
    return ds
