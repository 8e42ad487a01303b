"""Reduction of an FE model to interface nodes: Guyan and Craig-Bampton, and the Table-2 comparison.

The boundary (master) DOFs are the translations ux, uy, uz of the interface nodes (air-spring seats,
equipment mounts, output points); all other DOFs, rotations included, are condensed. With
``rotations=True`` the nodes' rotational DOFs (rx, ry, rz of a shell) are boundary DOFs too, so the
reduced modes carry each interface node's rotation (:func:`reduced_modes_with_rotations`): a point
rigidly offset from a node by r then moves exactly u + θ × r in the reduced model. With the boundary
partition b and the interior i::

    Guyan:          u = [I; X] u_b,               X = -K_ii⁻¹ K_ib
    Craig-Bampton:  u = [I, 0; X, Φ] [u_b; q],    K_ii Φ = M_ii Φ Ω²  (fixed-interface modes)

Both bases contain the rigid-body motions, so the reduced free-free eigenproblem has the same rigid modes,
and by Rayleigh-Ritz its k-th elastic frequency is never below the full model's k-th frequency. The
boundary DOFs are physical in both, so the reduced modes are known at the interface nodes directly.

scipy is imported by the functions that compute, so that a comparison of cached modes
(:func:`compare_modes`, :func:`mac`) needs numpy only.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from railvib.errors import AnalysisError, SpecError
from railvib.fe.aside import Aside
from railvib.fe.factor import SPDFactor, solve_many
from railvib.fe.modal_data import ModalData
from railvib.fe.model import FEModel, orient, split_rigid

ROTATIONS = ("rx", "ry", "rz")


def map_points(model: FEModel, points_xyz, tol: float | None = None) -> np.ndarray:
    """Node rows nearest to the points (k, 3); :class:`SpecError` if one is farther than ``tol`` (m).

    ``tol`` defaults to the model's element size. Two points on one node is also an error.
    """
    pts = np.atleast_2d(np.asarray(points_xyz, dtype=float))
    if pts.ndim != 2 or pts.shape[1] != 3:
        raise SpecError(f"interface points: shape={pts.shape}, expected (k, 3) coordinates in m")
    tol = model.element_size if tol is None else float(tol)
    from scipy.spatial import cKDTree

    dist, rows = cKDTree(model.node_xyz).query(pts)
    for k in np.flatnonzero(dist > tol):
        raise SpecError(f"interface point {k} at {np.round(pts[k], 3).tolist()} m is {dist[k]:.3f} m from "
                        f"the nearest mesh node {int(model.node_ids[rows[k]])}, expected <= {tol:.3f} m")
    uniq, count = np.unique(rows, return_counts=True)
    if np.any(count > 1):
        node = int(model.node_ids[uniq[count > 1][0]])
        raise SpecError(f"interface points: several points map to mesh node {node}, expected distinct nodes")
    return rows.astype(int)


@dataclass(frozen=True, eq=False)
class ReducedModel:
    """A reduced model: dense K and M on the boundary DOFs (+ fixed-interface modal coordinates for CB).

    ``layout`` (p, 3) gives, for each interface node and direction ux, uy, uz, the row of the boundary DOF
    in the reduced matrices (-1 where the FE model has no such DOF).
    """

    method: str
    stiffness: np.ndarray
    mass: np.ndarray
    node_ids: np.ndarray
    node_xyz: np.ndarray
    layout: np.ndarray
    n_boundary: int
    n_rigid: int
    fixed_interface_hz: np.ndarray
    rotation_layout: np.ndarray | None = None  # (p, 3) rows of rx, ry, rz (rotations=True), else None


def rotation_dofs(model: FEModel, node_index) -> np.ndarray:
    """(k, 3) global DOF numbers of rx, ry, rz at the node rows (-1 where the model has none)."""
    rows = np.atleast_1d(np.asarray(node_index, dtype=int))
    out = np.full((rows.size, 3), -1, dtype=int)
    for j, name in enumerate(ROTATIONS):
        if name in model.dof_names:
            out[:, j] = model.dof(rows, name)
    return out


def _partition(model: FEModel, node_rows, rotations: bool = False):
    rows = np.asarray(node_rows, dtype=int).ravel()
    if rows.size == 0:
        raise SpecError("reduction: node_rows is empty, expected at least one interface node")
    dofs = model.translation_dofs(rows)
    if rotations:
        rot = rotation_dofs(model, rows)
        if np.all(rot < 0):
            raise SpecError(f"reduction: rotations=True but the FE model has no rotational DOFs "
                            f"(dof_names={model.dof_names}), expected rx, ry, rz")
        dofs = np.hstack([dofs, rot])
    layout = np.full(dofs.shape, -1, dtype=int)
    have = dofs >= 0
    layout[have] = np.arange(int(have.sum()))
    b = dofs[have]
    i = np.setdiff1d(np.arange(model.n_dof), b)
    if rotations:
        return rows, b, i, layout[:, :3], layout[:, 3:]
    return rows, b, i, layout, None


#: The Guyan matrices of the last Craig-Bampton condensation: (weakref to the model, boundary DOFs, K_r, M_r).
#: A Guyan reduction of the same model and boundary after it (a study comparing both) is then free: the
#: factorisation and the constraint modes are the same. Small (boundary size squared).
_LAST_CONDENSED: list = []


def _remember(model: FEModel, b: np.ndarray, kr: np.ndarray, mr: np.ndarray) -> None:
    import weakref

    _LAST_CONDENSED[:] = [(weakref.ref(model), b.copy(), kr, mr)]


def _remembered(model: FEModel, b: np.ndarray):
    """``(K_r, M_r)`` of the last condensation when it was of ``model`` (the same object) on boundary ``b``."""
    for ref, b0, kr, mr in _LAST_CONDENSED:
        if ref() is model and np.array_equal(b0, b):
            return kr.copy(), mr.copy()
    return None


def _interior(model: FEModel, i: np.ndarray):
    """``K_ii`` (CSC) and ``M_ii`` (CSR), the interior blocks."""
    import scipy.sparse as sp

    return sp.csc_matrix(model.stiffness[i][:, i]), sp.csr_matrix(model.mass[i][:, i])


def _condense(model: FEModel, b: np.ndarray, i: np.ndarray, interior=None):
    """Guyan parts: factor of K_ii, X = -K_ii⁻¹ K_ib, reduced K and M (``interior``: :func:`_interior`)."""
    import scipy.sparse as sp

    from railvib.progress import stage

    stage("factorisation")
    k, m = model.stiffness, model.mass
    kii, mii = _interior(model, i) if interior is None else interior
    kib_s = sp.csr_matrix(k[i][:, b])  # sparse: only the interior DOFs next to the boundary couple
    kib = kib_s.toarray()
    try:
        lu = SPDFactor(kii)
    except RuntimeError as exc:
        raise AnalysisError(f"reduction: {b.size} boundary DOFs leave the interior singular ({exc}); expected "
                            "interface nodes that hold every rigid-body motion (>= 3 non-collinear nodes)")
    stage("constraint modes")
    x = -solve_many(kii, kib, lu)  # the constraint modes: all boundary DOFs as right-hand sides at once
    if not np.all(np.isfinite(x)):
        raise AnalysisError("reduction: interior stiffness is singular, expected interface nodes that hold "
                            "every rigid-body motion (>= 3 non-collinear nodes)")
    kr = k[b][:, b].toarray() + kib_s.T @ x
    mib_s = sp.csr_matrix(m[i][:, b])  # empty for a lumped mass
    mbx = mib_s.T @ x
    mr = m[b][:, b].toarray() + mbx + mbx.T + _xt_m_x(x, mii)
    return lu, kii, mii, x, mib_s, 0.5 * (kr + kr.T), 0.5 * (mr + mr.T)


def _xt_m_x(x: np.ndarray, mii) -> np.ndarray:
    """``Xᵀ M_ii X``; for a lumped (diagonal) mass one symmetric rank-k product of ``√m X``, half the flops."""
    d = mii.diagonal()
    if mii.nnz != np.count_nonzero(d) or np.any(d < 0):
        return x.T @ (mii @ x)
    from scipy.linalg.blas import dsyrk

    upper = dsyrk(1.0, np.sqrt(d)[:, None] * x, trans=1)  # upper triangle of (√m X)ᵀ (√m X)
    return np.triu(upper) + np.triu(upper, 1).T


def guyan(model: FEModel, node_rows, *, rotations: bool = False) -> ReducedModel:
    """Guyan (static) condensation of ``model`` to the translations (and, with ``rotations``, the
    rotations) of the interface node rows."""
    from railvib.progress import job

    rows, b, i, layout, rot = _partition(model, node_rows, rotations)
    known = _remembered(model, b)
    if known is not None:  # the static part of a Craig-Bampton reduction just made
        kr, mr = known
    else:
        with job("Guyan", 2):
            *_, kr, mr = _condense(model, b, i)
    return ReducedModel("guyan", kr, mr, model.node_ids[rows], model.node_xyz[rows], layout, b.size,
                        model.n_rigid, np.zeros(0), rot)


def craig_bampton(model: FEModel, node_rows, n_fixed_modes: int, *, rotations: bool = False) -> ReducedModel:
    """Craig-Bampton reduction: interface translations (and rotations, with ``rotations``) +
    ``n_fixed_modes`` fixed-interface modes."""
    n_q = int(n_fixed_modes)
    if n_q < 0:
        raise SpecError(f"Craig-Bampton: n_fixed_modes={n_fixed_modes} must be >= 0")
    from railvib.progress import job

    rows, b, i, layout, rot = _partition(model, node_rows, rotations)
    if n_q >= i.size - 1:
        raise SpecError(f"Craig-Bampton: n_fixed_modes={n_q} must be < {i.size - 1} (interior DOFs)")
    interior = _interior(model, i)
    kii, mii = interior
    # the fixed-interface modes on the second core (their own factor of K_ii) while the constraint modes
    # are solved here; computed here after them (on their factor) where no process can be forked
    factored: dict = {}
    side = Aside(lambda: _fixed_interface_modes(kii, mii, n_q, factored.get("lu"))) if n_q else None
    try:
        with job("Craig-Bampton", 3 if n_q else 2) as bar:
            factored["lu"], kii, mii, x, mib_s, kr, mr = _condense(model, b, i, interior)
            _remember(model, b, kr, mr)
            if n_q == 0:
                return ReducedModel("craig-bampton", kr, mr, model.node_ids[rows], model.node_xyz[rows], layout,
                                    b.size, model.n_rigid, np.zeros(0), rot)
            bar.stage("fixed-interface modes (Lanczos)")
            lam, phi = side.result(0)
    finally:
        if side is not None:
            side.close()
    order = np.argsort(lam)
    lam, phi = lam[order], phi[:, order]
    phi = orient(phi / np.sqrt(np.einsum("in,in->n", phi, mii @ phi)))
    mbq = mib_s.T @ phi + x.T @ (mii @ phi)
    nb = b.size
    k_full = np.zeros((nb + n_q, nb + n_q))
    k_full[:nb, :nb] = kr
    k_full[nb:, nb:] = np.diag(lam)
    m_full = np.eye(nb + n_q)
    m_full[:nb, :nb] = mr
    m_full[:nb, nb:] = mbq
    m_full[nb:, :nb] = mbq.T
    return ReducedModel("craig-bampton", k_full, m_full, model.node_ids[rows], model.node_xyz[rows], layout,
                        nb, model.n_rigid, np.sqrt(np.abs(lam)) / (2 * np.pi), rot)


def _fixed_interface_modes(kii, mii, n_q: int, lu: SPDFactor | None = None) -> tuple[np.ndarray, np.ndarray]:
    """The ``n_q`` lowest eigenpairs of ``K_ii φ = λ M_ii φ`` (shift-invert Lanczos about 0; K_ii is positive
    definite, the interface holds the body); ``lu``: K_ii's factor where made already."""
    import scipy.sparse.linalg as spla

    lu = SPDFactor(kii) if lu is None else lu
    return spla.eigsh(kii, k=n_q, M=mii, sigma=0.0, which="LM", OPinv=lu.operator())


