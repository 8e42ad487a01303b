"""LAPACK's real eigensolver as the modal forms use it.

``dgeev`` gives a real matrix's eigenvalues as real and imaginary parts and its right eigenvectors as
real columns (a conjugate pair's ``x ± iy`` is the two columns ``x, y``, the upper pole first).
:func:`real_modes` adds the condition number of that real eigenvector matrix and its LU factors,
which give the modal inputs ``VR⁻¹ b`` too (:mod:`railvib.analysis.frequency_response`);
:func:`complex_vectors` and :func:`eig` give the complex vectors where a caller needs them.

The wrappers are called as :func:`scipy.linalg.eig` calls them, without its checks and per-pair loop:
for the small matrices of a vehicle model those cost as much as the decomposition.
"""

from __future__ import annotations

import functools
import math

import numpy as np
import scipy.linalg

__all__ = ["complex_vectors", "condition", "eig", "geev", "real_modes"]

_lapack = scipy.linalg.lapack  # resolved once: a first FRF makes a dozen of these calls
_geev_f, _getrf, _gecon, _lange = _lapack.dgeev, _lapack.dgetrf, _lapack.dgecon, _lapack.dlange


def real_modes(a: np.ndarray) -> tuple:
    """``dgeev``'s eigenvalues (real and imaginary parts) and real eigenvector matrix ``VR`` of ``a``
    (unit columns: a pair's ``x + iy`` has ``|x|² + |y|² = 1``), and :func:`condition` of ``VR``."""
    wr, wi, vr = geev(a)
    return (wr, wi, vr, *condition(vr))


@functools.lru_cache(maxsize=64)
def _geev_lwork(n: int) -> int:
    """LAPACK's optimal workspace of ``dgeev`` (right vectors) for order ``n``, as scipy.linalg.eig asks it."""
    work, info = scipy.linalg.lapack.dgeev_lwork(n, compute_vl=0)
    return max(1, int(work.real)) if info == 0 else max(1, 4 * n)


def geev(a: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``dgeev`` of a real matrix as ``scipy.linalg.eig`` calls it: ``wr``, ``wi`` and ``VR``."""
    wr, wi, _, vr, info = _geev_f(a, compute_vl=0, lwork=_geev_lwork(a.shape[0]))
    if info != 0:
        raise np.linalg.LinAlgError(f"eig algorithm (dgeev) did not converge (info={info})")
    return wr, wi, vr


def complex_vectors(wi: np.ndarray, vr: np.ndarray) -> np.ndarray:
    """The complex eigenvectors from ``dgeev``'s real ``VR``: a pair's columns hold Re and Im of its first."""
    v = vr.astype(complex)
    first = np.flatnonzero(wi > 0)
    v.imag[:, first] = vr[:, first + 1]
    v[:, first + 1] = np.conj(v[:, first])
    return v


def eig(a: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Eigenvalues and right eigenvectors of a real matrix: ``scipy.linalg.eig(a)``'s numbers (the same
    ``dgeev`` call) without its wrapper's checks and per-pair loop."""
    wr, wi, vr = geev(a)
    return wr + 1j * wi, complex_vectors(wi, vr)


def condition(v: np.ndarray) -> tuple[float, np.ndarray | None, np.ndarray | None]:
    """The 1-norm condition number of the real eigenvector matrix ``v`` (LAPACK's estimate from the LU
    factors) and the factors.

    ``V = VR T`` with ``T``'s blocks ``[[1, 1], [i, −i]] = √2 × unitary`` on the pairs, so the 2-norm
    condition numbers of ``V`` and ``VR`` agree to within ``√2``, and the 1-norm estimate is within a
    factor ``n`` of them, far inside the orders of magnitude
    :data:`railvib.analysis.frequency_response.MODAL_MAX_CONDITION` separates. One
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
