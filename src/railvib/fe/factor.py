"""One sparse factorisation of a symmetric positive definite matrix, reused for many solves.

FE stiffness matrices shifted to be positive definite (``K - σM`` with σ < 0, or the interior block
``K_ii`` of a reduction) are factored by SuperLU in its symmetric mode: a minimum-degree ordering of
``A + Aᵀ`` and pivots on the diagonal. On the built-in shell carbody (32 340 DOFs) this keeps the factors
at 9.5 M non-zeros against 30 M for the general column ordering (COLAMD with partial pivoting), and
factors in 1.6 s instead of 16 s. No pivoting is safe for a positive definite matrix (Cholesky without
the square roots). Should a pivot vanish (a matrix that is not positive definite after all), the general
pivoting factorisation is used instead.

Solves take one vector or a block of right-hand sides (``(n, k)``), which SuperLU treats in one pass.
scipy is imported when a matrix is factored, so that reading FE results from the cache needs none of it.

Many right-hand sides at once (the constraint modes of a reduction: one per boundary DOF, hundreds) are
solved faster by :class:`BlockTridiagonalCholesky`: in reverse Cuthill–McKee order a shell carbody's
stiffness is block tridiagonal (blocks of a few cross-sections), and a dense Cholesky of those blocks
solves with BLAS-3 (``dtrsm``, ``dgemm``) where SuperLU's triangular solves run at BLAS-2 speed. It
has more non-zeros than SuperLU's supernodal factors, so it is used where it pays: many right-hand sides
and a factor that fits (:func:`solve_many`).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    import scipy.sparse.linalg as spla


class SPDFactor:
    """A factorisation of the sparse symmetric positive definite ``matrix`` (N, N).

    Parameters
    ----------
    matrix : scipy.sparse matrix
        Symmetric, positive definite (N, N).

    Attributes
    ----------
    symmetric : bool
        True when the symmetric-mode (diagonal pivot) factorisation succeeded.
    """

    def __init__(self, matrix) -> None:
        import scipy.sparse as sp
        import scipy.sparse.linalg as spla

        a = sp.csc_matrix(matrix)
        self.shape = a.shape
        try:
            self._lu = spla.splu(a, permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0,
                                 options={"SymmetricMode": True})
            self.symmetric = True
        except RuntimeError:  # a zero pivot: not positive definite, pivot as usual
            self._lu = spla.splu(a)
            self.symmetric = False

    @property
    def nnz(self) -> int:
        """Non-zeros of the two triangular factors."""
        return int(self._lu.L.nnz + self._lu.U.nnz)

    def solve(self, rhs: np.ndarray) -> np.ndarray:
        """``A⁻¹ rhs`` for one right-hand side (N,) or many (N, k)."""
        return self._lu.solve(np.asarray(rhs, dtype=float))

    def operator(self) -> spla.LinearOperator:
        """``A⁻¹`` as a :class:`~scipy.sparse.linalg.LinearOperator` (the OPinv of a shift-invert eigsh)."""
        import scipy.sparse.linalg as spla

        return spla.LinearOperator(self.shape, matvec=self._lu.solve, matmat=self._lu.solve, dtype=float)


class BlockTridiagonalCholesky:
    """A dense-block Cholesky factorisation of a sparse SPD ``matrix`` in its block tridiagonal form.

    The rows are put in reverse Cuthill–McKee order; the blocks are the smallest ones for which every
    row couples only to its own block and the one before (block k+1 ends after the last row whose first
    non-zero lies in block k or before). Then ``A = L Lᵀ`` with ``L`` block lower bidiagonal: diagonal
    blocks ``L_k`` (dense Cholesky of the Schur complement ``A_kk - C_k-1 C_k-1ᵀ``) and sub-diagonal
    blocks ``C_k = A_k+1,k L_k⁻ᵀ``. The ordering is made at once (:attr:`fill`, :meth:`flops` say what
    the factor will cost), the factorisation on the first :meth:`solve`.

    Raises :class:`numpy.linalg.LinAlgError` (from :meth:`solve`) when a block is not positive definite.
    """

    def __init__(self, matrix) -> None:
        import scipy.sparse as sp
        from scipy.sparse.csgraph import reverse_cuthill_mckee

        a = sp.csr_matrix(matrix)
        self.shape = a.shape
        self.perm = reverse_cuthill_mckee(a, symmetric_mode=True)
        self._matrix = a  # permuted when factored: the ordering alone tells the cost
        self.starts = block_starts(a, self.perm)
        z = np.diff(self.starts).astype(float)
        self.fill = float(np.sum(z * (z + 1) / 2) + np.sum(z[1:] * z[:-1]))
        self._factor_flops = float(np.sum(z**3) / 3 + np.sum(z[1:] ** 2 * z[:-1]) + np.sum(z[:-1] ** 2 * z[1:]))
        self.diag: list[np.ndarray] = []
        self.sub: list[np.ndarray] = []

    def flops(self, n_rhs: int) -> float:
        """Floating-point operations of the factorisation and of one solve with ``n_rhs`` right-hand sides."""
        return self._factor_flops + 4.0 * self.fill * n_rhs

    def _factor(self) -> None:
        import scipy.linalg as sla
        from scipy.linalg.blas import dtrsm

        a, s = self._matrix[self.perm][:, self.perm].tocsr(), self.starts
        c = None
        for k in range(s.size - 1):
            d = a[s[k]:s[k + 1], s[k]:s[k + 1]].toarray()
            if c is not None:
                d -= c @ c.T
            lk = sla.cholesky(d, lower=True, overwrite_a=True, check_finite=False)
            self.diag.append(lk)
            if k + 2 < s.size:
                c = dtrsm(1.0, lk, a[s[k + 1]:s[k + 2], s[k]:s[k + 1]].toarray(), side=1, lower=1, trans_a=1)
                self.sub.append(c)
        self._matrix = None

    def solve(self, rhs: np.ndarray) -> np.ndarray:
        """``A⁻¹ rhs`` for one right-hand side (N,) or many (N, k). Columns are taken in the order of their
        first non-zero, so the forward sweep skips the blocks above it (constraint-mode right-hand sides are
        zero away from their node)."""
        from scipy.linalg.blas import dtrsm

        if not self.diag:
            self._factor()
        b = np.asarray(rhs, dtype=float)
        vector = b.ndim == 1
        b = b.reshape(b.shape[0], -1)[self.perm]
        nz = b != 0
        first = np.where(nz.any(axis=0), nz.argmax(axis=0), b.shape[0])
        cols = np.argsort(first, kind="stable")
        first = first[cols]
        # transposed, C-ordered blocks (columns x rows): their transpose is the Fortran array BLAS takes
        bt = np.ascontiguousarray(b[:, cols].T)
        s = self.starts
        nblk = len(self.diag)
        yt: list[np.ndarray] = []
        for k in range(nblk):  # L y = b, the columns still zero above this block left out
            m = int(np.searchsorted(first, s[k + 1]))
            r = np.array(bt[:m, s[k]:s[k + 1]])
            if k and m:
                r -= yt[k - 1][:m] @ self.sub[k - 1].T
            full = np.zeros((bt.shape[0], s[k + 1] - s[k]))
            if m:
                full[:m] = dtrsm(1.0, self.diag[k], r.T, lower=1, overwrite_b=1).T
            yt.append(full)
        xt: list[np.ndarray] = [None] * nblk
        for k in range(nblk - 1, -1, -1):  # Lᵀ x = y
            r = yt[k]
            if k + 1 < nblk:
                r -= xt[k + 1] @ self.sub[k]
            xt[k] = dtrsm(1.0, self.diag[k], r.T, lower=1, trans_a=1, overwrite_b=1).T
        out = np.empty(b.shape)
        out[np.ix_(self.perm, cols)] = np.hstack(xt).T
        return out[:, 0] if vector else out


def block_starts(a, perm: np.ndarray | None = None) -> np.ndarray:
    """Block boundaries (m + 1,) of the symmetric sparse CSR matrix ``a`` with its rows and columns in the
    order ``perm`` (as given when None): the smallest blocks in which every row couples only to its own
    block and the block before (see :class:`BlockTridiagonalCholesky`)."""
    n = a.shape[0]
    new = np.arange(n) if perm is None else np.argsort(perm)  # new[i]: position of row i in the order
    first = np.arange(n)
    rows = np.flatnonzero(np.diff(a.indptr))
    if rows.size:  # first[new[i]]: the lowest position a non-zero of row i reaches
        low = np.minimum.reduceat(new[a.indices], a.indptr[rows])
        first[new[rows]] = np.minimum(new[rows], low)
    reach = np.full(n, -1)
    np.maximum.at(reach, first, np.arange(n))  # reach[c]: the last row whose first non-zero is column c
    reach = np.maximum.accumulate(reach)
    starts = [0, min(1, n)]
    while starts[-1] < n:
        starts.append(max(int(reach[starts[-1] - 1]) + 1, starts[-1] + 1))
    return np.array(starts, dtype=int)


#: BLAS-3 block solves run about eight times as many flops per second as SuperLU's triangular solves
#: (measured on the shell carbodies: 8-11 x on one core).
BLOCK_SPEEDUP = 8.0


def solve_many(matrix, rhs: np.ndarray, lu: SPDFactor) -> np.ndarray:
    """``A⁻¹ rhs`` for a sparse SPD ``matrix`` (factored by ``lu``) and many right-hand sides (N, k):
    by :class:`BlockTridiagonalCholesky` where its flops, at :data:`BLOCK_SPEEDUP`, cost less than
    SuperLU's solve (hundreds of right-hand sides on a coarse shell), else by ``lu``."""
    b = np.asarray(rhs, dtype=float)
    if b.ndim == 2 and b.shape[1] >= 32:
        block = BlockTridiagonalCholesky(matrix)
        if block.flops(b.shape[1]) < BLOCK_SPEEDUP * 2.0 * lu.nnz * b.shape[1]:
            try:
                return block.solve(b)
            except np.linalg.LinAlgError:  # not positive definite after all: SuperLU's pivots decide
                pass
    return lu.solve(b)
