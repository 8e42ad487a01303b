"""System matrices of many design points: affine keys by interpolation, the others point by point.

Most vehicle keys enter M, C, K (and the input and output maps) affinely: masses, inertias, stiffnesses,
dampers. :func:`classify_keys` finds them by assembling the vehicle at its own value and at two values of
the sweep and checking that the three matrices lie on a line (and, for several keys together, that one
joint point lies on the plane they span). A design point's matrices are then ``base + Σ (v − v0) slope``
for all points at once. The other keys (positions, spacings, EI: the modal damping goes with √EI) are
assembled with the full model, once per distinct combination of their values, which becomes the base
of an affine model for the points that share it.
"""

from __future__ import annotations

import functools
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from railvib.errors import RailvibError
from railvib.models.build import design_speed_ms
from railvib.models.build import model as build_model
from railvib.models.geometry import wheelset_positions
from railvib.spec import get_value, with_values
from railvib.spec.vehicle import VehicleSpec

ARRAYS = ("m", "c", "k", "b0", "b1", "sd", "sv", "sa", "td", "tv", "ks", "fg", "srows", "wx")
_RTOL = 1e-10  # linearity check, relative to each array's largest entry


@dataclass(frozen=True)
class Needs:
    """What the metrics read from a design point: outputs, inputs and the units whose mounts they load."""

    outputs: tuple[str, ...]
    inputs: tuple[str, ...]
    static_units: tuple[str, ...]
    plane: str | None = None
    speed_kmh: float | None = None


@dataclass(frozen=True, eq=False)
class Structure:
    """The parts of a design point that do not depend on values: names and index layout."""

    dofs: tuple[str, ...]
    dof_body: tuple[str, ...]
    dof_motion: tuple[str, ...]
    bodies: tuple[str, ...]
    static_rows: dict  # unit -> (stage-1 rows, stage-2 rows) as index tuples into ``srows``
    n_internal: int = 0
    symmetric: bool = True  # K and C symmetric: the modal form by a real eigenproblem (else the state matrix)

    @property
    def signature(self) -> tuple:
        return self.dofs + tuple(sorted((u, r) for u, r in self.static_rows.items())) + (self.n_internal,
                                                                                         self.symmetric)


def _unit_groups(spec: VehicleSpec, unit: str) -> tuple[str, str | None]:
    eq = spec.unit(unit)
    return (f"{unit}.stage1", f"{unit}.mounts") if eq.frame is not None else (f"{unit}.mounts", None)


def bundle(spec: VehicleSpec, needs: Needs) -> tuple[Structure, dict[str, np.ndarray]]:
    """Everything the metrics need from one design point, as plain arrays (see :data:`ARRAYS`).

    The point is built as :func:`railvib.system` builds it (``needs.plane``, ``needs.speed_kmh``): any vehicle,
    3D included; a static row is an element's relative displacement on the constrained DOFs.
    """
    vm = build_model(spec, plane=needs.plane)
    system = vm.system(design_speed_ms(spec, needs.speed_kmh) if vm.speed_dependent else None)
    model = vm.model
    cols = [system.input_index(name) for name in needs.inputs]
    if needs.outputs:
        out = system.output_set(list(needs.outputs))
    else:  # metrics that read no output (modes, static deflection)
        from railvib.core.system import OutputSet

        zn, zm = np.zeros((0, system.n)), np.zeros((0, len(system.inputs)))
        out = OutputSet((), (), zn, zn, zn, zm, zm)
    rows, static_rows = [], {}
    for unit in needs.static_units:
        stages = []
        for group in _unit_groups(spec, unit):
            members = [el for el in model.elements if group is not None and el.group == group]
            stages.append(tuple(range(len(rows), len(rows) + len(members))))
            rows += [vm.rows(model.relative_map(el)[2])[0] for el in members]
        static_rows[unit] = tuple(stages)
    arrays = {
        "m": system.m, "c": system.c, "k": system.k, "b0": system.b0[:, cols], "b1": system.b1[:, cols],
        "sd": out.sd, "sv": out.sv, "sa": out.sa, "td": out.td[:, cols], "tv": out.tv[:, cols],
        "ks": vm.static_stiffness, "fg": vm.gravity_load,
        "srows": np.array(rows).reshape(len(rows), system.n),
        "wx": wheelset_positions(spec),  # the ride metric's wheelset delays
    }
    symmetric = bool(np.allclose(system.k, system.k.T, rtol=0, atol=1e-9 * np.abs(system.k).max())
                     and np.allclose(system.c, system.c.T, rtol=0, atol=1e-9 * max(np.abs(system.c).max(), 1e-300)))
    structure = Structure(system.dofs, system.dof_body, system.dof_motion, system.bodies, static_rows,
                          system.n_internal, symmetric and system.n_internal == 0)
    return structure, arrays


