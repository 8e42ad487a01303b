"""Internal first-order states (Maxwell branches) through modes, both FRF methods and time response."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg

from railvib.analysis.frequency_response import frequency_response
from railvib.analysis.modes import modal_analysis
from railvib.analysis.static import static_deflections
from railvib.analysis.time_response import time_response
from railvib.core.assembly import DisplacementInput, Model
from railvib.core.body import Body
from railvib.core.elements import MaxwellBranch, PointForce, PointRef, SpringDamper, maxwell_xyz
from railvib.core.system import OutputSet
from railvib.errors import ModelError

M, K0, K1, C1 = 100.0, 4e5, 6e5, 2e3  # Zener SDOF: mass on k0 parallel to (k1 in series with c1)


def _mass(name="mass", dofs=("z",), m=M):
    return Body(name, m, np.eye(3) * 10.0, dofs)


def zener_sdof(k0=K0, k1=K1, c1=C1, m=M) -> Model:
    """Mass on a Zener mount to a moving base, with a force input on the mass."""
    p = PointRef("mass", (0.0, 0.0, 0.0))
    spring = SpringDamper("k0", p, None, (0, 0, k0), (0, 0, 0), input="base", group="mount")
    branch = MaxwellBranch("b1", p, None, k1, c1, (0, 0, 1), input="base", group="mount")
    return Model((_mass(m=m),), (spring,), (PointForce("F", p),), (DisplacementInput("base"),),
                 points={"mass": p}, branches=(branch,))


def zener_modulus(omega, k0=K0, k1=K1, c1=C1):
    iwc = 1j * omega * c1
    return k0 + k1 * iwc / (k1 + iwc)


def test_zener_sdof_transmissibility_and_compliance_closed_form():
    system = zener_sdof().assemble()
    assert system.n_internal == 1 and system.dofs == ("mass.z", "b1.stroke")
    f = np.linspace(0.0, 60.0, 241)
    w = 2 * np.pi * f
    out = system.output_set(["displacement:mass", "force:mount"])
    kz = zener_modulus(w)
    t_exact = kz / (kz - w**2 * M)
    for method in ("modal", "direct"):
        ds = frequency_response(system, ["base", "F"], out, f, method=method)
        assert ds.attrs["method"] == method
        h = ds["H"].values
        np.testing.assert_allclose(h[0, 0], t_exact, rtol=1e-10, atol=1e-12)
        np.testing.assert_allclose(h[0, 1], 1 / (kz - w**2 * M), rtol=1e-10, atol=1e-16)
        # mount force on the base for a unit base motion: K*(ω) (T − 1), the complex modulus at work
        np.testing.assert_allclose(h[1, 0], kz * (t_exact - 1), rtol=1e-9, atol=1e-6)
    hm = frequency_response(system, None, out, f, method="modal")["H"].values
    hd = frequency_response(system, None, out, f, method="direct")["H"].values
    assert np.max(np.abs(hm - hd) / np.abs(hd).max(axis=-1, keepdims=True)) < 1e-8


def test_zener_modes_against_characteristic_polynomial():
    system = zener_sdof().assemble()
    modes = modal_analysis(system)
    # m c λ³ + m k1 λ² + c (k0 + k1) λ + k0 k1 = 0 : one complex pair and one relaxation root
    roots = np.roots([M * C1, M * K1, C1 * (K0 + K1), K0 * K1])
    pair = roots[roots.imag > 0][0]
    assert len(modes) == 1 and modes.data.attrs["overdamped_roots"] == 1
    assert modes.frequency_hz[0] == pytest.approx(abs(pair) / (2 * np.pi), rel=1e-10)
    assert modes.damping_ratio[0] == pytest.approx(-pair.real / abs(pair), rel=1e-9)
    assert modes.labels == ["mass bounce"]
    # relaxed (undamped) frequency: the parallel spring alone
    assert modes.data["undamped_frequency_hz"].values[0] == pytest.approx(np.sqrt(K0 / M) / (2 * np.pi), rel=1e-12)


def test_stiff_maxwell_equals_plain_damper():
    c = 900.0
    p = PointRef("mass", (0.0, 0.0, 0.0))
    spring = SpringDamper("k0", p, None, (0, 0, K0), (0, 0, 0), input="base")
    damper = SpringDamper("c", p, None, (0, 0, 0), (0, 0, c), input="base")
    plain = Model((_mass(),), (spring, damper), (PointForce("F", p),), (DisplacementInput("base"),),
                  points={"mass": p}).assemble()
    stiff = Model((_mass(),), (spring,), (PointForce("F", p),), (DisplacementInput("base"),), points={"mass": p},
                  branches=(MaxwellBranch("c", p, None, 1e12, c, input="base"),)).assemble()
    f = np.linspace(0.5, 40.0, 80)
    out_p, out_s = plain.output_set(["acceleration:mass"]), stiff.output_set(["acceleration:mass"])
    hp = frequency_response(plain, None, out_p, f, method="direct")["H"].values
    for method in ("modal", "direct"):
        hs = frequency_response(stiff, None, out_s, f, method=method)["H"].values
        np.testing.assert_allclose(hs, hp, rtol=1e-6)
    mp, ms = modal_analysis(plain), modal_analysis(stiff)
    assert ms.frequency_hz[0] == pytest.approx(mp.frequency_hz[0], rel=1e-7)
    assert ms.damping_ratio[0] == pytest.approx(mp.damping_ratio[0], rel=1e-6)


def test_time_response_matches_frequency_response_steady_state():
    system = zener_sdof().assemble()
    out = system.output_set(["acceleration:mass", "force:mount", "velocity:mass"])
    f0, dt = 7.0, 2.5e-4  # the FOH error of a sampled sine goes with dt²: 6e-4 at 1 ms, 4e-5 here
    t = np.arange(0.0, 4.0, dt)
    w = np.zeros((t.size, 2))
    w[:, 0] = 1e-3 * np.sin(2 * np.pi * f0 * t)
    w_dot = np.zeros_like(w)
    w_dot[:, 0] = 1e-3 * 2 * np.pi * f0 * np.cos(2 * np.pi * f0 * t)
    y = time_response(system, out, t, w, w_dot=w_dot, inputs=["base", "F"])["y"].values
    h = frequency_response(system, ["base"], out, [f0])["H"].values[:, 0, 0]
    steady = (1e-3 * h[None, :] * np.exp(2j * np.pi * f0 * t)[:, None]).imag  # response to the sine
    tail = t > 3.0  # transients decayed (slowest root ~ 0.1 s)
    scale = np.abs(steady[tail]).max(axis=0)
    assert np.max(np.abs(y[tail] - steady[tail]) / scale) < 1e-4


def test_time_response_free_decay_of_stroke():
    # a mass held by a Maxwell branch only, released with an initial stroke: the stroke relaxes at k/c
    p = PointRef("mass", (0.0, 0.0, 0.0))
    br = MaxwellBranch("b", p, None, 1e5, 1e3)
    model = Model((_mass(),), (SpringDamper("k", p, None, (0, 0, 1e5), (0, 0, 0)),), (PointForce("F", p),),
                  points={"mass": p}, branches=(br,))
    system = model.assemble()
    row = np.zeros(system.n)
    row[1] = 1.0
    out = OutputSet.stack([system.kinematic_output("stroke", "displacement", row)])
    t = np.arange(0.0, 0.2, 1e-4)
    x0 = np.array([0.0, 1e-3, 0.0])  # [q, stroke, q']
    y = time_response(system, out, t, np.zeros((t.size, 1)), x0=x0)["y"].values[:, 0]
    # compare with the exact solution of the state equations by the matrix exponential
    a = system.state_matrix()
    ref = np.array([(scipy.linalg.expm(a * ti) @ x0)[1] for ti in t[::200]])
    np.testing.assert_allclose(y[::200], ref, rtol=1e-9, atol=1e-15)


def test_maxwell_in_3d_chain_agrees_between_methods_and_static_carries_nothing():
    # a six-DOF box on four Zener mounts in three directions, a Maxwell yaw-damper-like branch at an angle
    body = Body("box", 300.0, np.diag([40.0, 60.0, 80.0]), ("x", "y", "z", "rx", "ry", "rz"))
    elements, branches = [], []
    for i, (x, y) in enumerate([(0.6, 0.4), (0.6, -0.4), (-0.6, 0.4), (-0.6, -0.4)]):
        p = PointRef("box", (x, y, -0.2))
        elements.append(SpringDamper(f"m{i}", p, None, (2e5, 2e5, 5e5), (0, 0, 0), input="base",
                                     group="mounts"))
        branches += maxwell_xyz(f"m{i}.b", p, None, (1e5, 1e5, 3e5), (300.0, 300.0, 900.0), input="base",
                                group="mounts")
    branches.append(MaxwellBranch("yaw", PointRef("box", (0.6, 0.5, 0.0)), None, 2e6, 4e3, (1.0, 0.2, 0.0)))
    model = Model((body,), tuple(elements), (PointForce("F", PointRef("box", (0.3, 0.0, 0.1)), (0, 1, 0.3)),),
                  (DisplacementInput("base", (0.3, 0.5, 0.8)),), points={"box": PointRef("box", (0, 0, 0))},
                  branches=tuple(branches))
    system = model.assemble()
    assert system.n == 6 + 13 and system.n_internal == 13
    out = system.output_set(["acceleration.y:box", "acceleration.z:box", "force.z:mounts", "velocity.x:box"])
    f = np.linspace(0.0, 80.0, 400)
    ds = frequency_response(system, None, out, f, method="modal")
    assert ds.attrs["method"] == "modal"
    hd = frequency_response(system, None, out, f, method="direct")["H"].values
    peak = np.abs(hd).max(axis=-1, keepdims=True)
    assert np.max(np.abs(ds["H"].values - hd) / peak) < 1e-8
    # gravity: the branches relax, the springs carry the weight: 300 g over four 5e5 N/m mounts
    defl = static_deflections(model)
    assert sum(d.force for d in defl) == pytest.approx(300.0 * 9.80665, rel=1e-9)
    assert defl[0].deflection == pytest.approx(300.0 * 9.80665 / 4 / 5e5, rel=1e-9)
    modes = modal_analysis(system)
    assert len(modes) == 6 and modes.data.attrs["overdamped_roots"] == 13
    assert np.all(modes.damping_ratio > 0)


def test_bad_branch_parameters():
    p = PointRef("mass", (0.0, 0.0, 0.0))
    with pytest.raises(ModelError, match="series stiffness"):
        MaxwellBranch("yaw", p, None, 0.0, 1e3)
    with pytest.raises(ModelError, match="damping"):
        MaxwellBranch("yaw", p, None, 1e6, 0.0)
    with pytest.raises(ModelError, match="direction"):
        MaxwellBranch("yaw", p, None, 1e6, 1e3, (0.0, 0.0, 0.0))
    with pytest.raises(ModelError, match="body 'nobody'"):
        Model((_mass(),), (), branches=(MaxwellBranch("b", PointRef("nobody", (0, 0, 0)), None, 1.0, 1.0),))
