"""The real first-order forms whose complex modes give a modal frequency response.

:func:`form` writes a :class:`~railvib.core.system.LinearSystem` (on some of its DOFs and inputs) as
``x' = a x + b w``, ``y = c x + d w + e w'`` and diagonalises ``a`` (:mod:`railvib.analysis.real_eigen`).
Which state it uses depends on the mass matrix:

- **diagonal and positive** (lumped and modal bodies: rigid bodies and free–free beam modes of unit
  modal mass; every built-in vehicle): :func:`lumped`, the physical state ``x = [q, q' − M⁻¹B1 w]``
  with M⁻¹ a row scaling, balanced by a diagonal similarity (LAPACK ``dgebal``, exact in floating
  point). On random networks of 10–100 DOFs (masses 50 kg – 50 t, springs 1e5 – 1e8 N/m) it is as
  accurate as the modal state below or more (1e-12 – 8e-11 of the peak against 1e-11 – 3e-10), and
  it needs no generalised eigenproblem;
- **full and symmetric with K** (FE carbodies reduced by Guyan or Craig–Bampton): :func:`undamped`,
  the real undamped modes ``Φ`` (``ΦᵀMΦ = I``, ``ΦᵀKΦ = Ω²``) first transform the system, the damping
  kept as the **full** projected matrix ``ΦᵀCΦ`` (suspension dampers couple the modes), and the
  scaled modal state ``x = [Ω η, η' − ΦᵀB1 w]`` is diagonalised: scaling the displacement part by
  ``Ω`` keeps the eigenvector matrix close to unitary for light damping (diagonalising the raw state
  matrix of an FE model lost digits);
- with internal states (Maxwell branches): :func:`undamped_internal`, the undamped modes of the
  second-order DOFs with the strokes kept physical, balanced;
- otherwise: the balanced state matrix of :meth:`~railvib.core.system.LinearSystem.state_space`.
"""

from __future__ import annotations

import math

import numpy as np
import scipy.linalg

from railvib.analysis import eigen_memo, real_eigen
from railvib.core.system import LinearSystem, OutputSet
from railvib.errors import ModelError

__all__ = ["form", "is_symmetric", "lumped", "part_arrays", "state_space", "undamped", "undamped_internal",
           "undamped_modes"]

_sygvd, _gebal = scipy.linalg.lapack.dsygvd, scipy.linalg.lapack.dgebal
_max, _min = np.maximum.reduce, np.minimum.reduce  # ndarray.max and .min without their Python wrappers


def is_symmetric(a: np.ndarray) -> bool:
    """Symmetric to 1e-12 of the largest entry (assembled matrices carry rounding in their off-diagonals)."""
    if (a == a.T).all():
        return True
    asym = a - a.T
    return bool(_max(np.abs(asym, out=asym), axis=None) <= 1e-12 * max(_max(np.abs(a), axis=None), 1e-300))


def form(system: LinearSystem, out: OutputSet, cols: list[int], idx: np.ndarray | None = None) -> tuple:
    """The real first-order form ``a, b, c, d, e`` the modes diagonalise, the modes of ``a``
    (:func:`railvib.analysis.real_eigen.real_modes`) and its basis (see the module notes for which system gets which).

    ``idx``: the DOFs the form keeps (the parts the inputs reach and the outputs read); ``None`` for
    all. The general state space (a mass matrix neither diagonal nor symmetric with K) keeps every DOF.
    """
    if system.n_internal:
        found, basis = undamped_internal(system, out, cols), "undamped modes"
    else:
        arrays = part_arrays(system, out, cols, idx)
        found, basis = lumped(*arrays), "state space"
        if found is None:
            found, basis = undamped(*arrays), "undamped modes"
    if found is not None:
        return (*found, basis)
    sub = OutputSet(out.names, out.quantities, out.sd, out.sv, out.sa, out.td[:, cols], out.tv[:, cols])
    ss = state_space(system, sub, cols)
    a, (scale, _perm) = scipy.linalg.matrix_balance(ss.a, permute=False, separate=True)
    modes = eigen_memo.memo("modes of a real state matrix", (a,), lambda: real_eigen.real_modes(a))
    return a, ss.b / scale[:, None], ss.c * scale[None, :], ss.d, ss.e, modes, "state space"


