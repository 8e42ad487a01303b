"""The carbody TOML file: shell defaults merged, beam tables, interface, reduction of a beam carbody."""

import numpy as np
import pytest

from railvib.carbody import beam as analytic
from railvib.errors import SpecError
from railvib.fe.carbody_file import parse_carbody, reduce_carbody
from railvib.fe.shell import CarbodyShellSpec

BEAM = {"type": "beam", "modes": 4, "beam": {"length": 25.0, "mass_per_length": 1520.0, "bending_stiffness": 4.5e9}}


def test_shell_keys_merge_with_the_built_in_carbody():
    body = parse_carbody({"shell": {"width": 3.0, "roof": {"nsm": 80.0}, "material": {"density": 2800.0}}})
    d = CarbodyShellSpec()
    assert body.spec.width == 3.0 and body.spec.length == d.length
    assert body.spec.roof.nsm == 80.0 and body.spec.roof.thickness == d.roof.thickness
    assert body.spec.material.density == 2800.0 and body.spec.material.youngs_modulus == d.material.youngs_modulus
    assert body.spec.openings == d.openings and len(body.interface.points) == 63


def test_uniform_beam_file_modes_match_analytic_and_reduce():
    body = parse_carbody(BEAM)
    _, data, share = body.modes()
    exact = analytic.natural_frequencies(1520.0 * 25, 25.0, 4.5e9, 4)
    assert np.allclose(data.frequencies_hz, exact, rtol=1e-5)
    assert list(data.labels) == ["1st vertical bending", "2nd vertical bending", "3rd vertical bending",
                                 "4th vertical bending"] and np.allclose(share[:, 0], 1)
    comp_g, red = reduce_carbody(body, "guyan")
    comp_cb, _ = reduce_carbody(body, "craig-bampton")
    assert red.n_nodes == 17 and list(red.labels) == list(data.labels)
    assert np.all(comp_g.error_percent <= 1e-9) and np.all(np.abs(comp_cb.error_percent) <= np.abs(comp_g.error_percent))
    assert np.all(comp_cb.mac_diagonal > 0.999)


def test_beam_per_element_values_and_point_masses():
    n = 10
    per = {**BEAM["beam"], "n_elements": n, "mass_per_length": [1520.0] * n,
           "point_masses": [{"x": 12.5, "mass": 3000.0}]}
    body = parse_carbody({"type": "beam", "beam": per, "modes": 2})
    f_loaded = body.modes()[1].frequencies_hz
    f_bare = parse_carbody({**BEAM, "modes": 2}).modes()[1].frequencies_hz
    assert f_loaded[0] < f_bare[0] and f_loaded[1] == pytest.approx(f_bare[1], rel=0.02)


@pytest.mark.parametrize("data, message", [
    ({"type": "beam", "beam": {"length": 25.0, "mass_per_length": 1.0}}, "beam.bending_stiffness: required"),
    ({**BEAM, "beam": {**BEAM["beam"], "bending_stiffness": -1.0}}, r"beam.bending_stiffness=-1: must be > 0"),
    ({**BEAM, "beam": {**BEAM["beam"], "point_masses": [{"x": 30.0, "mass": 1.0}]}},
     r"beam.point_masses\[0\].x=30 m: must lie on the beam"),
    ({**BEAM, "shell": {}}, "shell: a table for type 'shell' in a file of type='beam'"),
    ({"modes": 0}, "modes=0: expected an integer >= 1"),
    ({"damping_ratio": 1.5}, r"damping_ratio=1.5: must be in \[0, 1\)"),
    ({"interface": {"points": [[1.0, 2.0]]}}, r"interface.points: expected a non-empty list of \[x, y, z\]"),
    ({"interface": {"fixed_modes": -1}}, "interface.fixed_modes=-1"),
    ({"shell": {"material": {"youngs_modulus": 0.0}}}, "youngs_modulus=0"),
])
def test_bad_files(data, message):
    with pytest.raises(SpecError, match=message):
        parse_carbody(data, "c.toml")


def test_too_many_modes_for_the_interface():
    body = parse_carbody({**BEAM, "interface": {"points": [[0.0, 0, 0], [12.5, 0, 0], [25.0, 0, 0]]}})
    with pytest.raises(SpecError, match="has only 1 elastic modes"):
        reduce_carbody(body, "guyan")
    with pytest.raises(SpecError, match="--method 'ritz'"):
        reduce_carbody(body, "ritz")
