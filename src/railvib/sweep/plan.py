"""Evaluating a study: the plan made once, and the evaluation of one chunk of design points.

:func:`make_plan` checks the metrics against the base vehicle (an unknown mode, input or output is a
one-line error before anything runs), finds which varied keys enter the matrices affinely
(:func:`railvib.sweep.assembly.classify_keys`) and checks every value of those keys once. A chunk
(:func:`evaluate_chunk`, a pure function of the plan and a flat index range, so it can run on any
worker) groups its points by the values of the other keys, assembles the full model once per group,
and evaluates the group's points as stacked systems in batches of ``study.batch_size``.

A point whose values make the vehicle invalid is marked invalid with the validation message and its
metrics are NaN; a batch that fails numerically is redone point by point so only the bad points are
lost. Results per point never depend on how points are grouped into chunks or batches.
"""

from __future__ import annotations

import hashlib
import threading
from collections import OrderedDict
from dataclasses import dataclass, field

import numpy as np

from railvib.errors import RailvibError
from railvib.spec import with_values
from railvib.sweep.assembly import AffineModel, Needs, affine_model, classify_keys
from railvib.sweep.batch import StackedSystem
from railvib.sweep.study import Study

_CACHE_GROUPS = 32  # affine models kept per process (one per combination of non-affine values)
_models: OrderedDict = OrderedDict()
_models_lock = threading.Lock()  # chunks of one sweep run on several threads


@dataclass(frozen=True, eq=False)
class Plan:
    """A study ready to evaluate: what the metrics need, which keys are affine, which values are bad.

    Attributes
    ----------
    study
        The study.
    needs
        Outputs, inputs and units the metrics read.
    affine
        Per key: True when it enters M, C, K, B, S and the gravity load affinely.
    probes
        Per key: the value whose assembly gave its slope.
    bad_values
        Per key: ``{value: reason}`` for the values of an affine key that make the vehicle invalid.
    units
        Per metric name: the unit of its values.
    digest
        Identifies the study (its source text), for caches and store checks.
    references
        Per ``mode_frequency`` metric that follows a mode by its shape: that mode's shape (over the DOFs) on
        the vehicle as given.
    """

    study: Study
    needs: Needs
    affine: tuple[bool, ...]
    probes: tuple[float, ...]
    bad_values: tuple[dict, ...]
    units: dict
    digest: str
    references: dict = field(default_factory=dict)  # metric name -> the nominal mode shape it follows
    model: AffineModel | None = None  # when every key is affine: the one model (travels to Dask workers)


def study_digest(study: Study) -> str:
    return hashlib.sha256(study.source.encode()).hexdigest()[:16]


_PLANS: OrderedDict = OrderedDict()  # (study, vehicle, plane, speed) -> Plan: a study run again plans once
_PLANS_MAX = 8


def make_plan(study: Study) -> Plan:
    """Check the metrics on the base vehicle and classify the keys (see module notes).

    A plan is remembered per process by the study's text, the vehicle's value, the plane and the speed: a
    study run again (an optimiser's rounds, the explorer, a benchmark) skips the checks and assemblies.
    """
    import dataclasses

    vehicle = hashlib.sha256(repr(study.vehicle).encode()).hexdigest()
    key = (study_digest(study), vehicle, study.plane, study.speed_kmh)
    with _models_lock:
        known = _PLANS.get(key)
        if known is not None:
            _PLANS.move_to_end(key)
    if known is not None:
        return known if known.study is study else dataclasses.replace(known, study=study)
    plan = _new_plan(study, vehicle)
    with _models_lock:
        _PLANS[key] = plan
        while len(_PLANS) > _PLANS_MAX:
            _PLANS.popitem(last=False)
    return plan


