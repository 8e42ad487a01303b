"""Vectorised analyses of a stack of design points (B systems of one structure at once).

The methods are those of the single-point functions, written over a leading batch axis (numpy
broadcasts ``eigh``, ``eig`` and ``solve`` over stacks):

- modes: the eigenvalues of the first-order form, labelled by kinetic-energy share as
  :func:`railvib.analysis.modes.modal_analysis` does;
- frequency response: the scaled undamped-modal first-order form (full projected damping ``ΦᵀCΦ``,
  :func:`railvib.analysis.first_order.undamped`), diagonalised per point, for every symmetric system
  (the single-point FRF takes the balanced state space where the mass matrix is diagonal: the two
  agree to about 1e-11 of the peak, LAPACK's balancing having no stacked form in numpy);
  the modal sum is taken per conjugate pair in real arithmetic,
  ``(a + iωb) / (|λ|² − ω² − 2iω Re λ)``. Each point is checked against direct solves at a few
  frequencies and recomputed by direct solves where they differ by more than ``MODAL_RTOL`` of its peak.
  A stack of a few points takes the single-point FRF point by point instead, where its compiled
  operand stage was built (:mod:`railvib.sweep.point_by_point`): cheaper than stacked calls for so few;
- the peak of a frequency response (``frf_peak``, :mod:`railvib.sweep.peak`): the modal sum only on the
  frequency segments whose bound reaches the peak, which is still the grid's maximum;
- responses to given inputs on the DOFs those inputs reach (:func:`reached_dofs`);
- static deflection: ``K_static x = f_gravity``;
- impact: the exact first-order-hold recursion of the diagonal modal system.

Memory is bounded by the stack size: frequency grids are evaluated in blocks of points.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable

import numpy as np

from railvib.analysis.frequency_response import MODAL_RTOL
from railvib.core.coupling import connected_parts
from railvib.sweep import point_by_point
from railvib.sweep.assembly import Coupling, Structure

RIGID_TOL_HZ = 1e-6
_BLOCK = 2_000_000  # elements of the (points, frequencies, modes) intermediates per block
_CACHE = 262_144  # elements of the modal-sum intermediates per inner block (fewer Python steps, in L2/L3)
_N_CHECK = 6


def _t(a: np.ndarray) -> np.ndarray:
    return np.swapaxes(a, -1, -2)


def _solve_eigenvectors(lam: np.ndarray, v: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``V⁻¹ b`` (B, N, m) for the eigenvectors ``v`` (B, N, N) of real matrices, by a real factorisation.

    A conjugate pair ``v_j = w_j + i w_{j+1}``, ``v_{j+1} = conj(v_j)`` (LAPACK's order: positive imaginary
    part first) spans the real columns ``w_j, w_{j+1}``; with ``W x = b`` real, ``y_j = (x_j − i x_{j+1})/2`` and
    ``y_{j+1} = conj(y_j)``. A quarter of the work of a complex solve, the same answer to round-off.
    """
    if np.iscomplexobj(b):
        return np.linalg.solve(v, b)
    first = lam.imag > 0  # (B, N): the first column of a pair
    second = np.zeros_like(first)
    second[:, 1:] = first[:, :-1]
    w = np.where(second[:, None, :], np.roll(v.imag, 1, axis=-1), v.real)
    x = np.linalg.solve(w, b)
    up = np.roll(x, -1, axis=1)  # x_{j+1} at row j
    down = np.roll(x, 1, axis=1)  # x_{j-1} at row j
    f, sc = first[:, :, None], second[:, :, None]
    return np.where(f, 0.5 * (x - 1j * up), np.where(sc, 0.5 * (down + 1j * x), x + 0j))


def reached_dofs(pattern: Coupling, inputs: tuple[int, ...]) -> np.ndarray:
    """The DOFs the ``inputs`` set in motion: the connected parts of the coupling graph that hold a DOF
    an input acts on.

    ``pattern.links`` (n, n): M, C or K links two DOFs at some design point; ``pattern.loaded`` (n, m): B0
    or B1 acts on a DOF. The DOFs outside are not excited at any frequency, so a response to these inputs
    is the same on the smaller system.
    """
    part = connected_parts(pattern.links)
    excited = np.zeros(part.size, bool)
    excited[part[pattern.loaded[:, list(inputs)].any(axis=1)]] = True
    return np.flatnonzero(excited[part])


