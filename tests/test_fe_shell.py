"""Box shell carbody: mesh, mass, free-free modes and their families, Guyan/CB on the shell."""

from dataclasses import replace

import numpy as np
import pytest

from railvib.errors import SpecError
from railvib.fe.mode_labels import mode_families, ordinal_labels
from railvib.fe.reduction import compare_modes, craig_bampton, guyan, map_points, reduced_modes
from railvib.fe.shell import CarbodyShellSpec, Opening, carbody_shell

SPEC = replace(CarbodyShellSpec(), element_size=0.6)


@pytest.fixture(scope="module")
def body():
    return carbody_shell(SPEC)


@pytest.fixture(scope="module")
def modes(body):
    return body.modes(10)


def floor_points(xs, ys):
    return np.array([[x, y, 0.0] for x in xs for y in ys])


def test_mesh_and_mass(body):
    s = SPEC
    assert np.array_equal(np.unique(body.quads), np.arange(body.model.n_nodes))  # no orphan nodes
    opening_area = sum((o.x_end - o.x_start) * (o.z_top - o.z_bottom) for o in s.openings)
    areas = {"floor": s.length * s.width, "roof": s.length * s.width,
             "side_walls": 2 * s.length * s.height - opening_area, "end_walls": 2 * s.width * s.height}
    rho = s.material.density
    expected = sum(a * (rho * getattr(s, p).thickness + getattr(s, p).nsm) for p, a in areas.items())
    assert body.total_mass == pytest.approx(expected, rel=1e-9)
    assert 30e3 < body.total_mass < 40e3


def test_free_free_modes_and_families(body, modes):
    f = modes.frequencies_hz
    assert modes.rigid_frequencies_hz.size == 6 and np.all(modes.rigid_frequencies_hz < 0.05)
    phi = modes.vectors
    assert np.allclose(phi.T @ (body.model.mass @ phi), np.eye(f.size), atol=1e-8)
    fam = list(body.families(modes))
    assert set(fam[:4]) == {"vertical bending", "rhombus", "lateral bending", "torsion"}
    assert 9.0 <= f[fam.index("vertical bending")] <= 13.0
    data = body.modal_data(modes, floor_points([3.75, 21.25], [-1.0, 1.0]))
    assert data.shapes.shape == (4, 3, 10) and data.labels[fam.index("torsion")] == "1st torsion"


def test_families_of_template_fields():
    x, y, z = np.meshgrid(np.linspace(0, 25, 11), [-1.5, 0, 1.5], [0.0, 1.35, 2.7], indexing="ij")
    xyz = np.column_stack([x.ravel(), y.ravel(), z.ravel()])
    keep = (np.abs(xyz[:, 1]) == 1.5) | (xyz[:, 2] != 1.35)  # a box section: drop the centre
    xyz = xyz[keep]
    X, Y, Z = xyz[:, 0], xyz[:, 1], xyz[:, 2] - 1.35
    bend = np.cos(np.pi * X / 25)
    zero = 0 * X
    fields = {"vertical bending": (zero, zero, bend), "lateral bending": (zero, bend, zero),
              "torsion": (zero, -Z * bend, Y * bend), "rhombus": (zero, Z * bend, Y * bend),
              "breathing": (zero, Y * bend, -Z * bend)}
    shapes = np.stack([np.column_stack(v) for v in fields.values()], axis=2)
    assert list(mode_families(xyz, shapes, np.ones(len(xyz)))) == list(fields)
    assert list(ordinal_labels(["torsion", "torsion", "rhombus"])) == ["1st torsion", "2nd torsion", "1st rhombus"]


def test_guyan_and_craig_bampton_on_the_shell(body, modes):
    original = body.modal_data(modes)
    small = map_points(body.model, floor_points([3.75, 12.5, 21.25], [-1.0, 1.0]))
    big = map_points(body.model, np.vstack([floor_points(np.linspace(0.6, 24.4, 9), [-1.2, 0.0, 1.2]),
                                            [[x, y, 2.7] for x in (3.6, 12.6, 21.6) for y in (-1.2, 1.2)]]))
    err = {}
    for name, red in {"guyan small": guyan(body.model, small), "guyan big": guyan(body.model, big),
                      "cb small": craig_bampton(body.model, small, 20)}.items():
        comp = compare_modes(original, reduced_modes(red), 6)
        assert np.all(comp.reduced_hz >= comp.original_hz * (1 - 1e-9)), name  # Rayleigh-Ritz
        err[name] = np.abs(comp.error_percent)
    assert np.all(err["guyan big"] < err["guyan small"])
    assert np.all(err["cb small"] < err["guyan small"])
    comp = compare_modes(original, reduced_modes(craig_bampton(body.model, big, 20)), 4)
    assert np.all(comp.mac_diagonal > 0.95) and np.max(np.abs(comp.error_percent)) < 2.0


def test_errors(body):
    with pytest.raises(SpecError, match=r"interface point 0 at \[12\.5, 0\.0, 1\.3\] m is 1\.3\d\d m from"):
        map_points(body.model, [[12.5, 0.0, 1.3]])
    with pytest.raises(SpecError, match="opening"):
        CarbodyShellSpec(openings=(Opening("left", 24.0, 26.0, 1.0, 2.0),))
    with pytest.raises(SpecError, match="wall='top'"):
        Opening("top", 1.0, 2.0, 1.0, 2.0)