def _same_layout(a: tuple[Structure, dict], b: tuple[Structure, dict]) -> bool:
    return a[0].signature == b[0].signature and all(a[1][k].shape == b[1][k].shape for k in ARRAYS)


def _close(pred: dict, actual: dict) -> bool:
    for name in ARRAYS:
        scale = max(np.abs(actual[name]).max(initial=0.0), np.abs(pred[name]).max(initial=0.0), 1e-300)
        if not np.allclose(pred[name], actual[name], rtol=0.0, atol=_RTOL * scale):
            return False
    return True


@dataclass(frozen=True, eq=False)
class Coupling:
    """The coupling graph of a model: ``links`` (n, n) bool, ``loaded`` (n, inputs) bool; ``memo`` keeps what
    :func:`railvib.sweep.batch.StackedSystem.part` derived from it per set of inputs."""

    links: np.ndarray
    loaded: np.ndarray
    memo: dict = field(default_factory=dict, repr=False)


@dataclass(frozen=True, eq=False)
class AffineModel:
    """Design-point arrays as ``base + Σ_j (v_j − v0_j) slope_j`` over the affine keys."""

    structure: Structure
    base: dict
    v0: np.ndarray
    slopes: dict  # name -> (n_affine, ...) stacked slopes

    def at(self, values: np.ndarray) -> dict[str, np.ndarray]:
        """Stacked arrays (B, ...) at ``values`` (B, n_affine); an array no key changes is the base, broadcast
        (a read-only view)."""
        dv = np.asarray(values, float).reshape(len(values), -1) - self.v0
        out = {}
        for name in ARRAYS:
            base = self.base[name]
            moving = self._moving[name]
            if dv.shape[1] and moving.size:
                slopes = self.slopes[name][moving].reshape(moving.size, -1)
                out[name] = base[None] + (dv[:, moving] @ slopes).reshape((len(dv),) + base.shape)
            else:
                out[name] = np.broadcast_to(base, (len(dv),) + base.shape)
        return out

    @functools.cached_property
    def pattern(self) -> Coupling:
        """Where M, C or K link two DOFs and where B0 or B1 act, at any values (the base or a slope not
        zero); see :func:`railvib.sweep.batch.reached_dofs`."""
        def nonzero(name: str) -> np.ndarray:
            return (self.base[name] != 0) | np.any(self.slopes[name] != 0, axis=0)

        return Coupling(nonzero("m") | nonzero("c") | nonzero("k"), nonzero("b0") | nonzero("b1"))

    @functools.cached_property
    def _moving(self) -> dict[str, np.ndarray]:
        """Per array, the keys whose slope is not zero."""
        return {name: np.flatnonzero([np.any(s != 0) for s in self.slopes[name]]) for name in ARRAYS}


def _bundle_of(spec: VehicleSpec, changes: dict, needs: Needs, bundles: dict | None):
    """:func:`bundle` of ``spec`` with ``changes``, remembered in ``bundles`` (None: not remembered);
    an invalid vehicle raises (and is remembered as None)."""
    key = tuple(sorted(changes.items()))
    if bundles is not None and key in bundles:
        got = bundles[key]
        if got is None:
            raise RailvibError(f"the vehicle with {changes} is not valid")
        return got
    try:
        got = bundle(with_values(spec, changes) if changes else spec, needs)
    except RailvibError:
        if bundles is not None:
            bundles[key] = None
        raise
    if bundles is not None:
        bundles[key] = got
    return got


