"""The advisor's two band r.m.s. of one output, under two inputs, from one modal form per design point.

:class:`railvib.sweep.metrics.FrfRms` takes each input's response on the DOFs that input reaches, so the
advisor's two objectives (a unit's own force, which leaves the bogies' pitch at rest, and the leading
wheelset, which moves every DOF) would diagonalise two first-order forms per point. :class:`PairedRms`
asks :meth:`railvib.sweep.batch.StackedSystem.frf_combine` for both inputs at once: one modal form on the
DOFs either input reaches, the same modal sums and direct checks per input. The first of the pair computes
both values and leaves the partner's beside the stack; the partner takes it from there (or computes its
own where the first did not run on that stack). The values agree with two ``FrfRms`` to round-off: a
DOF the input does not reach contributes residues of rounding size.
"""

from __future__ import annotations

import weakref
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from railvib.sweep.metrics import FrfRms

_SHARED: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()  # stack -> {(metric name): values}


@dataclass(frozen=True)
class PairedRms(FrfRms):
    """``frf_rms`` of ``output`` to ``input``; with ``partner`` (the other metric of the pair, on
    ``partner_input``), both in one :meth:`frf_combine` call (see the module notes)."""

    kind: ClassVar[str] = "paired_frf_rms"
    partner: str = ""
    partner_input: str = ""

    def inputs(self):
        return (self.input, self.partner_input) if self.partner_input else (self.input,)

    def _rms(self, h: np.ndarray) -> np.ndarray:
        return FrfRms.reduce(self, h)

    def evaluate(self, stack, ctx):
        kept = _SHARED.get(stack, {})
        if self.name in kept:
            return kept.pop(self.name), None
        omega = 2 * np.pi * self.freq
        if not self.partner_input:
            vals, fallbacks = stack.frf_reduce(ctx.out(self.output), ctx.inp(self.input), omega, self._rms)
            ctx.note_fallbacks(fallbacks)
            return vals, None
        other = np.empty(stack.size)

        def both(hs, rows):
            other[rows] = self._rms(hs[1])
            return self._rms(hs[0])

        vals, fallbacks = stack.frf_combine(ctx.out(self.output), (ctx.inp(self.input), ctx.inp(self.partner_input)),
                                            omega, both)
        ctx.note_fallbacks(fallbacks)
        _SHARED.setdefault(stack, {})[self.partner] = other
        return vals, None


def paired(first: str, second: str, input_a: str, input_b: str, output: str, band: tuple[float, float],
           points: int) -> tuple[PairedRms, PairedRms]:
    """The two metrics ``first`` (``input_a``) and ``second`` (``input_b``) of one output, evaluated together."""
    return (PairedRms(first, input_a, output, band, points, partner=second, partner_input=input_b),
            PairedRms(second, input_b, output, band, points))
