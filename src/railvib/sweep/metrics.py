"""Sweep metrics: what a study measures at each design point.

Every metric is a ``[[metric]]`` table with ``name`` (the result variable) and ``kind``:

``mode_frequency``
    ``mode`` (a label of :func:`railvib.analysis.modes.modal_analysis`, e.g. ``"carbody bending 1"``):
    its natural frequency |λ|/2π, Hz. ``follow = "continuity"`` (default): the labelled mode of the vehicle as
    given, followed from design point to neighbouring design point by the mass-weighted MAC
    (:mod:`railvib.sweep.follow`), so a mode that veers through another (a unit tuned through a bending mode)
    is followed smoothly along its branch; ``follow = "shape"``: the mode most like the vehicle's own, by MAC
    (NaN where every MAC < 0.5); ``follow = "label"``: the mode that carries the label at the point, as
    ``railvib modes`` names it (NaN where none does). The result's ``follows`` attribute says which; by
    continuity and shape the variables ``NAME_mode`` and ``NAME_mac`` give the followed mode's label and MAC.
``frf_peak``, ``frf_rms``
    ``input``, ``output``, ``band = [f_lo, f_hi]`` Hz, ``points`` (default 1000), ``spacing``
    (``"log"`` default, or ``"linear"``): largest |H| over the band, or its band r.m.s.
    ``sqrt(∫|H|² df / (f_hi − f_lo))`` (trapezoid rule); unit of the output per unit of the input.
``unbalance_response``
    ``unit``, ``U`` (kg m), ``frequency`` (Hz) or ``rpm`` (rotor speed), ``output``: steady amplitude
    ``U ω² |H(ω)|`` of the output under the unit's rotating unbalance.
``impact_peak``
    ``unit``, ``amplitude`` (N), ``duration`` (s), ``period`` (s), ``output``, ``time`` (length of the
    run, s; default two periods), ``dt`` (s; default duration/40): largest |y| under half-sine pulses.
``static_deflection``
    ``unit``, ``stage`` (``"total"`` default, ``1`` or ``2``): largest static compression of the unit's
    mounts under gravity (static stiffness), m; ``total`` adds the two stages of a two-stage unit.

``ride``
    ride indices of a position at a speed on a track spectrum (:mod:`railvib.sweep.ride_metric`).

Extension point: a new kind is a :class:`Metric` subclass registered with :func:`register_metric`.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Mapping
from dataclasses import dataclass, fields
from typing import Any, ClassVar

import numpy as np

from railvib.errors import ModelError, SpecError, nearest

METRICS: dict[str, type[Metric]] = {}


def register_metric(cls: type[Metric]) -> type[Metric]:
    """Make a :class:`Metric` subclass available as ``kind = cls.kind`` in study files."""
    METRICS[cls.kind] = cls
    return cls


@dataclass(frozen=True)
class Metric:
    """Base of the metric kinds: a frozen description plus a vectorised ``evaluate``."""

    name: str
    kind: ClassVar[str] = ""
    #: True when the metric reads the mode table of every DOF (responses are then taken from the same modes)
    full_modes: ClassVar[bool] = False

    # what the design point must provide
    def outputs(self) -> tuple[str, ...]:
        return ()

    def inputs(self) -> tuple[str, ...]:
        return ()

    def static_units(self) -> tuple[str, ...]:
        return ()

    def check(self, spec, system, modes) -> None:
        """Raise a one-line error when the metric cannot be evaluated on this vehicle."""

    def units(self, system) -> str:
        return ""

    def reference(self, modes) -> np.ndarray | None:
        """What the metric follows from the vehicle as given (a mode shape), or None."""
        return None

    def attrs(self) -> dict:
        """Attributes of the metric's variable in the result (how it was evaluated)."""
        return {}

    def evaluate(self, stack, ctx) -> tuple[np.ndarray, list[str] | None]:  # pragma: no cover - abstract
        """Values (B,) at the points of ``stack``; ``ctx.out(name)``/``ctx.inp(name)`` give indices."""
        raise NotImplementedError


