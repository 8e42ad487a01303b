"""The suspension design advisor: its rules against closed forms, its answers against its constraints."""

import json
from pathlib import Path

import numpy as np
import pytest

from railvib.analysis.static import static_deflections
from railvib.design import advise, den_hartog, effective_mass_ratio, mount_values, stage_frequency
from railvib.design.advisor import bending_frequencies
from railvib.design.isolation import two_stage_frequencies
from railvib.errors import AnalysisError, SpecError
from railvib.models.vertical import vertical_model, vertical_system
from railvib.spec import with_values

G = 9.80665


def test_den_hartog_closed_form():
    r, z = den_hartog(0.1)
    assert r == pytest.approx(1 / 1.1)
    assert z == pytest.approx(np.sqrt(0.3 / (8 * 1.1**3)))
    assert den_hartog(0.0) == (1.0, 0.0)
    with pytest.raises(AnalysisError):
        den_hartog(-1.0)


@pytest.mark.parametrize("x_over_l, phi2", [(0.5, 1.21564**2), (0.22416, 0.0), (0.0, 4.0)])
def test_effective_mass_ratio_of_the_uniform_beam(emu, x_over_l, phi2):
    # vehicles.md: mu = m phi1(x)^2 / m_c with the normalisation int phi^2 = L (phi(0) = 2, node at 0.22416 L)
    bare = emu.replace(equipment=())
    L = emu.carbody.length
    x = x_over_l * L
    mu = effective_mass_ratio(vertical_system(bare), 1000.0, (x, x))
    assert mu == pytest.approx(1000.0 * phi2 / emu.carbody.mass, rel=1e-4, abs=1e-7)


def test_mount_values_round_trip():
    k, c = mount_values(8.0, 0.1, 500.0, 1.45)
    assert stage_frequency(k, 500.0, 1.45) == pytest.approx(8.0)
    k_dyn = 2 * k * 1.45
    assert 2 * c / (2 * np.sqrt(k_dyn * 500.0)) == pytest.approx(0.1)


def _check_constraints(spec, rec):
    """Static deflection by the single-point path, and the avoided frequencies, on the recommended vehicle."""
    designed = with_values(spec, rec.changes())
    d = {x.element: x.deflection for x in static_deflections(vertical_model(designed))}
    unit = rec.unit
    total = max(d[f"{unit}.mount1"], d[f"{unit}.mount2"])
    if len(rec.stages) == 2:
        total += max(d[f"{unit}.frame.mount1"], d[f"{unit}.frame.mount2"])
        eq = designed.unit(unit)
        f = two_stage_frequencies(eq.mass, eq.frame.mass, 2 * eq.mount_stiffness * eq.dynamic_stiffness_ratio,
                                  2 * eq.frame.mount_stiffness * eq.frame.dynamic_stiffness_ratio)
    else:
        f = np.array([rec.stages[0].frequency_hz])
    assert total <= rec.max_static_deflection * (1 + 1e-9)
    assert total == pytest.approx(rec.static_deflection, rel=1e-8)
    for fa in rec.avoid_hz:
        assert np.all(np.abs(f - fa) >= rec.avoid_margin * fa * (1 - 1e-9))
    return total


def _is_best_of_its_chart_and_starts(rec):
    for ds in rec.chart.values():
        feasible = ds["objective"].values[ds["feasible"].values == 1]
        assert rec.objective_value <= feasible.min() * (1 + 1e-9)
    for row in rec.start_points:
        if row["feasible"]:
            assert rec.objective_value <= row["objective"] * (1 + 1e-9)


def test_single_stage_limit_active(emu):
    rec = advise(emu, "transformer", max_static_deflection=0.01)
    total = _check_constraints(emu, rec)
    _is_best_of_its_chart_and_starts(rec)
    # soft mounts isolate the unit's force; the limit stops them: k = m g / (2 d_max)
    assert total == pytest.approx(0.01, rel=1e-3)
    assert rec.stages[0].stiffness == pytest.approx(4000 * G / (2 * 0.01), rel=1e-3)
    assert rec.objective_value < 1.0
    assert rec.to_dict()["changes"]["equipment.transformer.mount_stiffness"] == rec.stages[0].stiffness