def reduced_modes(reduced: ReducedModel, n_modes: int | None = None, labels=None) -> ModalData:
    """Free-free elastic modes of the reduced model at its interface nodes (rigid modes dropped).

    Shapes are mass-normalised with the reduced mass, i.e. modal mass 1 kg in the full model too.
    """
    return _reduced_modes(reduced, n_modes, labels)[0]


def reduced_modes_with_rotations(reduced: ReducedModel, n_modes: int | None = None,
                                 labels=None) -> tuple[ModalData, np.ndarray]:
    """As :func:`reduced_modes`, plus the (p, 3, n) rotations (rad per √kg) of the interface nodes.

    Needs a model reduced with ``rotations=True``.
    """
    if reduced.rotation_layout is None:
        raise SpecError("reduced modes with rotations: the model was reduced without rotations, expected "
                        "guyan(..., rotations=True) or craig_bampton(..., rotations=True)")
    return _reduced_modes(reduced, n_modes, labels)


def _reduced_modes(reduced: ReducedModel, n_modes, labels) -> tuple[ModalData, np.ndarray | None]:
    size = reduced.stiffness.shape[0]
    keep = size
    if reduced.rotation_layout is not None or n_modes is not None:
        # only the lowest modes: a subset of a dense eigenproblem costs a fifth of the whole (~400 DOFs).
        # Rotational boundary DOFs have tiny rotary inertia and very high frequencies, which would also
        # defeat split_rigid's "lowest elastic far below the highest" test: it checks the lowest 30 at most
        keep = reduced.n_rigid + min(30 if n_modes is None else max(int(n_modes), 30), size - reduced.n_rigid)
    lam, vec = _reduced_eigh(reduced, keep)
    modes = split_rigid(lam, vec, reduced.n_rigid, f"{reduced.method} reduced modes")
    n = modes.frequencies_hz.size if n_modes is None else int(n_modes)
    if not 1 <= n <= modes.frequencies_hz.size:
        raise AnalysisError(f"reduced modes: n_modes={n_modes} must be in 1..{size - reduced.n_rigid} "
                            f"(the {reduced.method} model's elastic modes)")
    phi = modes.vectors[: reduced.n_boundary, :n]
    shapes = np.zeros(reduced.layout.shape + (n,))
    have = reduced.layout >= 0
    shapes[have] = phi[reduced.layout[have]]
    rot = None
    if reduced.rotation_layout is not None:
        rot = np.zeros(reduced.rotation_layout.shape + (n,))
        have = reduced.rotation_layout >= 0
        rot[have] = phi[reduced.rotation_layout[have]]
    if labels is None:
        labels = [f"mode {k + 1}" for k in range(n)]
    return ModalData(modes.frequencies_hz[:n], labels, reduced.node_ids, reduced.node_xyz, shapes), rot