def _new_plan(study: Study, vehicle: str) -> Plan:
    """The plan of ``study`` (``vehicle``: the digest of its vehicle, for the value checks)."""
    from railvib.analysis.modes import modal_analysis
    from railvib.models.build import system as build_system

    spec = study.vehicle
    system = build_system(spec, speed_kmh=study.speed_kmh, plane=study.plane)
    modes = modal_analysis(system)
    for metric in study.metrics:
        metric.check(spec, system, modes)  # one-line error naming the unknown mode, input or output
    needs = Needs(
        outputs=tuple(dict.fromkeys(o for m in study.metrics for o in m.outputs())),
        inputs=tuple(dict.fromkeys(i for m in study.metrics for i in m.inputs())),
        static_units=tuple(dict.fromkeys(u for m in study.metrics for u in m.static_units())),
        plane=study.plane, speed_kmh=study.speed_kmh,
    )
    bundles: dict = {}
    affine, probes = classify_keys(spec, study.keys, study.values, needs, bundles)
    bad: list[dict] = []
    for key, vals, is_affine in zip(study.keys, study.values, affine):
        reasons = {}
        if is_affine:  # field checks of an affine key (a mass, a stiffness) do not involve other keys
            for v in np.unique(vals):
                why = _value_check(spec, vehicle, key, float(v))
                if why:
                    reasons[float(v)] = why
        bad.append(reasons)
    units = {m.name: m.units(system) for m in study.metrics}
    references = {m.name: r for m in study.metrics if (r := m.reference(modes)) is not None}
    references.update({f"{name}:mass": np.diag(system.m).copy() for name in list(references)})  # MAC weights
    model = None
    if all(affine):  # the one affine model, from the assemblies the classification made
        model = affine_model(spec, list(study.keys), [float(p) for p in probes], needs, bundles)
    return Plan(study, needs, tuple(affine), tuple(float(p) for p in probes), tuple(bad), units,
                study_digest(study), references, model)


_CHECKED: OrderedDict = OrderedDict()  # (vehicle digest, key, value) -> "" or the validation message
_CHECKED_MAX = 200_000


def _value_check(spec, vehicle: str, key: str, value: float) -> str:
    """The validation message of ``key = value`` on ``spec`` ("" when valid), remembered per process: a
    vehicle is validated whole (a few ms), and a study's values are checked on every plan."""
    k = (vehicle, key, value)
    if k not in _CHECKED:
        try:
            with_values(spec, {key: value})
            _CHECKED[k] = ""
        except RailvibError as exc:
            _CHECKED[k] = exc.message
        while len(_CHECKED) > _CHECKED_MAX:
            _CHECKED.popitem(last=False)
    return _CHECKED[k]


class _Context:
    """Index lookups for the metrics, and the count of points recomputed by direct solves."""

    def __init__(self, needs: Needs, references: dict | None = None):
        self._out = {n: j for j, n in enumerate(needs.outputs)}
        self._inp = {n: j for j, n in enumerate(needs.inputs)}
        self._ref = references or {}
        self.fallbacks = 0
        self.deferred = False  # True in chunks: metrics that follow a shape are filled in afterwards

    def reference(self, name: str) -> np.ndarray | None:
        """The nominal shape the metric ``name`` follows (None: it follows its label)."""
        return self._ref.get(name)

    def out(self, name: str) -> int:
        return self._out[name]

    def inp(self, name: str) -> int:
        return self._inp[name]

    def note_fallbacks(self, count: int) -> None:
        self.fallbacks += int(count)


def _group_model(plan: Plan, fixed: dict) -> AffineModel:
    """The affine model of the group of points that share the values ``fixed`` of the non-affine keys."""
    if not fixed and plan.model is not None:
        return plan.model
    key = _model_key(plan, fixed)
    with _models_lock:  # built once, by the first thread that needs it
        if key in _models:
            _models.move_to_end(key)
            return _models[key]
        spec = with_values(plan.study.vehicle, fixed) if fixed else plan.study.vehicle
        keys = [k for k, a in zip(plan.study.keys, plan.affine) if a]
        probes = [p for p, a in zip(plan.probes, plan.affine) if a]
        return _remember(key, affine_model(spec, keys, probes, plan.needs))


def _model_key(plan: Plan, fixed: dict) -> tuple:
    # the plane and speed are part of the key: a study built in code may not name them in its source
    return (plan.digest, plan.study.plane, plan.study.speed_kmh, tuple(sorted(fixed.items())))


def _remember(key: tuple, model: AffineModel) -> AffineModel:
    _models[key] = model
    _models.move_to_end(key)
    while len(_models) > _CACHE_GROUPS:
        _models.popitem(last=False)
    return model


def _evaluate_batch(plan: Plan, model: AffineModel, values: np.ndarray, ctx: _Context):
    """Metric values (metrics, B) and per-point notes for the affine values ``values`` (B, n_affine)."""
    # responses on the DOFs their inputs reach, unless a metric reads the mode table (every DOF) anyway
    whole = any(m.full_modes for m in plan.study.metrics)
    stack = StackedSystem(model.structure, model.at(values), None if whole else model.pattern)
    out = np.empty((len(plan.study.metrics), len(values)))
    notes = [[] for _ in range(len(values))]
    with np.errstate(all="ignore"):
        for j, metric in enumerate(plan.study.metrics):
            try:
                vals, reasons = metric.evaluate(stack, ctx)
            except RailvibError as exc:  # the metric does not exist at these points (a mode gone)
                vals, reasons = np.nan, [exc.message] * len(values)
            out[j] = vals
            for p, r in enumerate(reasons or ()):
                if r:
                    notes[p].append(r)
    return out, notes


