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
    The first-order form whose modes are summed depends on the mass matrix
    (:mod:`railvib.analysis.first_order`): a diagonal one (lumped and modal bodies, every built-in
    vehicle) the balanced physical state, a full one (FE carbodies reduced by Guyan or Craig–Bampton)
    the scaled state of the undamped modes, which keeps the eigenvectors near unitary.

    The residues come from LAPACK's real eigenvectors (a conjugate pair's ``x ± iy`` is two real
    columns) and one real LU factorisation, which also gives the condition estimate
    (:mod:`railvib.analysis.real_eigen`). On a lumped system the small-matrix work around those LAPACK
    calls is compiled where the package's C extension was built (:mod:`railvib.analysis.compiled_operands`).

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
The modal sum's operands, with the modes they come from, are remembered by the content of the matrices
they depend on (:mod:`railvib.analysis.eigen_memo`): the same system, outputs and inputs asked again, for
other frequencies, skip the eigensolution; a changed matrix is a new key. Other outputs or inputs of the
same system solve it again (0.3–0.5 ms for a vertical vehicle): one key per call keeps a first call cheap.
The forms with internal states and the general state space (3D vehicles) also remember their modes under
a key of their own (:mod:`railvib.analysis.first_order`).

Accuracy is relative to the peak of each (output, input) pair over the frequencies asked for:
deep in a roll-off (a long chain's transmissibility falls far below the peak) the modal sum of
residues cannot resolve values below about ``1e-12`` of the peak; ask for ``"direct"`` there.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import scipy.linalg
import xarray as xr

from railvib.analysis import compiled_operands, eigen_memo, first_order, modal_check, modal_sum, real_eigen
from railvib.analysis.modal_check import MODAL_ZERO
from railvib.core import coupling
from railvib.core.system import LinearSystem, OutputSet
from railvib.errors import AnalysisError

_getrs = scipy.linalg.lapack.dgetrs  # resolved once

__all__ = ["MODAL_MAX_CONDITION", "MODAL_RTOL", "MODAL_ZERO", "ModalForm", "frequency_response", "frf_array", "modal_form"]

MODAL_MAX_CONDITION = 1e8
"""Largest condition number of the (column-normalised) eigenvector matrix the modal method accepts
(LAPACK's 1-norm estimate for the real matrix ``[Re v, Im v]``, see :func:`railvib.analysis.real_eigen.condition`)."""

MODAL_RTOL = 1e-8
"""Largest discrepancy, relative to the peak ``|H|``, between modal and direct at the check frequencies."""

_CHUNK_BYTES = 2 * 2**20  # memory per frequency block of the direct solves: larger blocks are fresh pages, a fault each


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
    a, b, c, d, e, (wr, wi, vr, cond, lu, piv), basis = first_order.form(system, outputs, cols)
    v = real_eigen.complex_vectors(wi, vr)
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

    A lumped system takes the compiled stage where it was built (:mod:`railvib.analysis.compiled_operands`):
    the same LAPACK calls and formulas, the same numbers to rounding.
    """
    found = compiled_operands.operands(system, outputs, cols)
    if found is not None:
        return found
    _, b, c, d, e, (wr, wi, vr, cond, lu, piv), basis = first_order.form(system, outputs, cols,
                                                                     _observed_part(system, outputs, cols))
    if lu is None:
        return basis, cond
    z = _getrs(lu, piv, b)[0]
    lv = c @ vr
    if wi.size % 2 == 0 and np.count_nonzero(wi[::2] > 0) == wi.size // 2:  # pairs only (LAPACK: the upper pole first)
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
            *modal_check.check_matrices(system, outputs, cols), *modal_sum.weights(lk, lc, zc, d, e))


def _observed_part(system: LinearSystem, outputs: OutputSet, cols: list[int]) -> np.ndarray | None:
    """The DOFs that carry the response (ascending indices), or ``None`` for all: the connected parts of
    the M, C, K coupling graph holding both a DOF the inputs ``cols`` act on and a DOF the outputs read.

    A part the inputs do not reach stays at rest, and a part no output reads adds nothing, so the response
    is the same on the smaller system (the vertical model's bogie pitch is its own part, read by no
    carbody or unit output). Systems with internal states, and those over
    :data:`~railvib.core.coupling.PART_MAX_DOFS` DOFs, keep every DOF.
    """
    # _operand_kernel.c's observed() computes the same: a change here is a change there
    n = system.n
    if system.n_internal or not 2 <= n <= coupling.PART_MAX_DOFS:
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
              method: str, remember: bool = True) -> tuple[np.ndarray, dict[str, object]]:
    """H as (p, m, nf) and the attributes saying how it was computed; ``remember=False`` computes the modal
    operands without keeping them (a design point asked once, :mod:`railvib.sweep.batch`)."""
    if method not in ("modal", "direct"):
        raise AnalysisError(f"method={method!r}: expected 'modal' or 'direct'")
    attrs: dict[str, object] = {"method_requested": method}
    h = None
    if method == "modal" and (system.hysteretic or outputs.sh is not None):
        attrs["fallback"] = "hysteretic damping (complex stiffness) has no real modal form; used direct solves"
    elif method == "modal":
        # the modes and the modal sum's operands are remembered by content: a system asked again
        # (other frequencies) costs only the sum and its check
        if remember:
            basis, condition, *ops = eigen_memo.memo("modal sum operands", _modal_key(system, outputs, cols),
                                                    lambda: _modal_operands(system, outputs, cols))
        else:
            basis, condition, *ops = _modal_operands(system, outputs, cols)
        scale, ops = ops[:8], ops[8:]
        attrs.update(modal_basis=basis, eigenvector_condition=condition)
        if not condition <= MODAL_MAX_CONDITION:
            attrs["fallback"] = (f"eigenvector condition number {condition:.3g} > {MODAL_MAX_CONDITION:.0e}; "
                                 "used direct solves")
        else:
            with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
                h_modal = modal_sum.evaluate(ops, omega)
                err, zero = modal_check.modal_discrepancy(omega, h_modal, scale)
            attrs["modal_check_discrepancy"] = err
            if err <= MODAL_RTOL:
                h = h_modal
                if zero is not None:  # rounding noise of modes that do not link the pair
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