#: The last reduced eigenproblem solved: (weakrefs to K_r and M_r, modes kept, eigenvalues, vectors). The
#: vehicle's basis and Table 2 ask for the same lowest modes of one reduced model; the second is free.
_LAST_EIGH: list = []


def _reduced_eigh(reduced: ReducedModel, keep: int) -> tuple[np.ndarray, np.ndarray]:
    """The lowest ``keep`` eigenpairs of ``K_r φ = λ M_r φ`` (all of them when ``keep`` is the size)."""
    import weakref

    import scipy.linalg as sla

    k, m = reduced.stiffness, reduced.mass
    for kref, mref, n, lam, vec in _LAST_EIGH:
        if kref() is k and mref() is m and n == keep:
            return lam.copy(), vec.copy()
    if keep < k.shape[0]:
        lam, vec = sla.eigh(k, m, subset_by_index=[0, keep - 1])
    else:
        lam, vec = sla.eigh(k, m)
    _LAST_EIGH[:] = [(weakref.ref(k), weakref.ref(m), keep, lam, vec)]
    return lam.copy(), vec.copy()


def mac(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Modal assurance criterion between the columns of a (d, n) and b (d, m): (n, m) in [0, 1]."""
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    num = np.abs(a.T @ b) ** 2
    den = np.outer(np.einsum("dn,dn->n", a, a), np.einsum("dm,dm->m", b, b))
    return num / np.where(den > 0, den, np.inf)


@dataclass(frozen=True, eq=False)
class ModeComparison:
    """Original vs reduced modes, paired by order (as in the paper's Table 2).

    ``error_percent = (f_original - f_reduced) / f_original * 100`` (negative when the reduced model is
    stiffer, the paper's sign). ``mac`` is the full (n_original, n_reduced) MAC matrix on the interface
    translations; ``mac_diagonal`` the MAC of each pair; ``best_match`` the reduced mode of highest MAC.
    """

    labels: np.ndarray
    original_hz: np.ndarray
    reduced_hz: np.ndarray
    error_percent: np.ndarray
    mac: np.ndarray
    mac_diagonal: np.ndarray
    best_match: np.ndarray

    def table(self) -> str:
        """A plain-text table: No., label, original, reduced, error %, MAC."""
        lines = [f"{'No.':>3}  {'mode':<24} {'original Hz':>11} {'reduced Hz':>10} {'error %':>8} {'MAC':>6}"]
        for k in range(self.original_hz.size):
            lines.append(f"{k + 1:>3}  {self.labels[k]:<24} {self.original_hz[k]:>11.2f} "
                         f"{self.reduced_hz[k]:>10.2f} {self.error_percent[k]:>8.2f} {self.mac_diagonal[k]:>6.3f}")
        return "\n".join(lines)


def compare_modes(original: ModalData, reduced: ModalData, n_modes: int | None = None) -> ModeComparison:
    """Compare the first ``n_modes`` modes of ``original`` (restricted to the reduced model's nodes)."""
    orig = original.select_nodes(reduced.node_ids)
    n = min(orig.n_modes, reduced.n_modes) if n_modes is None else int(n_modes)
    if not 1 <= n <= min(orig.n_modes, reduced.n_modes):
        raise AnalysisError(f"compare modes: n_modes={n_modes} must be in 1..{min(orig.n_modes, reduced.n_modes)}")
    a = orig.shapes[:, :, :n].reshape(-1, n)
    b = reduced.shapes[:, :, :n].reshape(-1, n)
    m = mac(a, b)
    fo, fr = orig.frequencies_hz[:n], reduced.frequencies_hz[:n]
    return ModeComparison(orig.labels[:n], fo, fr, (fo - fr) / fo * 100.0, m, np.diag(m).copy(),
                          np.argmax(m, axis=1))
