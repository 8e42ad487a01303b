"""Responses on the DOFs their inputs reach, and chunks on several threads: the same numbers either way."""

import numpy as np
import pytest

from railvib.analysis.vehicle_response import vehicle_frf
from railvib.errors import AnalysisError
from railvib.spec import with_values
from railvib.sweep import make_plan, parse_study, sweep
from railvib.sweep.batch import StackedSystem, reached_dofs
from railvib.sweep.plan import _group_model

STUDY = """vehicle = "emu-trailer"
batch_size = 16
[vary]
"equipment.transformer.mount_stiffness" = { logspace = [5.5, 7.0, 6] }
"equipment.transformer.mass" = { linspace = [800.0, 3000.0, 5] }
[[metric]]
name = "peak"
kind = "frf_peak"
input = "force:transformer"
output = "acceleration:carbody@12.5"
band = [0.5, 100.0]
points = 300
[[metric]]
name = "impact"
kind = "impact_peak"
unit = "transformer"
amplitude = 2000.0
duration = 0.01
period = 0.2
output = "acceleration:carbody@12.5"
[[metric]]
name = "unb"
kind = "unbalance_response"
unit = "transformer"
U = 0.02
rpm = 1500.0
output = "acceleration:carbody@10.0"
"""


@pytest.fixture(scope="module")
def stack():
    study = parse_study(STUDY)
    plan = make_plan(study)
    model = _group_model(plan, {})
    values = study.points()[::3]
    return plan, model, values


def test_a_unit_force_leaves_the_bogie_pitch_out(stack):
    plan, model, _ = stack
    dofs = model.structure.dofs
    reached = {dofs[j] for j in reached_dofs(model.pattern, (plan.needs.inputs.index("force:transformer"),))}
    # the vertical model's secondary suspension acts at the bogie centre: bogie pitch is its own system
    assert reached == set(dofs) - {"bogie1.ry", "bogie2.ry"}


def test_the_smaller_system_gives_the_whole_system_s_responses(stack):
    plan, model, values = stack
    arrays = model.at(values)
    whole = StackedSystem(model.structure, arrays)
    part_of = StackedSystem(model.structure, arrays, model.pattern)
    i = plan.needs.inputs.index("force:transformer")
    o = plan.needs.outputs.index("acceleration:carbody@12.5")
    assert part_of.part((i,)).a["m"].shape[-1] == len(model.structure.dofs) - 2
    omega = 2 * np.pi * np.geomspace(0.5, 100.0, 300)
    peak = lambda h: np.abs(h).max(axis=1)
    a, _ = whole.frf_reduce(o, i, omega, peak)
    b, _ = part_of.frf_reduce(o, i, omega, peak)
    np.testing.assert_allclose(b, a, rtol=1e-10)
    np.testing.assert_allclose(part_of.frf_direct(o, i, omega[::50]), whole.frf_direct(o, i, omega[::50]), rtol=1e-10)
    t = np.arange(0.0, 0.2, 2.5e-4)
    w = np.where(t < 0.01, 2000.0 * np.sin(np.pi * t / 0.01), 0.0)
    wd = np.gradient(w, t)
    np.testing.assert_allclose(part_of.pulse_peak(o, i, w, wd, 2.5e-4), whole.pulse_peak(o, i, w, wd, 2.5e-4),
                               rtol=1e-9)


def test_sweep_peaks_match_the_single_point_response():
    study = parse_study(STUDY)
    ds = sweep(study)
    freq = np.geomspace(0.5, 100.0, 300)
    pts = study.points()
    for j in (0, 13, 29):
        spec = with_values(study.vehicle, dict(zip(study.keys, pts[j])))
        h = vehicle_frf(spec, ["force:transformer"], ["acceleration:carbody@12.5"], freq)["H"].values
        assert ds["peak"].values.ravel()[j] == pytest.approx(np.abs(h).max(), rel=1e-9)