def _number(table: Mapping, key: str, where: str, positive: bool = True, default: Any = None) -> float:
    v = table.get(key, default)
    if v is None:
        raise SpecError(f"{where}.{key}: required key is missing")
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) or (positive and v <= 0):
        raise SpecError(f"{where}.{key}={v!r}: expected a finite number{' > 0' if positive else ''}")
    return float(v)


def _text(table: Mapping, key: str, where: str) -> str:
    v = table.get(key)
    if not isinstance(v, str) or not v:
        raise SpecError(f"{where}.{key}={v!r}: expected a name (string)")
    return v


@functools.lru_cache(maxsize=64)
def _grid(band: tuple[float, float], points: int, spacing: str) -> np.ndarray:
    """A metric's frequency grid (Hz), made once per process (read-only)."""
    lo, hi = band
    f = np.geomspace(lo, hi, points) if spacing == "log" else np.linspace(lo, hi, points)
    f.flags.writeable = False
    return f


FOLLOW = ("continuity", "label", "shape")
MAC_MIN = 0.5
"""A design point whose modes all have a MAC below this against the nominal shape has no such mode (NaN)."""


@register_metric
@dataclass(frozen=True)
class ModeFrequency(Metric):
    kind: ClassVar[str] = "mode_frequency"
    full_modes: ClassVar[bool] = True
    mode: str = ""
    follow: str = "continuity"

    @classmethod
    def parse(cls, name, t, where):
        follow = t.get("follow", "continuity")
        if follow not in FOLLOW:
            raise SpecError(f"{where}.follow={follow!r}: expected 'continuity' (the mode most like the one followed "
                            "at the neighbouring design point, from the vehicle as given), 'shape' (the mode most like "
                            "the vehicle's own, by MAC) or 'label' (the mode that carries the label, as railvib modes "
                            "names it)")
        return cls(name, _text(t, "mode", where), follow)

    def reference(self, modes):
        return modes.shapes[modes.find(self.mode)] if self.follow in ("shape", "continuity") else None

    def attrs(self):
        if self.follow == "continuity":
            return {"follows": f"the vehicle's own {self.mode!r}, from design point to neighbouring design point "
                               f"(largest MAC against the mode followed at the neighbour; NaN where every MAC < "
                               f"{MAC_MIN:g}); the followed mode's label and MAC are {self.name}_mode, {self.name}_mac"}
        if self.follow == "shape":
            return {"follows": f"the mode most like the vehicle's own {self.mode!r} (largest MAC of the mode "
                               f"shapes; NaN where every MAC < {MAC_MIN:g}); the followed mode's label and MAC are "
                               f"{self.name}_mode, {self.name}_mac"}
        return {"follows": f"the label {self.mode!r}"}

    def _target(self, system) -> tuple[int, int, int]:
        label, count = self.mode, 1
        if label.endswith(")") and " (" in label:
            head, _, num = label.rpartition(" (")
            if num[:-1].isdigit():
                label, count = head, int(num[:-1])
        from railvib.analysis.modes import canonical_label

        bodies = list(system.bodies) or sorted(set(system.dof_body))
        for d, (b, motion) in enumerate(zip(system.dof_body, system.dof_motion)):
            if canonical_label(f"{b} {motion}") == canonical_label(label):
                return bodies.index(b), d, count
        raise ModelError(f"metric {self.name!r}: mode {self.mode!r} not found")

    def check(self, spec, system, modes):
        modes.find(self.mode)  # ModelError naming the nearest label

    def units(self, system):
        return "Hz"

    def evaluate(self, stack, ctx):
        ref = ctx.reference(self.name)
        if ref is not None and getattr(ctx, "deferred", False):  # filled in after the chunks (sweep.follow)
            return np.full(stack.size, np.nan), None
        if ref is not None:  # one design point at a time (evaluate_values): the nominal shape
            freq, mac = stack.follow_mode(ref)
            found = mac >= MAC_MIN
            vals = np.where(found, freq, np.nan)
            reasons = None if found.all() else [
                "" if ok else f"{self.name}: no mode like {self.mode!r} (largest MAC {m:.2f})"
                for ok, m in zip(found, mac)]
            return vals, reasons
        body, dof, count = self._target(stack.structure)
        freq, bidx, didx = stack.mode_table()
        match = (bidx == body) & (didx == dof) & np.isfinite(freq)
        nth = np.cumsum(match, axis=1)
        hit = match & (nth == count)
        found = hit.any(axis=1)
        vals = np.where(found, np.where(hit, freq, 0.0).sum(axis=1), np.nan)
        reasons = None if found.all() else [
            "" if ok else f"{self.name}: no mode labelled {self.mode!r} at this point" for ok in found]
        return vals, reasons


