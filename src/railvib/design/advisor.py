"""The suspension design advisor: mount stiffness and damping of one unit, per stage.

1. Start from the rules of :mod:`railvib.design.absorber`: Den Hartog's tuning with the effective mass of
   the first bending mode at the unit's (or its frame's) mounts, and the paper's suspension frequency a
   little above the first bending frequency (both from the carbody's modes without the unit).
2. Search numerically: a grid over the stage stiffnesses (and damping ratios for a single stage),
   evaluated as one vectorised sweep (:func:`railvib.sweep.plan.evaluate_values`), then Nelder–Mead
   from the best feasible grid point, each step's candidate points in one stacked evaluation
   (:mod:`railvib.design.search`: scipy's path, so scipy's optimum). A design is feasible when the unit's static deflection (static
   stiffness, all stages) is within the limit and every rigid-base suspension frequency of the unit is
   at least ``avoid_margin`` (relative) away from each excitation frequency to avoid.
3. Objectives, each relative to the vehicle as given (1 = no change):

   - ``carbody``: the mean of two band r.m.s. (0.5–100 Hz) of the carbody acceleration at the unit's
     position: per newton of force on the unit (its own excitation, which soft mounts isolate) and per
     metre of leading-wheelset motion (the track, which a tuned unit absorbs);
   - ``unit``: the same two r.m.s. of the unit's own acceleration;
   - ``ride``: the Wb-weighted r.m.s. acceleration of the carbody at the unit's position at the
     vehicle's design speed on the ``german-low`` spectrum (:mod:`railvib.ride`).

The recommendation is the best feasible design evaluated (starting points included), so it satisfies
the constraints by construction. Bounds and limits:

- damping: a rubber mount (the only mount the vehicle file declares; it has no separate damper key) gives
  at most ζ = η/2 at the suspension frequency, η its ``loss_factor``; where the file gives none, ζ is
  bounded by :data:`RUBBER_ZETA_MAX` (0.15, a natural rubber's η ≈ 0.3). The lower bound is 0.01.
- clearance: every suspension frequency the recommendation states (each stage's, and the coupled
  rigid-base modes of a two-stage unit) at least ``avoid_margin`` from each avoided frequency; a two-stage
  unit's second (upper) suspension mode also ``avoid_margin`` clear of every bending mode;
- stiffness: suspension frequencies from 1 Hz to 5 × the first bending frequency;
- the reasons carry a line for every result on a search bound or a limit.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from railvib.design.absorber import AbsorberStart, effective_mass_ratio, mount_values, stage_frequency, starts
from railvib.design.defaults import DEFAULT_AVOID_MARGIN, DEFAULT_MAX_STATIC_DEFLECTION, OBJECTIVES
from railvib.design.recommendation import Recommendation, StageDesign
from railvib.errors import AnalysisError, SpecError
from railvib.spec.vehicle import VehicleSpec

if TYPE_CHECKING:
    import xarray as xr

BAND_HZ = (0.5, 100.0)
FRF_POINTS = 300
RIDE_TRACK = "german-low"
ZETA_MIN = 0.01
RUBBER_ZETA_MAX = 0.15
"""Largest damping ratio of a rubber mount whose loss factor the file does not give (η ≈ 0.3)."""
ZETA_BOUNDS = (ZETA_MIN, RUBBER_ZETA_MAX)
SPECULATE_DOFS = 32
"""Models up to this many DOFs evaluate each Nelder–Mead step's candidates together (:mod:`railvib.design.search`)
where the compiled operand stage is not built (with it, a few points cost per point)."""


def zeta_bound(eq) -> tuple[float, str]:
    """Upper bound of a unit's mount damping ratio and its reason (see the module notes)."""
    if getattr(eq, "loss_factor", 0.0) > 0:
        return max(ZETA_MIN, eq.loss_factor / 2), f"the rubber's loss factor {eq.loss_factor:g} (zeta <= eta/2)"
    return RUBBER_ZETA_MAX, f"a rubber mount without a loss factor in the file (zeta <= {RUBBER_ZETA_MAX:g})"