def test_avoided_frequency_moves_the_design_above_the_bending_mode(emu):
    # a tight limit puts the softest allowed design at 9.1 Hz, next to the 9.8 Hz bending mode; an
    # excitation at 9.5 Hz to avoid leaves the stiffer side: the paper's "a little above f_b1"
    rec = advise(emu, "transformer", max_static_deflection=0.003, avoid_hz=[9.5])
    _check_constraints(emu, rec)
    _is_best_of_its_chart_and_starts(rec)
    fb1 = rec.bending_hz[0]
    assert 1.0 < rec.stages[0].frequency_hz / fb1 < 1.3
    assert any("9.5 Hz" in r for r in rec.reasons)


def test_two_stage_unit_per_stage(emu):
    rec = advise(emu, "cooling-unit", max_static_deflection=0.006, avoid_hz=[25.0], grid=16)
    assert [s.stage for s in rec.stages] == [1, 2]
    assert rec.stages[1].path == "equipment.cooling-unit.frame"
    _check_constraints(emu, rec)
    _is_best_of_its_chart_and_starts(rec)


@pytest.mark.parametrize("objective", ["unit", "ride"])
def test_other_objectives_meet_the_constraints(emu, objective):
    rec = advise(emu, "transformer", objective=objective, max_static_deflection=0.005, grid=16)
    _check_constraints(emu, rec)
    _is_best_of_its_chart_and_starts(rec)


def test_bending_frequencies_without_the_unit(emu):
    from railvib.carbody import beam

    fb, _ = bending_frequencies(emu.replace(equipment=()), "none")
    free = beam.natural_frequencies(emu.carbody.mass, emu.carbody.length, emu.carbody.bending_stiffness, 4)
    # on its suspension the carbody's bending modes stay within a few per cent of the free-free beam
    np.testing.assert_allclose(fb[:3], free[:3], rtol=0.1)


def test_bad_input(emu):
    with pytest.raises(SpecError, match="pump"):
        advise(emu, "pump")
    with pytest.raises(SpecError, match="objective"):
        advise(emu, "transformer", objective="comfort")
    with pytest.raises(AnalysisError, match="relax"):
        advise(emu, "transformer", max_static_deflection=1e-5)
    with pytest.raises(AnalysisError, match="bending"):
        advise(with_values(emu, {"carbody.flexible_modes": 0}), "transformer")


def _rosenbrock(x):
    return float(np.sum(100.0 * (x[1:] - x[:-1] ** 2) ** 2 + (1 - x[:-1]) ** 2))


@pytest.mark.parametrize("x0, bounds", [
    ([-1.2, 1.0], [(-2.0, 2.0), (-1.0, 3.0)]),
    ([0.3, 0.9, 0.2, 0.05], [(-2.0, 2.0), (0.0, 0.8), (-2.0, 2.0), (0.0, 1.0)]),  # x0 clipped, a bound active
])
@pytest.mark.filterwarnings("ignore:Initial guess is not within the specified bounds")
def test_batched_nelder_mead_takes_scipys_path(x0, bounds):
    from scipy.optimize import minimize

    from railvib.design.search import nelder_mead

    calls = []

    def one(x):
        calls.append(np.array(x))
        return _rosenbrock(x)

    ref = minimize(one, np.array(x0), method="Nelder-Mead", bounds=bounds,
                   options={"xatol": 1e-6, "fatol": 1e-9, "maxiter": 400 * len(x0)})
    got = nelder_mead(lambda xs: (np.array([_rosenbrock(x) for x in xs]), list(range(len(xs)))), x0, bounds,
                      xatol=1e-6, fatol=1e-9, maxiter=400 * len(x0))
    # the same evaluations in the same order (the speculative ones are not on the path), the same optimum
    assert len(got.path) == ref.nfev == len(calls)
    np.testing.assert_array_equal(np.array([p[0] for p in got.path]), np.array(calls))
    np.testing.assert_array_equal(got.x, ref.x)
    assert got.fun == ref.fun and got.nit == ref.nit
    assert got.calls < ref.nfev / 1.3  # several candidates per call
    one = nelder_mead(lambda xs: (np.array([_rosenbrock(x) for x in xs]), list(range(len(xs)))), x0, bounds,
                      xatol=1e-6, fatol=1e-9, maxiter=400 * len(x0), speculate=False)
    np.testing.assert_array_equal(np.array([p[0] for p in one.path]), np.array(calls))  # one candidate at a time
    assert one.calls <= ref.nfev