def lumped(m, c, k, b0, b1, sd, sv, sa, td, tv):
    """The balanced state space of a system whose mass matrix is diagonal and positive, and its modes;
    ``None`` for any other mass matrix (arguments: :func:`part_arrays`).

    ``x = [q, q' − M⁻¹B1 w]`` as :meth:`~railvib.core.system.LinearSystem.state_space`, with M⁻¹ a
    row scaling, then balanced by a diagonal similarity (LAPACK ``dgebal``, scaling only: exact in
    floating point) as :func:`scipy.linalg.matrix_balance` does.
    """
    # _operand_kernel.c's lumped() computes the same up to the balancing: a change here is a change there
    n = m.shape[0]
    mass = m.diagonal()
    if np.count_nonzero(m) != n or not _min(mass) > 0:  # n non-zeros, all positive on the diagonal (NaN is not)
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
    if not math.isfinite(np.add.reduce(a, axis=None)):  # non-finite entries: LAPACK would print its complaint
        return None
    a, _, _, scale, info = _gebal(a, scale=1, permute=0, overwrite_a=1)  # a is this function's own
    if info != 0:
        return None
    b /= scale[:, None]
    cc *= scale
    return a, b, cc, d, e, real_eigen.real_modes(a)


def part_arrays(system: LinearSystem, out: OutputSet, cols: list[int], idx: np.ndarray | None) -> tuple:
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


def undamped(m, c, k, b0, b1, sd, sv, sa, td, tv):
    """Scaled first-order form in undamped modal coordinates and its modes, or ``None`` if M, K are
    unsuitable (arguments: :func:`part_arrays`)."""
    try:  # remembered with the operands they give (frf_array), not on their own: one memory, one key
        w2, phi, s, cm, a, *modes = undamped_modes(m, c, k)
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


def undamped_modes(m: np.ndarray, c: np.ndarray, k: np.ndarray) -> tuple:
    """The system's part of :func:`undamped`: ``Ω²``, ``Φ``, the scaling ``s``, ``ΦᵀCΦ``,
    the state matrix and its :func:`real_eigen.real_modes` (all ``None`` where M or K is not symmetric)."""
    if not (is_symmetric(m) and is_symmetric(k)):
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
    return w2, phi, s, cm, a, *real_eigen.real_modes(a)


def undamped_internal(system: LinearSystem, out: OutputSet, cols: list[int]):
    """As :func:`undamped` with internal states: ``x = [Ω η, u, η' − ΦᵀB1 w]``, balanced.

    ``Φ`` are the undamped modes of the second-order DOFs with the branches' springs held at the
    stroke ``u = 0`` (``Kss``); the internal states stay physical, and a diagonal balancing (exact in
    floating point) evens out their scale against the modal ones.
    """
    try:
        blk = system.internal_blocks()
    except ModelError:  # the structure is checked (with its message) where the state space is built
        return None
    ms, kss = blk["Ms"], blk["Kss"]
    if not (is_symmetric(ms) and is_symmetric(kss)):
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
    modes = eigen_memo.memo("modes of a real state matrix", (a_bal,), lambda: real_eigen.real_modes(a_bal))
    return a_bal, b / scale[:, None], c * scale[None, :], d, e, modes


def state_space(system: LinearSystem, outputs: OutputSet, cols: list[int]):
    """``system.state_space`` for a subset of the inputs."""
    sub = LinearSystem(system.dofs, system.dof_body, system.dof_motion, system.m, system.c, system.k,
                       tuple(system.inputs[j] for j in cols), system.b0[:, cols], system.b1[:, cols],
                       n_internal=system.n_internal)
    return sub.state_space(outputs)