@dataclass(frozen=True)
class _Frf(Metric):
    input: str = ""
    output: str = ""
    band: tuple[float, float] = (0.5, 100.0)
    points: int = 1000
    spacing: str = "log"

    @classmethod
    def parse(cls, name, t, where):
        band = t.get("band")
        if (not isinstance(band, list) or len(band) != 2 or not all(
                isinstance(b, (int, float)) and not isinstance(b, bool) for b in band) or not 0 < band[0] < band[1]):
            raise SpecError(f"{where}.band={band!r}: expected [f_lo, f_hi] in Hz with 0 < f_lo < f_hi")
        pts = t.get("points", 1000)
        if isinstance(pts, bool) or not isinstance(pts, int) or pts < 2:
            raise SpecError(f"{where}.points={pts!r}: expected an integer >= 2")
        spacing = t.get("spacing", "log")
        if spacing not in ("log", "linear"):
            raise SpecError(f"{where}.spacing={spacing!r}: expected 'log' or 'linear'")
        return cls(name, _text(t, "input", where), _text(t, "output", where),
                   (float(band[0]), float(band[1])), pts, spacing)

    @property
    def freq(self) -> np.ndarray:
        return _grid(self.band, self.points, self.spacing)

    def outputs(self):
        return (self.output,)

    def inputs(self):
        return (self.input,)

    def check(self, spec, system, modes):
        system.input_index(self.input)
        system.output(self.output)

    def units(self, system):
        unit_in = system.inputs[system.input_index(self.input)].unit
        return f"{system.output(self.output).unit}/{unit_in}"

    def evaluate(self, stack, ctx):
        vals, fallbacks = stack.frf_reduce(ctx.out(self.output), ctx.inp(self.input), 2 * np.pi * self.freq,
                                           self.reduce)
        ctx.note_fallbacks(fallbacks)
        return vals, None


@register_metric
@dataclass(frozen=True)
class FrfPeak(_Frf):
    kind: ClassVar[str] = "frf_peak"

    def reduce(self, h):
        return np.abs(h).max(axis=1)

    def evaluate(self, stack, ctx):
        # the grid's maximum, the modal sum taken only where a bound says the peak can be
        vals, fallbacks = stack.frf_peak(ctx.out(self.output), ctx.inp(self.input), 2 * np.pi * self.freq)
        ctx.note_fallbacks(fallbacks)
        return vals, None


@register_metric
@dataclass(frozen=True)
class FrfRms(_Frf):
    kind: ClassVar[str] = "frf_rms"

    def reduce(self, h):
        f = self.freq
        return np.sqrt(np.trapezoid(np.abs(h) ** 2, f, axis=1) / (f[-1] - f[0]))


class _UnitForceResponse(Metric):
    """A response ``output`` to a force on ``unit`` (the fields are the subclass's)."""

    def outputs(self):
        return (self.output,)

    def inputs(self):
        return (f"force:{self.unit}",)

    def check(self, spec, system, modes):
        spec.unit(self.unit)
        system.output(self.output)

    def units(self, system):
        return system.output(self.output).unit


