"""A stack of a few design points evaluated point by point, by the single-point modal FRF.

:meth:`railvib.sweep.batch.StackedSystem.frf_combine` stacks its points' eigenproblems and works every
analysis over the batch axis: a few fixed calls per stack, which pay over hundreds of points. The
design advisor's Nelder–Mead steps ask for one to four points at a time, and for so few the
single-point FRF (:func:`railvib.analysis.frequency_response.frf_array`'s method: the balanced state
space, its compiled operand stage, its check against direct solves and its fall-back) is cheaper: on
emu-trailer 0.7 ms a point against 1.6 ms a point in stacks of four. The two methods agree to about
1e-11 of the peak.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from railvib.sweep.batch import StackedSystem

__all__ = ["PER_POINT_MAX", "applies", "frf_combine"]

PER_POINT_MAX = 8
"""Stacks of up to this many points (symmetric K and C, no internal states, no hysteretic terms) are
evaluated point by point where railvib's compiled operand stage was built
(:mod:`railvib.analysis.compiled_operands`); without it the stacked path is the cheaper."""


def applies(stack: StackedSystem) -> bool:
    """Whether :func:`frf_combine` is the cheaper way for ``stack`` (see :data:`PER_POINT_MAX`)."""
    from railvib.analysis import compiled_operands

    st = stack.structure
    return (compiled_operands.kernel is not None and stack.size <= PER_POINT_MAX and not st.n_internal
            and getattr(st, "symmetric", True) and "kh" not in stack.a)


def frf_combine(stack: StackedSystem, o: int, inputs: tuple[int, ...], omega: np.ndarray,
                reduce: Callable[[list[np.ndarray], slice], np.ndarray]) -> tuple[np.ndarray, int]:
    """:meth:`~railvib.sweep.batch.StackedSystem.frf_combine` (the same arguments and result) by the
    single-point FRF at each point, the modal operands not remembered: each point is asked once. A point
    that falls back to direct solves counts once per input, as in the stacked path."""
    from railvib.analysis import frequency_response as fr
    from railvib.core.system import Input, LinearSystem, OutputSet

    a, st, cols = stack.a, stack.structure, list(inputs)
    ins = tuple(Input(f"input{j}", "force") for j in range(a["b0"].shape[-1]))  # named for the form only
    hs = [np.empty((stack.size, omega.size), complex) for _ in cols]
    fallbacks = 0
    row = slice(o, o + 1)
    for b in range(stack.size):
        system = LinearSystem(st.dofs, st.dof_body, st.dof_motion, a["m"][b], a["c"][b], a["k"][b], ins,
                              a["b0"][b], a["b1"][b])
        out = OutputSet(("output",), ("displacement",), a["sd"][b, row], a["sv"][b, row], a["sa"][b, row],
                        a["td"][b, row], a["tv"][b, row])
        h, attrs = fr._response(system, out, cols, omega, "modal", remember=False)
        fallbacks += len(cols) * (attrs["method"] != "modal")
        for q, hq in enumerate(hs):
            hq[b] = h[0, q]
    return reduce(hs, slice(0, stack.size)), fallbacks