def evaluate_chunk(plan: Plan, start: int, stop: int) -> dict:
    """Evaluate the design points ``start:stop`` (flat C order) of the plan's study.

    A ``mode_frequency`` metric that follows a shape (``continuity``, ``shape``) is NaN here: it needs every
    point, and :func:`railvib.sweep.follow.apply_following` fills it in after the chunks.

    Returns
    -------
    dict
        ``start``, ``stop``, ``values`` (metrics, count), ``valid`` (count,) bool, ``reason`` (count,)
        strings (empty where nothing happened) and ``fallbacks`` (points recomputed by direct solves).
    """
    study = plan.study
    pts = study.points(start, stop)
    count = len(pts)
    values = np.full((len(study.metrics), count), np.nan)
    valid = np.ones(count, bool)
    reason = [""] * count
    ctx = _Context(plan.needs, plan.references)
    ctx.deferred = True
    aff = np.array(plan.affine, bool)
    for col in np.flatnonzero(aff):  # values of affine keys that make the vehicle invalid
        for v, why in plan.bad_values[col].items():
            for p in np.flatnonzero(pts[:, col] == v):
                valid[p], reason[p] = False, reason[p] or why
    other = pts[:, ~aff]
    groups, inverse = np.unique(other, axis=0, return_inverse=True) if other.shape[1] else (np.zeros((1, 0)), np.zeros(count, int))
    inverse = np.asarray(inverse).reshape(-1)
    other_keys = [k for k, a in zip(study.keys, plan.affine) if not a]
    for g, row in enumerate(groups):
        members = np.flatnonzero((inverse == g) & valid)
        if not members.size:
            continue
        fixed = {k: float(v) for k, v in zip(other_keys, row)}
        try:
            model = _group_model(plan, fixed)
        except RailvibError as exc:
            for p in members:
                valid[p], reason[p] = False, exc.message
            continue
        for b0 in range(0, members.size, study.batch_size):
            idx = members[b0:b0 + study.batch_size]
            _fill(plan, model, pts[idx][:, aff], idx, values, reason, valid, ctx)
    return {"start": start, "stop": start + count, "values": values, "valid": valid,
            "reason": np.array(reason, dtype=str), "fallbacks": ctx.fallbacks}


def _fill(plan, model, aff_values, idx, values, reason, valid, ctx) -> None:
    try:
        out, notes = _evaluate_batch(plan, model, aff_values, ctx)
    except (np.linalg.LinAlgError, ValueError):
        if len(idx) == 1:
            valid[idx[0]], reason[idx[0]] = False, "the system could not be analysed (singular or not positive definite)"
            return
        for j in range(len(idx)):  # isolate the points that fail
            _fill(plan, model, aff_values[j:j + 1], idx[j:j + 1], values, reason, valid, ctx)
        return
    values[:, idx] = out
    for p, note in zip(idx, notes):
        if note:
            reason[p] = "; ".join(note)


def evaluate_values(plan: Plan, values: np.ndarray) -> tuple[np.ndarray, list[str]]:
    """Metric values (metrics, B) at arbitrary values (B, keys) of a plan whose keys are all affine.

    For optimisers that ask for points one at a time or in small sets (the design advisor): no chunks,
    no store, one affine model. A point that cannot be analysed gets NaN and a reason.
    """
    from railvib.errors import AnalysisError

    if not all(plan.affine):
        bad = [k for k, a in zip(plan.study.keys, plan.affine) if not a]
        raise AnalysisError(f"evaluate_values: keys {bad} do not enter the model affinely; use run_sweep")
    vals = np.atleast_2d(np.asarray(values, float))
    model = _group_model(plan, {})
    out = np.full((len(plan.study.metrics), len(vals)), np.nan)
    reason = [""] * len(vals)
    valid = np.ones(len(vals), bool)
    ctx = _Context(plan.needs, plan.references)
    idx = np.arange(len(vals))
    for b0 in range(0, len(vals), plan.study.batch_size):
        sl = idx[b0:b0 + plan.study.batch_size]
        _fill(plan, model, vals[sl], sl, out, reason, valid, ctx)
    return out, reason