@dataclass(frozen=True, eq=False)
class _Problem:
    spec: VehicleSpec
    unit: str
    stages: tuple[StageDesign, ...]  # the current design, which also fixes paths, masses, ratios
    plan: object
    n_objective: int
    reference: np.ndarray
    limit: float
    avoid: tuple[float, ...]
    margin: float
    log_k_bounds: tuple[tuple[float, float], ...]
    bending: tuple[float, ...] = ()
    zeta_max: float = np.inf
    memo: dict = field(default_factory=dict)  # design vector bytes -> (objective, deflection, feasible)

    def values(self, x: np.ndarray) -> np.ndarray:
        """Sweep key values (B, 2 per stage) from design vectors x (B, 2 per stage): log10 k, ζ."""
        x = np.atleast_2d(x)
        cols = []
        for j, s in enumerate(self.stages):
            k = 10.0 ** x[:, 2 * j]
            c = x[:, 2 * j + 1] * 2 * np.sqrt(s.mounts * k * s.dynamic_ratio * s.mass) / s.mounts
            cols += [k, c]
        return np.stack(cols, axis=1)

    def frequencies(self, x: np.ndarray) -> np.ndarray:
        """Rigid-base suspension frequencies (B, stages) of the unit."""
        x = np.atleast_2d(x)
        k = 10.0 ** x[:, 0::2] * np.array([s.mounts * s.dynamic_ratio for s in self.stages])
        if len(self.stages) == 1:
            return np.sqrt(k / self.stages[0].mass) / (2 * np.pi)
        m1, m2 = self.stages[0].mass, self.stages[1].mass - self.stages[0].mass
        k1, k2 = k[:, 0], k[:, 1]
        # eigenvalues of [[k1, -k1], [-k1, k1 + k2]] against diag(m1, m2)
        tr = k1 / m1 + (k1 + k2) / m2
        det = k1 * k2 / (m1 * m2)
        disc = np.sqrt(np.maximum(tr * tr / 4 - det, 0.0))
        return np.sqrt(np.stack([tr / 2 - disc, tr / 2 + disc], axis=1)) / (2 * np.pi)

    def stated_frequencies(self, x: np.ndarray) -> np.ndarray:
        """Every suspension frequency the recommendation states (B, n): each stage's own
        (:func:`stage_frequency`) and, for two stages, the coupled rigid-base modes."""
        x = np.atleast_2d(x)
        own = np.stack([np.sqrt(s.mounts * 10.0 ** x[:, 2 * j] * s.dynamic_ratio / s.mass) / (2 * np.pi)
                        for j, s in enumerate(self.stages)], axis=1)
        return own if len(self.stages) == 1 else np.hstack([own, self.frequencies(x)])

    def clearance(self, x: np.ndarray) -> np.ndarray:
        """Smallest relative distance (B,) of the stated frequencies from the avoided ones (inf: none)."""
        f = self.stated_frequencies(x)
        out = np.full(f.shape[0], np.inf)
        for fa in self.avoid:
            out = np.minimum(out, np.min(np.abs(f - fa) / fa, axis=1))
        return out

    def upper_clearance(self, x: np.ndarray) -> np.ndarray:
        """Two stages: smallest relative distance (B,) of the upper coupled mode from the bending modes."""
        x = np.atleast_2d(x)
        if len(self.stages) == 1 or not self.bending:
            return np.full(x.shape[0], np.inf)
        fu = self.frequencies(x)[:, 1]
        return np.min(np.stack([np.abs(fu - fb) / fb for fb in self.bending], axis=1), axis=1)

    def evaluate(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Objective (B,), static deflection (B,) and feasibility (B,) of design vectors x (each design is
        evaluated once: the chart's scans are those of the search's last round)."""
        x = np.atleast_2d(np.asarray(x, float))
        keys = [row.tobytes() for row in x]
        todo = [k for k in dict.fromkeys(keys) if k not in self.memo]
        if todo:
            fresh = np.array([np.frombuffer(k, float) for k in todo])
            for k, row in zip(todo, zip(*self._evaluate(fresh), strict=True)):
                self.memo[k] = row
        obj, defl, feas = (np.array([self.memo[k][i] for k in keys]) for i in range(3))
        return obj, defl, feas.astype(bool)

    def _evaluate(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        from railvib.sweep.plan import evaluate_values

        vals, _ = evaluate_values(self.plan, self.values(x))
        obj = np.mean(vals[:self.n_objective] / self.reference[:, None], axis=0)
        defl = vals[self.n_objective]
        clear = (self.clearance(x) >= self.margin) & (self.upper_clearance(x) >= self.margin)
        damped = np.all(np.atleast_2d(x)[:, 1::2] <= self.zeta_max * (1 + 1e-9), axis=1)
        feasible = np.isfinite(obj) & (defl <= self.limit) & clear & damped
        return obj, defl, feasible

    def design(self, x: np.ndarray) -> tuple[StageDesign, ...]:
        vals = self.values(x)[0]
        return tuple(StageDesign(s.stage, s.path, s.mass, s.dynamic_ratio, float(vals[2 * j]), float(vals[2 * j + 1]),
                                 float(x[2 * j + 1]), stage_frequency(vals[2 * j], s.mass, s.dynamic_ratio, s.mounts),
                                 s.mounts)
                     for j, s in enumerate(self.stages))


def _current_stages(spec: VehicleSpec, unit: str) -> tuple[StageDesign, ...]:
    eq = spec.unit(unit)

    def stage(n, path, mass, k, c, r, mounts):
        zeta = mounts * c / (2 * np.sqrt(mounts * k * r * mass))
        return StageDesign(n, path, mass, r, k, c, float(zeta), stage_frequency(k, mass, r, mounts), mounts)

    s1 = stage(1, f"equipment.{unit}", eq.mass, eq.mount_stiffness, eq.mount_damping, eq.dynamic_stiffness_ratio,
               len(eq.mount_offsets()))
    if eq.frame is None:
        return (s1,)
    fr = eq.frame
    s2 = stage(2, f"equipment.{unit}.frame", eq.mass + fr.mass, fr.mount_stiffness, fr.mount_damping,
               fr.dynamic_stiffness_ratio, len(eq.frame_mount_offsets()))
    return s1, s2


def _metrics(spec: VehicleSpec, unit: str, objective: str):
    from railvib.design.objective import paired
    from railvib.sweep.metrics import StaticDeflection
    from railvib.sweep.ride_metric import RideIndex

    x = spec.unit(unit).position
    car = f"acceleration:carbody@{x:.9g}"
    # the two r.m.s. of one output from one modal form per point (railvib.design.objective)
    if objective == "carbody":
        objs = paired("carbody_unit_force", "carbody_track", f"force:{unit}", "wheelset:1", car, BAND_HZ, FRF_POINTS)
    elif objective == "unit":
        objs = paired("unit_unit_force", "unit_track", f"force:{unit}", "wheelset:1", f"acceleration:{unit}",
                      BAND_HZ, FRF_POINTS)
    else:
        objs = (RideIndex("ride_wb", f"carbody@{x:.9g}", spec.design_speed, RIDE_TRACK, "rms_wb", None, 300),)
    return objs + (StaticDeflection("static_deflection", unit, "total"),)


def bending_frequencies(spec: VehicleSpec, unit: str, plane: str | None = None) -> tuple[tuple[float, ...], object]:
    """Carbody vertical bending frequencies (Hz) of the vehicle without ``unit``, and that vehicle's system
    (the model the file describes, or its ``plane``)."""
    from railvib.analysis.modes import modal_analysis, vertical_bending_number
    from railvib.models.build import system as build_system

    bare = spec.replace(equipment=tuple(e for e in spec.equipment if e.name != unit))
    system = build_system(bare, plane=plane)
    modes = modal_analysis(system)
    found: dict[int, float] = {}
    for lab, f in zip(modes.labels, modes.frequency_hz):
        n = vertical_bending_number(lab)
        if n is not None and n not in found:
            found[n] = float(f)
    out = [found[n] for n in sorted(found)]
    if not out:
        raise AnalysisError(f"vehicle {spec.name!r}: the carbody has no vertical bending modes (flexible_modes = 0); "
                            "the advisor tunes against them")
    return tuple(out), system


def advise(spec: VehicleSpec, unit: str, *, objective: str = "carbody",
           max_static_deflection: float = DEFAULT_MAX_STATIC_DEFLECTION, avoid_hz=(),
           avoid_margin: float = DEFAULT_AVOID_MARGIN, grid: int = 32, plane: str | None = None) -> Recommendation:
    """Recommend mount stiffness and damping of ``unit`` (per stage) for ``objective`` (see module notes).

    Parameters
    ----------
    spec
        The vehicle.
    unit
        The unit's name.
    objective
        ``"carbody"``, ``"unit"`` or ``"ride"``.
    max_static_deflection
        Largest static deflection of the unit on its mounts (m, all stages together).
    avoid_hz
        Excitation frequencies (Hz) the unit's suspension frequencies must stay clear of.
    avoid_margin
        Relative clearance from each of them (0.15: ±15 %).
    grid
        Stiffness values per stage in the first search.
    plane
        The model (:func:`railvib.system`): None the file's own (3D for a 3D file), or ``"vertical"``.
    """
    from railvib.design.search import nelder_mead
    from railvib.sweep.plan import evaluate_values, make_plan
    from railvib.sweep.study import Study

    if objective not in OBJECTIVES:
        raise SpecError(f"objective={objective!r}: expected one of {', '.join(OBJECTIVES)}")
    if not (np.isfinite(max_static_deflection) and max_static_deflection > 0):
        raise SpecError(f"max_static_deflection={max_static_deflection!r} m: expected a length > 0")
    avoid = tuple(float(a) for a in avoid_hz)
    if any(not (np.isfinite(a) and a > 0) for a in avoid):
        raise SpecError(f"avoid={list(avoid_hz)!r} Hz: expected frequencies > 0")
    if not (np.isfinite(avoid_margin) and 0 <= avoid_margin < 1):
        raise SpecError(f"avoid_margin={avoid_margin!r}: expected a fraction from 0 to 1")
    eq = spec.unit(unit)
    current = _current_stages(spec, unit)
    bending, bare = bending_frequencies(spec, unit, plane)
    fb1 = bending[0]
    absorber = current[-1]  # the stage that carries everything on the carbody
    half = (eq.frame_spacing if eq.frame is not None else eq.mount_spacing) / 2
    mu = effective_mass_ratio(bare, absorber.mass, (eq.position - half, eq.position + half))
    rules: tuple[AbsorberStart, ...] = starts(fb1, mu)

    # stiffness bounds: suspension frequencies from 1 Hz to 5 x the first bending frequency
    log_bounds = tuple((float(np.log10(mount_values(1.0, 0.0, s.mass, s.dynamic_ratio, s.mounts)[0])),
                        float(np.log10(mount_values(5 * fb1, 0.0, s.mass, s.dynamic_ratio, s.mounts)[0])))
                       for s in current)
    metrics = _metrics(spec, unit, objective)
    keys, probe = [], []
    for s, (lo, hi) in zip(current, log_bounds):
        keys += [f"{s.path}.mount_stiffness", f"{s.path}.mount_damping"]
        probe += [np.array([10**lo, 10**hi]), np.array([0.0, 2 * s.damping + 1e3])]
    source = json.dumps({"advisor": unit, "objective": objective, "plane": plane, "vehicle": repr(spec)})
    study = Study(spec, tuple(keys), tuple(probe), "zip", metrics, 512, source, plane)
    plan = make_plan(study)
    ref_x = np.array([[v for s in current for v in (np.log10(s.stiffness), s.damping_ratio)]])
    vals, _ = evaluate_values(plan, np.array([[v for s in current for v in (s.stiffness, s.damping)]]))
    n_obj = len(metrics) - 1
    reference = np.maximum(vals[:n_obj, 0], 1e-300)
    problem = _Problem(spec, unit, current, plan, n_obj, reference, float(max_static_deflection), avoid,
                       float(avoid_margin), log_bounds, tuple(bending), zeta_bound(eq)[0])
    zeta_max, zeta_why = zeta_bound(eq)

    def start_vector(rule: AbsorberStart) -> np.ndarray:
        if len(current) == 1:
            k, _ = mount_values(rule.frequency_hz, rule.damping_ratio, absorber.mass, absorber.dynamic_ratio,
                                absorber.mounts)
            return np.array([np.log10(k), rule.damping_ratio])
        # two stages: the frame stage tuned as the absorber for unit + frame; the unit stage at twice
        # that frequency, which keeps the second suspension mode clear of the bending mode
        k2, _ = mount_values(rule.frequency_hz, rule.damping_ratio, absorber.mass, absorber.dynamic_ratio,
                             absorber.mounts)
        k1, _ = mount_values(2 * rule.frequency_hz, rule.damping_ratio, current[0].mass, current[0].dynamic_ratio,
                             current[0].mounts)
        return np.array([np.log10(k1), rule.damping_ratio, np.log10(k2), rule.damping_ratio])

    bounds = [b for lb in log_bounds for b in (lb, (ZETA_MIN, zeta_max))]
    clip = np.array(bounds)
    x_starts = np.array([np.clip(start_vector(r), clip[:, 0], clip[:, 1]) for r in rules])
    # the first search: a grid over stiffness (and ζ for one stage), the rules' ζ for two stages
    axes = [np.linspace(lo, hi, grid) for lo, hi in log_bounds]
    if len(current) == 1:
        zetas = np.geomspace(min(0.02, zeta_max), zeta_max, 8)
        kk, zz = np.meshgrid(axes[0], zetas, indexing="ij")
        xg = np.stack([kk.ravel(), zz.ravel()], axis=1)
    else:
        z0 = x_starts[0][1]
        k1, k2 = np.meshgrid(axes[0], axes[1], indexing="ij")
        xg = np.stack([k1.ravel(), np.full(k1.size, z0), k2.ravel(), np.full(k1.size, z0)], axis=1)
    xs = np.vstack([x_starts, ref_x, xg])
    obj, defl, feas = problem.evaluate(xs)
    evaluated = [(float(o), bool(f), x) for o, f, x in zip(obj, feas, xs)]
    if not feas.any():
        kmin = max(s.mass / s.mounts for s in current) * 9.80665 / max_static_deflection
        raise AnalysisError(f"unit {unit!r}: no design in the search range meets max_static_deflection="
                            f"{max_static_deflection:g} m and avoids {list(avoid)} Hz (a single stage needs "
                            f"k >= {kmin:.3g} N/m per mount); relax a constraint")

    def penalised(xs):
        o, _, f = problem.evaluate(xs)
        return np.where(f, o, 1e6 + np.nan_to_num(o, nan=1e6)), list(zip(o.tolist(), f.tolist()))

    # a step's four candidates in one call pay where a call costs more than a point (the vertical models'
    # stacked eigenproblems); a 3D model's (100+ states) cost per point, and with the compiled operand stage
    # a few points go one by one anyway (sweep.point_by_point): one candidate at a time (the same path)
    from railvib.analysis import compiled_operands
    from railvib.sweep.plan import _group_model

    speculate = compiled_operands.kernel is None and len(_group_model(plan, {}).structure.dofs) <= SPECULATE_DOFS

    def best_feasible():
        return min((e for e in evaluated if e[1] and np.isfinite(e[0])), key=lambda e: e[0])

    # Nelder–Mead from the best point, then a scan of each stage's stiffness through it (the chart's
    # lines), until neither improves: the recommendation is the best point of its own chart
    for _ in range(4):
        o_prev = best_feasible()[0]
        res = nelder_mead(penalised, best_feasible()[2], bounds, xatol=1e-4, fatol=1e-6, maxiter=300 * len(current),
                          speculate=speculate)
        evaluated.extend((o, f, x) for x, _, (o, f) in res.path)
        for j in range(len(current)):
            xs = _scan(problem, best_feasible()[2], j)
            o, _, f = problem.evaluate(xs)
            evaluated.extend((float(a), bool(b), x) for a, b, x in zip(o, f, xs))
        if best_feasible()[0] >= o_prev - 1e-9 * abs(o_prev):
            break
    o_best, _, x_best = best_feasible()
    _, d_best, _ = problem.evaluate(x_best[None, :])
    design = problem.design(x_best)

    start_rows = []
    for r, x, o, f, d in zip(rules, x_starts, obj[:2], feas[:2], defl[:2]):
        start_rows.append({"rule": r.rule, "frequency_hz": r.frequency_hz, "damping_ratio": r.damping_ratio,
                           "stages": [s.to_dict() for s in problem.design(x)], "objective": float(o),
                           "static_deflection": float(d), "feasible": bool(f)})
    reasons = _reasons(problem, rules, start_rows, design, float(o_best), float(d_best[0]), float(defl[2]),
                       float(obj[2]), bool(feas[2]), bending, mu)
    reasons += _bound_lines(problem, x_best, design, float(d_best[0]), (ZETA_MIN, zeta_max), zeta_why)
    chart = _chart(problem, x_best, bending)
    return Recommendation(unit, objective, float(max_static_deflection), avoid, float(avoid_margin), design,
                          current, float(o_best), float(d_best[0]), float(defl[2]), bending, float(mu),
                          tuple(start_rows), tuple(reasons), chart, len(evaluated))


def _reasons(problem, rules, start_rows, design, o_best, d_best, d_now, o_now, feasible_now, bending, mu):
    fb = ", ".join(f"{f:.3g}" for f in bending[:3])
    out = [(f"carbody bending frequencies without the unit: {fb} Hz; effective mass ratio of the first "
           f"bending mode at the mounts mu = {mu:.4g}")]
    for r, row in zip(rules, start_rows):
        what = "Den Hartog f = f_b1/(1+mu)" if r.rule == "den-hartog" else "paper: f a little above f_b1"
        state = "feasible" if row["feasible"] else "infeasible"
        out.append(f"start ({what}): {r.frequency_hz:.3g} Hz, zeta {r.damping_ratio:.3f}, objective "
                   f"{row['objective']:.3f}, static deflection {row['static_deflection'] * 1e3:.2f} mm ({state})")
    out.append(f"the vehicle as given: static deflection {d_now * 1e3:.2f} mm"
               + ("" if feasible_now else " (does not meet the constraints)"))
    if d_best >= 0.98 * problem.limit:
        out.append(f"the static-deflection limit {problem.limit * 1e3:.3g} mm is active: softer mounts would "
                   "isolate better but sag too much")
    freqs = "; ".join(f"stage {s.stage} {s.frequency_hz:.3g} Hz = {s.frequency_hz / bending[0]:.2f} x f_b1"
                      for s in design)
    out.append(f"recommended suspension frequency (rigid base): {freqs}; objective {o_best:.3f} of the "
               "vehicle as given")
    return out


BOUND_TOL = 0.02
"""A result within this (relative, or in log10 k) of a bound or a limit is said to sit on it."""


def _bound_lines(problem: _Problem, x: np.ndarray, design, d_best: float, zeta_bounds, zeta_why: str) -> list[str]:
    """A line for every result that sits on a search bound or a limit (see :data:`BOUND_TOL`)."""
    out = []
    if problem.avoid:
        c = float(problem.clearance(x)[0])
        f = problem.stated_frequencies(x)[0]
        fa = min(problem.avoid, key=lambda a: float(np.min(np.abs(f - a) / a)))
        fn = float(f[np.argmin(np.abs(f - fa))])
        state = "on the limit" if c < problem.margin + BOUND_TOL else "clear"
        out.append(f"avoid-frequency margin: the nearest suspension frequency {fn:.3g} Hz is {c:.1%} from the "
                   f"{fa:g} Hz excitation (margin {problem.margin:.0%}, {state})")
    cu = float(problem.upper_clearance(x)[0])
    if np.isfinite(cu) and cu < problem.margin + BOUND_TOL:
        out.append(f"second-stage limit: the upper suspension mode {problem.frequencies(x)[0, 1]:.3g} Hz is held "
                   f"{cu:.1%} from the nearest bending mode (margin {problem.margin:.0%}, on the limit)")
    for j, s in enumerate(design):
        lo, hi = problem.log_k_bounds[j]
        lk = float(x[2 * j])
        if lk <= lo + BOUND_TOL or lk >= hi - BOUND_TOL:
            which = "lower (1 Hz)" if lk <= lo + BOUND_TOL else "upper (5 x f_b1)"
            out.append(f"stage {s.stage} stiffness {s.stiffness:.4g} N/m sits on the search's {which} bound")
        z = float(x[2 * j + 1])
        if z >= zeta_bounds[1] * (1 - BOUND_TOL):
            out.append(f"stage {s.stage} damping ratio {z:.3f} sits on its upper bound {zeta_bounds[1]:.3g}, from "
                       f"{zeta_why}")
        elif z <= zeta_bounds[0] * (1 + BOUND_TOL):
            out.append(f"stage {s.stage} damping ratio {z:.3f} sits on its lower bound {zeta_bounds[0]:.3g}")
    if d_best >= (1 - BOUND_TOL) * problem.limit:
        out.append(f"static deflection {d_best * 1e3:.2f} mm sits on the limit {problem.limit * 1e3:.3g} mm")
    return out


def _scan(problem: _Problem, x: np.ndarray, stage: int, points: int = 121) -> np.ndarray:
    """Design vectors along stage ``stage``'s log-stiffness range through ``x`` (which is included)."""
    lo, hi = problem.log_k_bounds[stage]
    lk = np.union1d(np.linspace(lo, hi, points), [x[2 * stage]])
    xs = np.repeat(np.asarray(x, float)[None, :], lk.size, axis=0)
    xs[:, 2 * stage] = lk
    return xs


def _chart(problem: _Problem, x_best: np.ndarray, bending) -> dict[int, xr.Dataset]:
    """Objective against each stage's stiffness, the other variables at the recommendation."""
    import xarray as xr

    out = {}
    for j, s in enumerate(problem.stages):
        xs = _scan(problem, x_best, j)
        obj, defl, feas = problem.evaluate(xs)
        k = 10.0 ** xs[:, 2 * j]
        k_bend = [s.mass * (2 * np.pi * f) ** 2 / (s.mounts * s.dynamic_ratio) for f in bending]
        out[s.stage] = xr.Dataset(
            {"objective": ("stiffness", obj, {"units": "1", "long_name": "objective relative to the vehicle as given"}),
             "static_deflection": ("stiffness", defl, {"units": "m"}),
             "feasible": ("stiffness", feas.astype(np.int8)),
             "frequency_hz": ("stiffness", np.sqrt(s.mounts * k * s.dynamic_ratio / s.mass) / (2 * np.pi),
                              {"units": "Hz", "long_name": "stage frequency on a rigid base"})},
            coords={"stiffness": ("stiffness", k, {"units": "N/m", "long_name": "static stiffness per mount"})},
            attrs={"stage": s.stage, "path": s.path, "recommended_stiffness": float(10 ** x_best[2 * j]),
                   "current_stiffness": problem.stages[j].stiffness, "bending_hz": list(bending),
                   "bending_stiffness": k_bend, "max_static_deflection": problem.limit,
                   "avoid_hz": list(problem.avoid)},
        )
    return out
