"""The first modal FRF's small-matrix stage on a lumped system, in compiled code where it was built.

A first :func:`~railvib.analysis.frequency_response.frf_array` on a system diagonalises its
first-order form and derives the modal sum's operands and the check's scale from the modes. On a
vehicle model (a few dozen DOFs) the arithmetic of that stage is small: LAPACK's calls (``dgebal``,
``dgeev``, the LU and its condition estimate, ``dgetrs``) are half its time, and the hundred-odd numpy
calls around them on matrices of a few dozen rows the other half. :func:`operands` makes the same
LAPACK calls and does the rest in four calls of the C extension ``_operand_kernel`` (built with the
package where a C compiler is at hand; docs/develop.md, "Compiled code", says why):

- the parts of the coupling graph that carry the response (``_observed_part``),
- the lumped first-order form on those DOFs (:func:`railvib.analysis.first_order.lumped` before its
  balancing),
- the modal factors, the weights of the modal sum (:func:`railvib.analysis.modal_sum.weights`) and
  the check's scale (:func:`railvib.analysis.modal_check.check_scale`),
- the check's stacked matrices (:func:`railvib.analysis.modal_check.check_matrices`).

The formulas and the order of their operations are the numpy path's; the sums run in another order
than BLAS's, so the two agree to rounding (the suite holds the operands to 1e-12 of their largest
entry, 1e-13 on the presets). Where
the extension is missing, the mass matrix is not diagonal and positive or the system has internal
states, :func:`operands` returns ``None`` and the caller takes the numpy path, which handles every
case. Arrays in another order or of another real type are read as C-contiguous float64 copies.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg

from railvib.analysis import real_eigen
from railvib.analysis.modal_check import MODAL_ZERO
from railvib.core import coupling
from railvib.core.system import LinearSystem, OutputSet

try:
    from railvib.analysis import _operand_kernel as kernel
except ImportError:  # no compiler at install: the numpy path does all of it
    kernel = None

__all__ = ["kernel", "operands"]

_gebal, _getrs = scipy.linalg.lapack.dgebal, scipy.linalg.lapack.dgetrs


def operands(system: LinearSystem, outputs: OutputSet, cols: list[int]) -> tuple | None:
    """``frequency_response._modal_operands``'s tuple for a system whose mass matrix is diagonal and
    positive on the DOFs that carry the response, or ``None`` where the numpy path is to compute it
    (no extension, another mass matrix, internal states)."""
    if kernel is None or system.n_internal:
        return None
    try:
        return _lumped(system, outputs, cols)
    except (ValueError, BufferError, TypeError):  # an array numpy cannot make float64 (the numpy path says why)
        return None


def _lumped(system: LinearSystem, out: OutputSet, cols: list[int]) -> tuple | None:
    given = (system.m, system.c, system.k, system.b0, system.b1, out.sd, out.sv, out.sa, out.td, out.tv)
    if any(np.iscomplexobj(x) for x in given):  # not a real system: the numpy path's arithmetic, or its error
        return None
    # C-contiguous float64, as the kernel reads them (a no-op for a built system's arrays)
    m, c, k, b0, b1, sd, sv, sa, td, tv = (np.ascontiguousarray(x, float) for x in given)
    n, nb, p, nm = system.n, b0.shape[1], sd.shape[0], len(cols)
    ca = np.array(cols, dtype=np.int64)
    idx = None
    if 2 <= n <= coupling.PART_MAX_DOFS:  # the numpy path's rule (frequency_response._observed_part)
        keep = np.empty(n, np.int64)
        kept = kernel.observed(n, nb, p, m, c, k, b0, b1, sd, sv, sa, ca, keep)
        if 0 < kept < n:
            idx = keep[:kept]
    if idx is None:
        idx = np.arange(n, dtype=np.int64)
    n2 = 2 * idx.size
    a, b, cc = np.empty((n2, n2)), np.empty((n2, nm)), np.empty((p, n2))
    d, e = np.empty((p, nm)), np.empty((p, nm))
    has_e = kernel.lumped(n, nb, p, idx, ca, m, c, k, b0, b1, sd, sv, sa, td, tv, a, b, cc, d, e)
    if has_e < 0:  # not a lumped mass matrix, or a non-finite state matrix
        return None
    a, _, _, scale, info = _gebal(a, scale=1, permute=0, overwrite_a=1)
    if info != 0:
        return None
    b /= scale[:, None]
    wr, wi, vr, cond, lu, piv = real_eigen.real_modes(a)
    if lu is None:
        return "state space", cond
    z = _getrs(lu, piv, b)[0]
    nk = wi.size - np.count_nonzero(wi < 0)  # the poles with Im λ >= 0
    kk = 2 * nk + 1 + has_e
    w, den = np.empty((p * nm, kk)), np.empty((nk, 3))
    limit0, limit_max = np.empty((p, nm)), np.empty((p, nm))
    targets, ranked = np.empty(2 * nk), np.empty(nk, np.int64)
    # dgeev's VR and dgetrs's z come in Fortran order: their transposes are C-contiguous views
    kernel.operands(n2, p, nm, nk, has_e, MODAL_ZERO, wr, wi, np.ascontiguousarray(vr.T), np.ascontiguousarray(z.T),
                    cc, scale, d, e, w, den, limit0, limit_max, targets, ranked)
    coef = np.empty((3, n * (n + nm) + p * (n + nm)), complex)
    kernel.check_stack(n, nb, p, ca, k, c, m, b0, b1, sd, sv, sa, td, tv, coef)
    return ("state space", cond, limit0, limit_max, wr, wi, targets, tuple(ranked.tolist()), coef, (n, p, nm),
            w, den, (p, nm))
