"""The reduced shell carbody in the 3D vehicle (carbody3d.flexibility = 'shell'), on a coarse mesh."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg

from railvib.analysis.modes import modal_analysis
from railvib.errors import SpecError
from railvib.fe.reduction import guyan
from railvib.models.carbody_shell3d import (
    OffsetShapes,
    interface_rows,
    reduced_shell,
    shell_mesh,
    shell_rigid_properties,
)
from railvib.models.vehicle3d import vehicle3d
from railvib.spec import load_vehicle, with_values

COARSE = {"carbody3d.flexibility": "shell", "carbody3d.shell_element_size": 1.25, "carbody3d.shell_stations": 5,
          "carbody3d.shell_modes": 6}


@pytest.fixture(scope="module")
def spec():
    return with_values(load_vehicle("paper-3d"), COARSE)


def _rigid(spec):
    return with_values(spec, {"carbody3d.flexibility": "beam", "carbody.flexible_modes": 0,
                              "carbody3d.lateral_modes": 0, "carbody3d.torsion_modes": 0})


def test_without_flexible_modes_the_shell_vehicle_is_the_rigid_one(spec):
    v = 250 / 3.6
    shell, rigid = vehicle3d(spec), vehicle3d(_rigid(spec))
    keep = [i for i, d in enumerate(shell.dofs) if not d.startswith("carbody.q")]
    assert [shell.dofs[i] for i in keep] == list(rigid.dofs)
    assert sum(d.startswith("carbody.q") for d in shell.dofs) == 6
    for a, b in ((shell.m, rigid.m), (shell.damping(v), rigid.damping(v)), (shell.k, rigid.k)):
        np.testing.assert_allclose(a[np.ix_(keep, keep)], b, rtol=0, atol=1e-8 * np.abs(b).max())
    for a, b in ((shell.b0, rigid.b0), (shell.b1, rigid.b1)):
        np.testing.assert_allclose(a[keep], b, rtol=0, atol=1e-8 * np.abs(b).max())


def test_soft_suspension_gives_the_reduced_free_free_frequencies(spec):
    soft = spec.replace(traction_rods=None, yaw_dampers=None, lateral_dampers=None, anti_roll_bar=None,
                        lateral_stops=None, bump_stops=None, equipment=())
    soft = with_values(soft, {"secondary.stiffness": 1.0, "secondary.damping": 0.0, "gravity_stiffness": False,
                              "secondary3d.longitudinal_stiffness": 1.0, "secondary3d.lateral_stiffness": 1.0,
                              "secondary3d.longitudinal_damping": 0.0, "secondary3d.lateral_damping": 0.0})
    rs = reduced_shell(soft)
    modes = modal_analysis(vehicle3d(soft).system(250 / 3.6))
    for f, label in zip(rs.frequencies_hz, rs.labels):
        found = modes.frequency_hz[modes.find(f"carbody {label}")]
        assert found == pytest.approx(f, rel=5e-3), label
    assert rs.frequencies_hz[0] > 9.0 and "vertical bending" in " ".join(rs.labels[:3])


def test_rotations_are_rigid_rotations_and_the_offset_rule_is_exact_for_them(spec):
    sc = shell_mesh(spec)
    rows, _ = interface_rows(spec, sc)
    red = guyan(sc.model, rows, rotations=True)
    xyz = sc.model.node_xyz[rows]
    c = xyz.mean(axis=0)
    omega, trans = np.array([1e-3, -2e-3, 0.5e-3]), np.array([1e-3, 2e-3, -1e-3])
    u = trans + np.cross(omega, xyz - c)
    vec = np.zeros(red.n_boundary)
    vec[red.layout.ravel()] = u.ravel()
    vec[red.rotation_layout.ravel()] = np.tile(omega, rows.size)
    # the FE rotations are the global rotation vector: the rigid motion stores no energy
    assert abs(vec @ red.stiffness @ vec) < 1e-12 * np.abs(red.stiffness).max() * (vec @ vec)
    # the rigid modes of the reduced model are such motions too (translations fit exactly by t + w x r)
    _, phi = scipy.linalg.eigh(red.stiffness, red.mass)
    for j in range(6):
        uj, thj = phi[red.layout, j], phi[red.rotation_layout, j]
        w = thj.mean(axis=0)
        np.testing.assert_allclose(thj, np.broadcast_to(w, thj.shape), atol=1e-7 * np.abs(phi[:, j]).max())
        np.testing.assert_allclose(uj - np.cross(w, xyz - c), np.broadcast_to((uj - np.cross(w, xyz - c)).mean(axis=0),
                                                                                uj.shape), atol=1e-7 * np.abs(uj).max())
    # a point 0.35 m below a floor node and off it by 0.2 m moves exactly with the rigid body
    shapes = OffsetShapes(xyz, u[:, :, None], np.broadcast_to(omega, xyz.shape)[:, :, None], c)
    node = xyz[np.argmin(xyz[:, 2] + np.abs(xyz[:, 0] - 5.0))]
    p = node + np.array([0.2, -0.1, -0.35])
    r = (p - c) * np.array([-1.0, 1.0, 1.0])  # body frame offset from the reference point
    exact = trans + np.cross(omega, p - c)
    np.testing.assert_allclose(shapes(r)[:, 0] * np.array([-1.0, 1.0, 1.0]), exact, rtol=1e-12, atol=1e-15)
    # without the rotations the error is the neglected theta x r, here |w x (p - node)|
    plain = OffsetShapes(xyz, u[:, :, None], None, c)
    err = np.linalg.norm(plain(r)[:, 0] * np.array([-1.0, 1.0, 1.0]) - exact)
    assert err == pytest.approx(np.linalg.norm(np.cross(omega, p - node)), rel=1e-9)


def test_rigid_properties_and_translation_only_option(spec):
    rp = shell_rigid_properties(spec)
    assert rp["mass"] == pytest.approx(34846.754, rel=1e-6)
    assert rp["cg_x"] == pytest.approx(spec.carbody.length / 2, abs=0.01)
    plain = reduced_shell(with_values(spec, {"carbody3d.shell_rotations": False}))
    full = reduced_shell(spec)
    assert plain.theta is None and full.theta.shape == full.u.shape
    # more boundary DOFs (the rotations) can only lower the Rayleigh-Ritz frequencies
    assert np.all(full.frequencies_hz <= plain.frequencies_hz * (1 + 1e-9))


@pytest.mark.parametrize("key, value, text", [
    ("carbody3d.shell_reduction", "modal", "shell_reduction"),
    ("carbody3d.shell_points", [1.0, 2.0, 3.0], "shell_points has 3 values"),
    ("carbody3d.shell_modes", 0, "shell_modes=0"),
])
def test_bad_keys(spec, key, value, text):
    with pytest.raises(SpecError, match=text):
        with_values(spec, {key: value})


def test_point_far_from_the_shell(spec):
    far = with_values(spec, {"carbody3d.shell_tolerance": 0.2})
    with pytest.raises(SpecError, match="shell_tolerance=0.2: the .* point"):
        vehicle3d(far)