def affine_model(spec: VehicleSpec, keys: Sequence[str], probes: Sequence[float], needs: Needs,
                 bundles: dict | None = None) -> AffineModel:
    """The affine model around ``spec`` for ``keys``, slopes taken from one probe value per key (assemblies
    already made by :func:`classify_keys` are taken from ``bundles``)."""
    structure, base = _bundle_of(spec, {}, needs, bundles)
    v0 = np.array([float(_get(spec, k)) for k in keys])
    slopes = {name: [] for name in ARRAYS}
    for key, p, v in zip(keys, probes, v0):
        if p == v:
            for name in ARRAYS:
                slopes[name].append(np.zeros_like(base[name]))
            continue
        _, arr = _bundle_of(spec, {key: p}, needs, bundles)
        for name in ARRAYS:
            slopes[name].append((arr[name] - base[name]) / (p - v))
    stacked = {name: np.array(s).reshape((len(keys),) + base[name].shape) for name, s in slopes.items()}
    return AffineModel(structure, base, v0, stacked)


def _get(spec, key):
    return get_value(spec, key)


def _try_bundle(spec: VehicleSpec, changes: dict, needs: Needs, bundles: dict | None = None):
    try:
        return _bundle_of(spec, changes, needs, bundles)
    except RailvibError:
        return None


def classify_keys(spec: VehicleSpec, keys: Sequence[str], values: Sequence[np.ndarray],
                  needs: Needs, bundles: dict | None = None) -> tuple[list[bool], list[float]]:
    """Which keys enter the arrays affinely, and the probe value of each (for the slopes).

    A key is affine when the arrays at its own value ``v0`` and at two sweep values lie on a line
    (with one usable sweep value the two-point line is exact at every value the sweep takes). Keys
    are added to the affine set one at a time, each checked jointly with those already in it, so a
    product interaction (stiffness × dynamic ratio) sends the second key to the point-by-point path.
    """
    bundles = {} if bundles is None else bundles  # every assembly once (the joint checks reuse them)
    ref = _bundle_of(spec, {}, needs, bundles)
    flags, probes = [], []
    for key, vals in zip(keys, values):
        v0 = float(_get(spec, key))
        usable = []
        for p in sorted({float(v) for v in vals if float(v) != v0}, key=lambda x: -abs(x - v0)):
            got = _try_bundle(spec, {key: p}, needs, bundles)
            if got is not None:
                usable.append((p, got))
            if len(usable) == 2:
                break
        if not usable:
            flags.append(True)
            probes.append(v0)
            continue
        p1, b1 = usable[0]
        ok = _same_layout(ref, b1)
        if ok and len(usable) == 2:
            p2, b2 = usable[1]
            t = (p2 - v0) / (p1 - v0)
            ok = _same_layout(ref, b2) and _close(
                {n: ref[1][n] + t * (b1[1][n] - ref[1][n]) for n in ARRAYS}, b2[1])
        flags.append(ok)
        probes.append(p1)
    # joint check, one key at a time
    chosen: list[int] = []
    for j, ok in enumerate(flags):
        if not ok:
            continue
        trial = chosen + [j]
        if len(trial) > 1:
            changes = {keys[i]: probes[i] for i in trial}
            got = _try_bundle(spec, changes, needs, bundles)
            if got is not None and _same_layout(ref, got):
                model = affine_model(spec, [keys[i] for i in trial], [probes[i] for i in trial], needs, bundles)
                pred = model.at(np.array([[probes[i] for i in trial]]))
                if not _close({n: pred[n][0] for n in ARRAYS}, got[1]):
                    flags[j] = False
                    continue
        chosen.append(j)
    return flags, probes