@register_metric
@dataclass(frozen=True)
class UnbalanceResponse(_UnitForceResponse):
    kind: ClassVar[str] = "unbalance_response"
    unit: str = ""
    U: float = 0.0
    frequency: float = 0.0
    output: str = ""

    @classmethod
    def parse(cls, name, t, where):
        if ("frequency" in t) == ("rpm" in t):
            raise SpecError(f"{where}: give one of frequency (Hz) or rpm (rotor speed)")
        f = _number(t, "frequency", where) if "frequency" in t else _number(t, "rpm", where) / 60.0
        return cls(name, _text(t, "unit", where), _number(t, "U", where), f, _text(t, "output", where))

    def evaluate(self, stack, ctx):
        w = 2 * np.pi * self.frequency
        h = stack.frf_direct(ctx.out(self.output), ctx.inp(f"force:{self.unit}"), np.array([w]))[:, 0]
        return self.U * w * w * np.abs(h), None


@register_metric
@dataclass(frozen=True)
class ImpactPeak(_UnitForceResponse):
    kind: ClassVar[str] = "impact_peak"
    unit: str = ""
    amplitude: float = 0.0
    duration: float = 0.0
    period: float = 0.0
    output: str = ""
    time: float = 0.0
    dt: float = 0.0

    @classmethod
    def parse(cls, name, t, where):
        dur, per = _number(t, "duration", where), _number(t, "period", where)
        if dur > per:
            raise SpecError(f"{where}.duration={dur:g} s: must not exceed period={per:g} s")
        run = _number(t, "time", where, default=2 * per)
        dt = _number(t, "dt", where, default=dur / 40)
        if run / dt > 2e6:
            raise SpecError(f"{where}.dt={dt:g} s: {run / dt:.0f} steps for time={run:g} s; expected at most 2e6")
        return cls(name, _text(t, "unit", where), _number(t, "amplitude", where), dur, per,
                   _text(t, "output", where), run, dt)

    def signal(self):
        from railvib.excitation import HalfSinePulses

        t = np.arange(0.0, self.time + 0.5 * self.dt, self.dt)
        ex = HalfSinePulses(f"force:{self.unit}", self.amplitude, self.duration, self.period)
        return t, ex.values(t), ex.derivative(t)

    def evaluate(self, stack, ctx):
        _t, w, wd = self.signal()
        return stack.pulse_peak(ctx.out(self.output), ctx.inp(f"force:{self.unit}"), w, wd, self.dt), None


@register_metric
@dataclass(frozen=True)
class StaticDeflection(Metric):
    kind: ClassVar[str] = "static_deflection"
    unit: str = ""
    stage: str = "total"

    @classmethod
    def parse(cls, name, t, where):
        stage = str(t.get("stage", "total"))
        if stage not in ("total", "1", "2"):
            raise SpecError(f"{where}.stage={t.get('stage')!r}: expected 'total', 1 or 2")
        return cls(name, _text(t, "unit", where), stage)

    def static_units(self):
        return (self.unit,)

    def check(self, spec, system, modes):
        eq = spec.unit(self.unit)
        if self.stage == "2" and eq.frame is None:
            raise SpecError(f"metric {self.name!r}: stage=2 but unit {self.unit!r} is single-stage; expected 1 or 'total'")

    def units(self, system):
        return "m"

    def evaluate(self, stack, ctx):
        comp = stack.static_compression()
        stages = stack.structure.static_rows[self.unit]
        per = [comp[:, list(rows)].max(axis=1) if rows else np.zeros(stack.size) for rows in stages]
        if self.stage == "1":
            return per[0], None
        if self.stage == "2":
            return per[1], None
        return per[0] + per[1], None


def parse_metric(table: Any, index: int) -> Metric:
    """One ``[[metric]]`` table."""
    where = f"metric[{index}]"
    if not isinstance(table, Mapping):
        raise SpecError(f"{where}: expected a table")
    kind = table.get("kind")
    if kind not in METRICS:
        raise SpecError(f"{where}.kind={kind!r}: unknown; {nearest(str(kind), METRICS)}")
    cls = METRICS[kind]
    name = _text(table, "name", where)
    allowed = {"name", "kind"} | {f.name for f in fields(cls)} | ({"rpm"} if kind == "unbalance_response" else set())
    for k in table:
        if k not in allowed:
            raise SpecError(f"{where}.{k}: unknown key for kind {kind!r}; {nearest(k, sorted(allowed))}")
    return cls.parse(name, table, where)
