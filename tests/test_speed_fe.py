"""The fast FE paths give the results of the straightforward ones they replaced.

- the element transform ``Tᵀ k T`` by 3 × 3 blocks against the dense 24 × 24 triple product;
- the symmetric-mode factorisation (:class:`railvib.fe.factor.SPDFactor`) against SuperLU's general
  pivoting factorisation: free-free frequencies, Craig-Bampton and Guyan reduced matrices to 1e-8;
- the block tridiagonal Cholesky of the constraint modes against SuperLU's solve.

Both solvers orient eigenvectors the same way (:func:`railvib.fe.model.orient`), so the reduced mass
matrices agree with their signs.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from railvib.fe import factor, reduction
from railvib.fe.carbody_file import default_interface
from railvib.fe.factor import BlockTridiagonalCholesky, SPDFactor, block_starts
from railvib.fe.model import free_free_modes
from railvib.fe.reduction import craig_bampton, guyan, map_points
from railvib.fe.shell import CarbodyShellSpec, carbody_shell
from railvib.fe.shell_element import local_frames, to_global

SPEC = dataclasses.replace(CarbodyShellSpec(), element_size=0.5)


class GeneralLU:
    """The factorisation used before: SuperLU with COLAMD and partial pivoting."""

    def __init__(self, matrix) -> None:
        self._lu = spla.splu(sp.csc_matrix(matrix))
        self.shape = matrix.shape

    def solve(self, rhs):
        return self._lu.solve(np.asarray(rhs, dtype=float))

    def operator(self):
        return spla.LinearOperator(self.shape, matvec=self._lu.solve, dtype=float)


def rel(a, b) -> float:
    return float(np.max(np.abs(np.asarray(a) - np.asarray(b))) / np.max(np.abs(b)))


@pytest.fixture(scope="module")
def shell():
    return carbody_shell(SPEC)


@pytest.fixture(scope="module")
def rows(shell):
    return map_points(shell.model, default_interface(SPEC).points)


def test_element_transform_matches_dense_triple_product():
    rng = np.random.default_rng(1)
    xyz = np.array([[0, 0, 0], [1, 0.1, 0], [1.1, 1, 0.2], [0, 0.9, 0.1]], float) + rng.normal(0, 0.01, (3, 4, 3))
    rot, _ = local_frames(xyz)
    kl = rng.normal(size=(3, 24, 24))
    tmat = np.zeros((3, 24, 24))
    for b in range(8):
        tmat[:, 3 * b:3 * b + 3, 3 * b:3 * b + 3] = rot
    dense = np.einsum("eki,ekl,elj->eij", tmat, kl, tmat)
    assert rel(to_global(kl, rot), dense) < 1e-14


def test_symmetric_factor_solves_like_general_lu(shell):
    a = shell.model.stiffness + (2 * np.pi) ** 2 * shell.model.mass
    f = SPDFactor(a)
    assert f.symmetric
    b = np.random.default_rng(2).normal(size=(a.shape[0], 3))
    assert rel(f.solve(b), GeneralLU(a).solve(b)) < 1e-8


def test_free_free_modes_agree_with_general_lu(shell, monkeypatch):
    fast = free_free_modes(shell.model, 12)
    monkeypatch.setattr(factor, "SPDFactor", GeneralLU)  # free_free_modes imports it when called
    slow = free_free_modes(shell.model, 12)
    np.testing.assert_allclose(fast.frequencies_hz, slow.frequencies_hz, rtol=1e-8)
    assert rel(fast.vectors, slow.vectors) < 1e-6  # vectors converge as the square root of the values


@pytest.mark.parametrize("method", ["guyan", "craig-bampton"])
def test_reduced_matrices_agree_with_general_lu(shell, rows, method, monkeypatch):
    def reduce():
        if method == "guyan":
            return guyan(shell.model, rows)
        return craig_bampton(shell.model, rows, 20)

    fast = reduce()
    monkeypatch.setattr(reduction, "SPDFactor", GeneralLU)
    monkeypatch.setattr(reduction, "solve_many", lambda matrix, rhs, lu: lu.solve(rhs))
    slow = reduce()
    assert rel(fast.stiffness, slow.stiffness) < 1e-8
    assert rel(fast.mass, slow.mass) < 1e-8
    if method == "craig-bampton":
        np.testing.assert_allclose(fast.fixed_interface_hz, slow.fixed_interface_hz, rtol=1e-8)


def test_block_tridiagonal_cholesky_solves_like_superlu(shell, rows):
    # the interior stiffness of a reduction and the constraint-mode right-hand sides (zero away from
    # their node, so the forward sweep starts late for most columns)
    b = shell.model.translation_dofs(rows).ravel()
    i = np.setdiff1d(np.arange(shell.model.n_dof), b)
    k = shell.model.stiffness
    kii, kib = sp.csc_matrix(k[i][:, i]), k[i][:, b].toarray()
    block = BlockTridiagonalCholesky(kii)
    # the blocks: every row couples to its own block and the one before only
    a = sp.csr_matrix(kii)[block.perm][:, block.perm].tocoo()
    blk = np.searchsorted(block.starts, np.arange(kii.shape[0]), side="right") - 1
    assert np.all(np.abs(blk[a.row] - blk[a.col]) <= 1) and block.starts[-1] == kii.shape[0]
    assert block.fill < kii.shape[0] ** 2 / 20  # banded, far from dense
    x = block.solve(kib)
    ref = SPDFactor(kii).solve(kib)
    assert rel(x, ref) < 1e-10
    assert rel(kii @ x, kib) < 1e-10
    assert rel(block.solve(kib[:, 7]), ref[:, 7]) < 1e-10  # one vector, and a column taken alone


def test_block_tridiagonal_cholesky_refuses_an_indefinite_matrix():
    a = sp.diags([np.ones(9), -1.5 * np.ones(10), np.ones(9)], [-1, 0, 1])
    with pytest.raises(np.linalg.LinAlgError):
        BlockTridiagonalCholesky(a).solve(np.ones(10))
    assert block_starts(sp.csr_matrix(a)).tolist() == list(range(11))  # a tridiagonal matrix: blocks of one row