_REFERENCE = json.loads((Path(__file__).parent / "data" / "advisor_reference.json").read_text())["cases"]


def _case_id(c):
    return f"{c['vehicle']}-{c['unit']}-{c['plane'] or 'own'}{'-avoid' if c['kwargs'] else ''}"


def _in_suite(c) -> bool:
    # the 3D paper-3d advice takes ~20 s of CPU per case: one 3D case (the one-candidate path) stays in the
    # suite; its avoid variant follows the same path and is left to a run by hand
    return not (c["vehicle"] == "paper-3d" and c["plane"] is None and c["kwargs"])


@pytest.mark.parametrize("case", [pytest.param(c, id=_case_id(c), marks=[pytest.mark.slow] if c["vehicle"] == "paper-3d"
                                               and c["plane"] is None else []) for c in _REFERENCE if _in_suite(c)])
def test_advisor_keeps_the_sequential_nelder_mead_answer(case):
    # tests/data/advisor_reference.json: the answers of the advisor with scipy's sequential Nelder-Mead,
    # computed before the search evaluated its candidates in batches
    from railvib.spec import load_vehicle

    rec = advise(load_vehicle(case["vehicle"]), case["unit"], plane=case["plane"], **case["kwargs"])
    assert rec.objective_value == pytest.approx(case["objective_value"], rel=1e-6)
    assert rec.static_deflection == pytest.approx(case["static_deflection"], rel=1e-6)
    # the same path: round-off of the stacked evaluation may end the search an iteration sooner or later
    assert abs(rec.evaluations - case["evaluations"]) <= 0.01 * case["evaluations"]
    for s, r in zip(rec.stages, case["stages"], strict=True):
        assert s.stage == r["stage"]
        for key in ("stiffness", "damping", "damping_ratio", "frequency_hz"):
            assert getattr(s, key) == pytest.approx(r[key], rel=1e-6), key


def test_paired_rms_is_two_frf_rms_from_one_modal_form(emu):
    # the advisor's two objectives share one modal form per point; each equals its own frf_rms to round-off
    from railvib.design.objective import paired
    from railvib.sweep.metrics import FrfRms
    from railvib.sweep.plan import evaluate_values, make_plan
    from railvib.sweep.study import Study

    eq = emu.unit("cooling-unit")
    car = f"acceleration:carbody@{eq.position:.9g}"
    keys = ("equipment.cooling-unit.mount_stiffness", "equipment.cooling-unit.mount_damping")
    probe = (np.array([1e5, 1e7]), np.array([0.0, 1e4]))
    values = np.array([[eq.mount_stiffness, eq.mount_damping], [3e5, 2e3], [2e6, 50.0]])
    out = {}
    for label, metrics in (("paired", paired("a", "b", "force:cooling-unit", "wheelset:1", car, (0.5, 100.0), 300)),
                           ("own", (FrfRms("a", "force:cooling-unit", car, (0.5, 100.0), 300),
                                    FrfRms("b", "wheelset:1", car, (0.5, 100.0), 300)))):
        plan = make_plan(Study(emu, keys, probe, "zip", metrics, 512, f"paired-test-{label}", None))
        out[label], _ = evaluate_values(plan, values)
    assert np.all(out["own"] > 0) and out["own"][0, 1] != out["own"][0, 2]
    np.testing.assert_allclose(out["paired"], out["own"], rtol=1e-12)