_BY_DOF = {  # the axes of each stacked array that run over the DOFs
    "m": (1, 2), "c": (1, 2), "k": (1, 2), "ks": (1, 2), "b0": (1,), "b1": (1,), "fg": (1,),
    "sd": (2,), "sv": (2,), "sa": (2,), "srows": (2,),
}


class StackedSystem:
    """B design points of one :class:`~railvib.sweep.assembly.Structure`, their arrays stacked (B, ...).

    With ``pattern`` (:attr:`railvib.sweep.assembly.AffineModel.pattern`), responses to given inputs are
    computed on the DOFs those inputs reach (:func:`reached_dofs`): the vertical model's bogie pitch does
    not couple to the carbody, so a unit's force never moves it, and a smaller eigenproblem gives the same
    response. Mode tables always use every DOF.
    """

    def __init__(self, structure: Structure, arrays: dict[str, np.ndarray],
                 pattern: Coupling | None = None):
        self.structure = structure
        self.a = arrays
        self.pattern = pattern
        self._modal = None
        self._direct: dict = {}  # direct solutions at check frequencies, per (frequencies, points)
        self._parts: dict = {}  # inputs -> the stack on the DOFs they reach

    def part(self, inputs: tuple[int, ...]) -> StackedSystem:
        """This stack restricted to the DOFs ``inputs`` reach (itself without a pattern, or when they reach
        every DOF or none)."""
        if self.pattern is None:
            return self
        key = tuple(inputs)
        got = self._parts.get(key)
        if got is None:
            memo = self.pattern.memo
            if key not in memo:  # per model: the DOFs and their structure, for every batch
                dofs = reached_dofs(self.pattern, key)
                memo[key] = None if dofs.size in (0, self.n_dofs) else (dofs, self._sub_structure(dofs))
            got = self if memo[key] is None else self._restricted(*memo[key])
            self._parts[key] = got
        return got

    @property
    def n_dofs(self) -> int:
        return self.a["m"].shape[-1]

    def _sub_structure(self, dofs: np.ndarray) -> Structure:
        st = self.structure
        ns = self.n_dofs - st.n_internal  # internal states come last, and stay last
        pick = lambda names: tuple(names[j] for j in dofs)
        return dataclasses.replace(st, dofs=pick(st.dofs), dof_body=pick(st.dof_body),
                                   dof_motion=pick(st.dof_motion), n_internal=int((dofs >= ns).sum()))

    def _restricted(self, dofs: np.ndarray, structure: Structure) -> StackedSystem:
        arrays = {}
        for name, arr in self.a.items():
            for axis in _BY_DOF.get(name, ()):
                arr = np.take(arr, dofs, axis=axis)
            arrays[name] = arr
        return StackedSystem(structure, arrays)

    @property
    def size(self) -> int:
        return self.a["m"].shape[0]

    # --- modal form ---------------------------------------------------------------------------
    def modal(self):
        """(lam (B,N), left (B,p,N), right (B,N,m), d (B,p,m), e (B,p,m)): poles and residue factors."""
        if self._modal is None:
            self._modal = self._modal_form()
        return self._modal[:5]

    def shapes(self) -> np.ndarray:
        """Physical mode shapes q (B, n, N) of the poles of :meth:`modal` (computed on first use)."""
        self.modal()
        if callable(self._modal[5]):
            self._modal = self._modal[:5] + (self._modal[5](),)
        return self._modal[5]

    def _modal_form(self):
        if not getattr(self.structure, "symmetric", True):
            return self._modal_form_state()
        a = self.a
        m, c, k = a["m"], a["c"], a["k"]
        n = m.shape[-1]
        linv = np.linalg.inv(np.linalg.cholesky(m))
        kt = linv @ k @ _t(linv)
        w2, psi = np.linalg.eigh(0.5 * (kt + _t(kt)))
        phi = _t(linv) @ psi
        omega = np.sqrt(np.clip(w2, 0.0, None))
        s = np.where(omega > 1e-9 * np.maximum(omega.max(axis=-1, keepdims=True), 1e-300), omega, 1.0)
        cm = _t(phi) @ c @ phi
        p0, p1 = _t(phi) @ a["b0"], _t(phi) @ a["b1"]
        dd, dv, da = a["sd"] @ phi, a["sv"] @ phi, a["sa"] @ phi
        bsz = m.shape[0]
        big = np.zeros((bsz, 2 * n, 2 * n))
        idx = np.arange(n)
        big[:, idx, n + idx] = s
        big[:, n + idx, idx] = -w2 / s
        big[:, n:, n:] = -cm
        bvec = np.concatenate([s[:, :, None] * p1, p0 - cm @ p1], axis=1)
        cvec = np.concatenate([(dd - da * w2[:, None, :]) / s[:, None, :], dv - da @ cm], axis=2)
        d = a["td"] + dv @ p1 + da @ (p0 - cm @ p1)
        e = a["tv"] + da @ p1
        lam, v = np.linalg.eig(big)  # LAPACK's vectors have unit norm
        right = _solve_eigenvectors(lam, v, bvec)
        left = cvec @ v
        return lam, left, right, d, e, lambda: phi @ (v[:, :n, :] / s[:, :, None])

    def _modal_form_state(self):
        """The modal form of non-symmetric systems and systems with internal states (a 3D vehicle's contact,
        its Maxwell branches): the first-order state matrix of :meth:`railvib.core.system.LinearSystem.state_space`,
        stacked, and its eigenvectors."""
        a = self.a
        m, c, k, b0, b1 = a["m"], a["c"], a["k"], a["b0"], a["b1"]
        sd, sv, sa, td, tv = a["sd"], a["sv"], a["sa"], a["td"], a["tv"]
        bsz, n = m.shape[:2]
        ni = getattr(self.structure, "n_internal", 0)
        ns = n - ni
        nb = b0.shape[-1]
        eye = np.broadcast_to(np.eye(ns), (bsz, ns, ns))
        minv = np.linalg.solve(m[:, :ns, :ns], np.concatenate([k[:, :ns], c[:, :ns, :ns], b1[:, :ns], b0[:, :ns]], -1))
        minv_k, minv_c = minv[..., :n], minv[..., n:n + ns]
        minv_b1, minv_b0 = minv[..., n + ns:n + ns + nb], minv[..., n + ns + nb:]
        big = np.zeros((bsz, n + ns, n + ns))
        big[:, :ns, n:] = eye
        big[:, n:, :n] = -minv_k
        big[:, n:, n:] = -minv_c
        b_vel = minv_b0 - minv_c @ minv_b1
        if ni:
            cinv = np.linalg.solve(c[:, ns:, ns:], np.concatenate([k[:, ns:], b0[:, ns:]], -1))
            big[:, ns:n, :n] = -cinv[..., :n]
            bvec = np.concatenate([minv_b1, cinv[..., n:], b_vel], axis=1)
        else:
            bvec = np.concatenate([minv_b1, b_vel], axis=1)
        sv_s, sv_u, sa_s = sv[..., :ns], sv[..., ns:], sa[..., :ns]
        cvec = np.concatenate([sd, np.zeros(sd.shape[:2] + (ns,))], axis=-1)
        cvec[..., n:] += sv_s
        cvec += sv_u @ big[:, ns:n] + sa_s @ big[:, n:]
        d = td + sv_s @ minv_b1 + sa_s @ b_vel
        if ni:
            d = d + sv_u @ cinv[..., n:]
        e = tv + sa_s @ minv_b1
        lam, v = np.linalg.eig(big)  # LAPACK's vectors have unit norm
        right = _solve_eigenvectors(lam, v, bvec)
        left = cvec @ v
        return lam, left, right, d, e, lambda: v[:, :n, :]

    # --- modes --------------------------------------------------------------------------------
    def mode_table(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Modes as modal_analysis keeps and sorts them: frequency (Hz), body index, DOF index, (B, N).

        Dropped roots (overdamped, the second of each rigid pair) are sorted last with NaN frequency.
        """
        lam = self.modal()[0]
        q = self.shapes()
        st = self.structure
        wn = np.abs(lam)
        scale = np.maximum(wn, 1.0)
        rigid = wn < 2 * np.pi * RIGID_TOL_HZ
        keep = ((lam.imag > 1e-9 * scale) & ~rigid) | (rigid & (np.cumsum(rigid, axis=-1) % 2 == 1))
        e = np.abs(q) ** 2 * np.diagonal(self.a["m"], axis1=1, axis2=2)[:, :, None]  # (B, n, N)
        bodies = list(st.bodies) or sorted(set(st.dof_body))
        dof_body = np.asarray(st.dof_body)
        member = np.stack([dof_body == b for b in bodies], axis=1).astype(float)  # (n, nb)
        shares = np.einsum("bdn,dk->bnk", e, member)
        body = np.argmax(shares, axis=-1)  # (B, N)
        masked = np.where(member.T[body].transpose(0, 2, 1) > 0, e, -1.0)  # (B, n, N)
        dof = np.argmax(masked, axis=1)
        freq = np.where(keep, wn / (2 * np.pi), np.inf)
        order = np.argsort(freq, axis=-1, kind="stable")
        take = lambda arr: np.take_along_axis(arr, order, axis=-1)
        f = take(freq)
        return np.where(np.isfinite(f), f, np.nan), take(body), take(dof)

    def follow_mode(self, reference: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Frequency (Hz) and MAC (B,) of the mode most like ``reference`` (a complex shape over the DOFs) at
        each point, over the kept modes (oscillating ones, one per rigid pair). The MAC is weighted by the
        point's mass diagonal, ``|rᴴWq|² / ((rᴴWr)(qᴴWq))``: DOFs of different units (a modal coordinate, a
        unit's bounce, a pitch angle) then count by their kinetic energy, as the mode labels do."""
        lam = self.modal()[0]
        q = self.shapes()
        wn = np.abs(lam)
        scale = np.maximum(wn, 1.0)
        rigid = wn < 2 * np.pi * RIGID_TOL_HZ
        keep = ((lam.imag > 1e-9 * scale) & ~rigid) | (rigid & (np.cumsum(rigid, axis=-1) % 2 == 1))
        r = np.asarray(reference, complex)
        w = np.diagonal(self.a["m"], axis1=1, axis2=2)  # (B, n); internal states carry no mass, no weight
        num = np.abs(np.einsum("d,bd,bdk->bk", r.conj(), w, q)) ** 2
        den = np.einsum("d,bd->b", np.abs(r) ** 2, w)[:, None] * np.einsum("bd,bdk->bk", w, np.abs(q) ** 2)
        mac = np.where(keep & (den > 0), num / np.where(den > 0, den, 1.0), -1.0)
        best = np.argmax(mac, axis=1)
        rows = np.arange(len(best))
        return wn[rows, best] / (2 * np.pi), mac[rows, best]

    # --- frequency response -------------------------------------------------------------------
    def _pair_terms(self, o: int, i: int):
        lam, left, right, d, e = self.modal()
        r = left[:, o, :] * right[:, :, i]  # residues (B, N)
        imag = lam.imag
        weight = np.where(imag > 0, 1.0, np.where(imag == 0, 0.5, 0.0))
        order = np.argsort(imag < 0, axis=-1, kind="stable")
        kmax = int((imag >= 0).sum(axis=-1).max())
        sel = order[:, :kmax]
        lam_s = np.take_along_axis(lam, sel, -1)
        r_s = np.take_along_axis(r, sel, -1)
        w_s = np.take_along_axis(weight, sel, -1)
        coef_a = -2.0 * (r_s * lam_s.conj()).real * w_s
        coef_b = 2.0 * r_s.real * w_s
        return coef_a, coef_b, np.abs(lam_s) ** 2, -2.0 * lam_s.real, d[:, o, i], e[:, o, i]

    def frf_modal(self, o: int, i: int, omega: np.ndarray, points: slice = slice(None)) -> np.ndarray:
        """H (B', nf) of output ``o`` to input ``i`` by the modal pair sum.

        A pair adds ``(β + iωα) / (c − ω² + iωd)``; with ``g = 1/|den|²`` that is
        ``Re = Σ (β·den_r + ωα·den_i) g``, ``Im = Σ (ωα·den_r − β·den_i) g``. The (points, frequencies,
        pairs) intermediates are worked in blocks of ``_CACHE`` elements so they stay in cache.
        """
        ca, cb, cc, cd, d, e = (t[points] for t in self._pair_terms(o, i))
        bsz, kk = ca.shape
        nf = omega.size
        h = np.empty((bsz, nf), complex)
        fstep = max(1, min(nf, _CACHE // max(1, kk)))
        pstep = max(1, _CACHE // max(1, fstep * kk))
        coef = np.stack([ca, cb], axis=-1)  # (B, K, 2): β, α
        w2 = omega * omega
        for p0 in range(0, bsz, pstep):
            sl = slice(p0, min(bsz, p0 + pstep))
            c_s, d_s, k_s = cc[sl, None, :], cd[sl, None, :], coef[sl]
            for f0 in range(0, nf, fstep):
                w = omega[f0:f0 + fstep]
                den_r = c_s - w2[f0:f0 + fstep, None]
                den_i = d_s * w[:, None]
                g = den_r * den_r
                g += den_i * den_i
                np.reciprocal(g, out=g)
                den_r *= g
                den_i *= g
                pr = den_r @ k_s  # (b, f, 2): Σβ g den_r, Σα g den_r
                pi = den_i @ k_s
                hs = h[sl, f0:f0 + w.size]
                hs.real = pr[..., 0] + w * pi[..., 1] + d[sl, None].real
                hs.imag = w * (pr[..., 1] + e[sl, None].real) - pi[..., 0] + d[sl, None].imag
        return h

    def frf_peak(self, o: int, i: int, omega: np.ndarray) -> tuple[np.ndarray, int]:
        """``max |H|`` over the grid ``omega`` per point, as ``frf_reduce(o, i, omega, max |H|)`` gives it, and
        the count of direct fallbacks: :func:`railvib.sweep.peak.grid_peak` on the DOFs ``i`` reaches."""
        from railvib.sweep.peak import grid_peak

        part = self.part((i,))
        return grid_peak(part, o, i, np.asarray(omega, float))

    def frf_direct(self, o: int, i: int, omega: np.ndarray, points: slice | np.ndarray = slice(None)) -> np.ndarray:
        """H (B', nf) by direct solves of ``(K + iωC − ω²M) X = B0 + iωB1`` (the reference path).

        The solution for every input is kept for the last few (frequencies, points) asked, so metrics that
        check one output against several inputs (or several outputs) at the same frequencies factor once.
        """
        part = self.part((i,))
        if part is not self:
            return part.frf_direct(o, i, omega, points)
        a = {k: v[points] for k, v in self.a.items() if k in ("sd", "sv", "sa", "td", "tv")}
        small = isinstance(points, slice) and omega.size <= 4 * _N_CHECK
        x = self._direct_states(omega, points, slice(None) if small else slice(i, i + 1))
        x = x[..., i] if small else x[..., 0]  # (B', nf, n)
        y = (x @ a["sd"][:, o, :, None] + 1j * omega[None, :, None] * (x @ a["sv"][:, o, :, None])
             - omega[None, :, None] ** 2 * (x @ a["sa"][:, o, :, None]))[..., 0]
        return y + a["td"][:, None, o, i] + 1j * omega[None, :] * a["tv"][:, None, o, i]

    def _direct_states(self, omega: np.ndarray, points: slice | np.ndarray, inputs: slice) -> np.ndarray:
        """X (B', nf, n, inputs) of ``(K + iωC − ω²M) X = B0 + iωB1``; all inputs at a few frequencies
        (``inputs = slice(None)``) are remembered per (frequencies, points)."""
        key = None
        if isinstance(points, slice) and inputs == slice(None):
            key = (omega.tobytes(), points.start, points.stop, points.step)
            hit = self._direct.get(key)
            if hit is not None:
                return hit
        a = {k: v[points] for k, v in self.a.items() if k in ("m", "c", "k")}
        a["b0"], a["b1"] = self.a["b0"][points][..., inputs], self.a["b1"][points][..., inputs]
        bsz, n = a["m"].shape[:2]
        x = np.empty((bsz, omega.size, n, a["b0"].shape[-1]), complex)
        step = max(1, _BLOCK // max(1, n * n))
        fstep = max(1, step // max(1, bsz))
        for f0 in range(0, omega.size, fstep):
            w = omega[f0:f0 + fstep][None, :, None, None]
            z = np.empty((bsz, w.shape[1], n, n), complex)  # K − ω²M + iωC, built in place
            np.multiply(a["m"][:, None], -w * w, out=z.real)
            z.real += a["k"][:, None]
            np.multiply(a["c"][:, None], w, out=z.imag)
            rhs = np.empty((bsz, w.shape[1]) + a["b0"].shape[1:], complex)
            rhs.real = a["b0"][:, None]
            np.multiply(a["b1"][:, None], w, out=rhs.imag)
            x[:, f0:f0 + w.shape[1]] = np.linalg.solve(z, rhs)
        if key is not None:
            if len(self._direct) > 8:
                self._direct.clear()
            self._direct[key] = x
        return x

    def frf_reduce(self, o: int, i: int, omega: np.ndarray, reduce: Callable[[np.ndarray], np.ndarray]
                   ) -> tuple[np.ndarray, int]:
        """``reduce(H)`` per point ((B', nf) → (B',)), evaluated in blocks; and the count of direct fallbacks."""
        return self.frf_combine(o, (i,), omega, lambda hs, rows: reduce(hs[0]))

    def frf_combine(self, o: int, inputs: tuple[int, ...], omega: np.ndarray,
                    reduce: Callable[[list[np.ndarray], slice], np.ndarray]) -> tuple[np.ndarray, int]:
        """``reduce([H_i for i in inputs], rows)`` per block of points ((B', nf) each → (B',)); fallbacks.

        The modal sum is checked against direct solves at a few frequencies; points that differ by more
        than ``MODAL_RTOL`` of their peak (or give non-finite values) are recomputed by direct solves.
        Memory is bounded by the block, never by the number of points.
        """
        part = self.part(inputs)
        if part is not self:
            return part.frf_combine(o, inputs, omega, reduce)
        if point_by_point.applies(self):
            return point_by_point.frf_combine(self, o, inputs, omega, reduce)
        bsz = self.size
        out = np.empty(bsz)
        kk = self.modal()[0].shape[1]
        step = max(1, _BLOCK // max(1, omega.size * kk * len(inputs)))
        check = np.unique(np.linspace(0, omega.size - 1, min(_N_CHECK, omega.size)).round().astype(int))
        fallbacks = 0
        for s0 in range(0, bsz, step):
            sl = slice(s0, min(bsz, s0 + step))
            hs = []
            for i in inputs:
                h = self.frf_modal(o, i, omega, sl)
                ref = self.frf_direct(o, i, omega[check], sl)
                peak = np.abs(h).max(axis=1)
                diff = np.abs(h[:, check] - ref).max(axis=1)
                with np.errstate(invalid="ignore", divide="ignore"):
                    rel = np.where(peak > 0, diff / peak, np.where(diff > 0, np.inf, 0.0))
                bad = ~(np.nan_to_num(rel, nan=np.inf) <= MODAL_RTOL)
                if bad.any():
                    h[bad] = self.frf_direct(o, i, omega, np.flatnonzero(bad) + s0)
                    fallbacks += int(bad.sum())
                hs.append(h)
            out[sl] = reduce(hs, sl)
        return out, fallbacks

    # --- static and time domain ---------------------------------------------------------------
    def static_compression(self) -> np.ndarray:
        """|element relative displacement| (B, rows) under gravity with the static stiffness."""
        x = np.linalg.solve(self.a["ks"], self.a["fg"][..., None])
        return np.abs(self.a["srows"] @ x)[..., 0]

    def pulse_peak(self, o: int, i: int, w: np.ndarray, w_dot: np.ndarray, dt: float) -> np.ndarray:
        """Largest |y| of output ``o`` under the input history ``w`` (nt,) on input ``i``, zero initial state.

        The diagonal modal system ``ξ' = λξ + r w`` is advanced exactly for an input linear between
        samples: ``ξ⁺ = e^z ξ + r h [(φ1 − φ2) w_k + φ2 w_{k+1}]``, ``z = λh``, ``φ1 = (e^z − 1)/z``,
        ``φ2 = (e^z − 1 − z)/z²``; the output is ``y = Re(L ξ) + D w + E w'``.
        """
        lam, left, right, d, e = self.modal()
        z = lam * dt
        small = np.abs(z) < 1e-4
        zs = np.where(small, 1.0, z)
        em1 = np.expm1(zs)
        phi1 = np.where(small, 1 + z / 2 + z * z / 6, em1 / zs)
        phi2 = np.where(small, 0.5 + z / 6 + z * z / 24, (em1 - zs) / (zs * zs))
        r, lo = right[:, :, i], left[:, o, :]
        decay = np.exp(z)
        ga, gb = lo * r * dt * (phi1 - phi2), lo * r * dt * phi2  # output-scaled modal states
        xi = np.zeros(lam.shape, complex)
        dd, ee = d[:, o, i], e[:, o, i]
        peak = np.abs(dd * w[0] + ee * w_dot[0])
        for k in range(w.size - 1):
            xi = decay * xi + ga * w[k] + gb * w[k + 1]
            y = xi.sum(axis=1).real + dd * w[k + 1] + ee * w_dot[k + 1]
            np.maximum(peak, np.abs(y), out=peak)
        return peak