def test_threads_give_the_same_numbers():
    study = parse_study(STUDY)
    one = sweep(study, chunk_size=7, threads=1)
    two = sweep(study, chunk_size=7, threads=2)
    for name in ("peak", "impact", "unb"):
        np.testing.assert_array_equal(one[name].values, two[name].values)
        assert np.isfinite(one[name].values).all()


@pytest.mark.parametrize("bad", [0, -1, 1.5, True])
def test_threads_must_be_a_positive_integer(bad):
    with pytest.raises(AnalysisError, match=f"threads={bad!r}"):
        sweep(parse_study(STUDY), threads=bad)


def test_the_peak_search_gives_the_grid_maximum(stack):
    plan, model, values = stack
    st = StackedSystem(model.structure, model.at(values), model.pattern)
    i = plan.needs.inputs.index("force:transformer")
    o = plan.needs.outputs.index("acceleration:carbody@12.5")
    peak = lambda h: np.abs(h).max(axis=1)
    for omega in (2 * np.pi * np.geomspace(0.5, 100.0, 1000), 2 * np.pi * np.linspace(1.0, 40.0, 333)):
        full, _ = st.frf_reduce(o, i, omega, peak)
        got, fallbacks = st.frf_peak(o, i, omega)
        np.testing.assert_allclose(got, full, rtol=1e-13)
        assert fallbacks == 0
    # a grid out of order takes every frequency; the answer is the same
    omega = 2 * np.pi * np.geomspace(0.5, 100.0, 400)[::-1]
    np.testing.assert_allclose(st.frf_peak(o, i, omega)[0], st.frf_reduce(o, i, omega, peak)[0], rtol=1e-13)


def test_a_wrong_modal_sum_falls_back_to_direct_solves(stack, monkeypatch):
    plan, model, values = stack
    st = StackedSystem(model.structure, model.at(values[:4]), model.pattern)
    i = plan.needs.inputs.index("force:transformer")
    o = plan.needs.outputs.index("acceleration:carbody@12.5")
    omega = 2 * np.pi * np.geomspace(0.5, 100.0, 500)
    part = st.part((i,))
    lam, left, right, d, e = part.modal()
    part._modal = (lam, left, right * 1.01, d, e, None)  # residues 1 % off
    direct = np.abs(part.frf_direct(o, i, omega)).max(axis=1)
    got, fallbacks = st.frf_peak(o, i, omega)
    assert fallbacks == 4
    np.testing.assert_allclose(got, direct, rtol=1e-12)


def test_a_few_points_take_the_single_point_frf_with_the_same_numbers(stack, monkeypatch):
    # stacks of up to PER_POINT_MAX points go point by point through frf_array's method where the compiled
    # operand stage is built (the advisor's Nelder-Mead steps); the stacked path gives the same reductions
    from railvib.analysis import compiled_operands
    from railvib.sweep import point_by_point

    plan, model, values = stack
    st = StackedSystem(model.structure, model.at(values[:4]), model.pattern)
    inputs = (plan.needs.inputs.index("force:transformer"),) * 2  # two FRFs reduced together, as the advisor's
    o = plan.needs.outputs.index("acceleration:carbody@12.5")
    omega = 2 * np.pi * np.geomspace(0.5, 100.0, 300)
    rms = lambda hs, rows: np.sqrt(np.mean(np.abs(hs[0]) ** 2 + np.abs(hs[1]) ** 2, axis=1))
    per_point = compiled_operands.kernel is not None
    assert point_by_point.applies(st.part(inputs)) == per_point
    got, fell = st.frf_combine(o, inputs, omega, rms)
    assert (st.part(inputs)._modal is None) == per_point  # no stacked eigenproblem on that path
    monkeypatch.setattr(point_by_point, "PER_POINT_MAX", 0)
    fresh = StackedSystem(model.structure, model.at(values[:4]), model.pattern)
    assert not point_by_point.applies(fresh.part(inputs))
    stacked, fell_stacked = fresh.frf_combine(o, inputs, omega, rms)
    assert fell == fell_stacked == 0
    np.testing.assert_allclose(got, stacked, rtol=1e-10)
