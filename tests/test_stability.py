"""Stability against speed: Wickens' restrained wheelset through the stability sweep, the full vehicle's
critical speed and how it moves with conicity, yaw damping and primary yaw stiffness."""

import json
import math

import numpy as np
import pytest

from railvib.analysis.stability import parse_speeds, stability
from railvib.cli.main import main
from railvib.contact import CreepCoefficients, WheelsetContact
from railvib.core.system import LinearSystem
from railvib.errors import AnalysisError
from railvib.models.vehicle3d import vehicle3d
from railvib.spec import load_vehicle, with_values


class _Restrained:
    """Wickens' basic model: one wheelset (y, ψ) on springs k_y, k_ψ to a frame moving at V."""

    def __init__(self, m=1800.0, inertia=1000.0, ky=5e6, kpsi=5e6, lam=0.15):
        self.ws = WheelsetContact(CreepCoefficients(1e7, 1e7, 0.0, 0.0), lam, 0.43, 0.7465, spin=False,
                                  gyroscopic=False)
        self.m, self.k = np.diag([m, inertia]), self.ws.stiffness() + np.diag([ky, kpsi])

    def system(self, speed):
        z = np.zeros((2, 0))
        return LinearSystem(("ws.y", "ws.rz"), ("ws", "ws"), ("lateral", "yaw"), self.m, self.ws.damping(speed),
                            self.k, (), z, z, bodies=("ws",))


def test_wickens_critical_speed_through_the_sweep():
    st = stability(_Restrained(), np.arange(50.0, 601.0, 50.0))
    assert st.critical_speed_kmh / 3.6 == pytest.approx(92.1943, abs=1e-3)
    assert st.hunting_frequency_hz == pytest.approx(9.923, abs=1e-3)
    assert st.mode.startswith("ws ")
    zeta = st.data["least_damping_ratio"]
    assert float(zeta.sel(speed_kmh=300.0)) > 0 > float(zeta.sel(speed_kmh=350.0))


def test_stable_everywhere_when_the_denominator_is_negative():
    """Manchester-like restraint (k_y 7.77 MN/m, k_ψ 62.8 MN m/rad): stable at all speeds."""
    st = stability(_Restrained(ky=7.77e6, kpsi=62.8e6), np.arange(100.0, 3001.0, 100.0))
    assert st.critical_speed_kmh is None
    assert np.all(st.data["least_damping_ratio"].values > 0)


@pytest.fixture(scope="module")
def crh():
    # softer yaw dampers, a worn-wheel conicity and half the primary k_x bring the crossing into a short sweep
    return with_values(load_vehicle("crh380a"), {"wheelsets.conicity": 0.3, "yaw_dampers.damping": 245e3,
                                                 "primary3d.longitudinal_stiffness": 7.35e6})


SPEEDS = np.arange(200.0, 1001.0, 40.0)


def _critical(spec):
    st = stability(vehicle3d(spec), SPEEDS)
    assert st.critical_speed_kmh is not None
    return st


def test_vehicle_critical_speed_is_a_zero_crossing(crh):
    st = _critical(crh)
    vc = st.critical_speed_kmh
    v = vehicle3d(crh)
    from railvib.analysis.stability import least_damping_ratio

    assert least_damping_ratio(v, (vc - 1.0) / 3.6) > 0 > least_damping_ratio(v, (vc + 1.0) / 3.6)
    assert 2.0 < st.hunting_frequency_hz < 15.0
    assert st.mode.split()[0].startswith(("bogie", "wheelset"))


def test_critical_speed_rises_when_conicity_falls_and_yaw_restraint_rises(crh):
    """Primary yaw stiffness 2 k_x b² per axle: below its optimum (here near the preset's 14.7 MN/m per
    box; beyond it the bogie frame's own hunting takes over) a stiffer primary raises the critical speed."""
    base = _critical(crh).critical_speed_kmh
    lower_conicity = _critical(with_values(crh, {"wheelsets.conicity": 0.2})).critical_speed_kmh
    more_yaw_damping = _critical(with_values(crh, {"yaw_dampers.damping": 490e3})).critical_speed_kmh
    stiffer_primary_yaw = _critical(with_values(crh, {"primary3d.longitudinal_stiffness": 14.7e6})).critical_speed_kmh
    assert lower_conicity > 1.05 * base
    assert more_yaw_damping > 1.02 * base
    assert stiffer_primary_yaw > 1.2 * base


def test_parse_speeds():
    np.testing.assert_allclose(parse_speeds("50:600:10"), np.arange(50, 601, 10))
    np.testing.assert_allclose(parse_speeds("100,300,200"), [100, 200, 300])
    for bad in ("0:100:10", "100:50:10", "a:b", "100:200:0"):
        with pytest.raises(AnalysisError, match="--speeds"):
            parse_speeds(bad)


def test_cli_stability_json_and_plot(tmp_path, capsys):
    plot = tmp_path / "locus.png"
    assert main(["stability", "crh380a", "--set", "wheelsets.conicity=0.3", "--set", "yaw_dampers.damping=245e3",
                 "--speeds", "300:700:100", "--json", "--plot", str(plot), "-o", str(tmp_path / "st.nc")]) == 0
    out = json.loads(capsys.readouterr().out)
    assert set(out) == {"critical_speed_kmh", "speeds_kmh", "least_damping_ratio", "hunting_frequency_hz", "mode"}
    assert out["speeds_kmh"] == [300.0, 400.0, 500.0, 600.0, 700.0]
    assert 400 < out["critical_speed_kmh"] < 700 and math.isfinite(out["hunting_frequency_hz"])
    assert plot.stat().st_size > 1000


def test_cli_modes_3d_at_speed(capsys):
    assert main(["modes", "crh380a", "--speed", "300", "--json"]) == 0
    modes = json.loads(capsys.readouterr().out)["modes"]
    keys = set(modes[0]["energy"])
    assert {"carbody", "bogie1", "bogie2", "wheelset1", "wheelset2", "wheelset3", "wheelset4"} <= keys
    labels = [m["label"] for m in modes]
    assert "carbody torsion 1" in labels and "carbody lateral bending 1" in labels


def test_stable_vehicle_reports_a_running_gear_mode_not_a_carbody_structural_mode():
    from railvib.analysis.stability import eigen, least_damped, stability
    from railvib.models.vehicle3d import vehicle3d
    from railvib.spec import load_vehicle

    v = vehicle3d(load_vehicle("crh380a"))
    st = stability(v, [300.0])
    assert st.critical_speed_kmh is None
    assert st.mode.startswith(("bogie", "wheelset")), st.mode
    # without the running-gear preference the least damped lateral root is a carbody mode with less damping
    lam, share, gear = eigen(v, 300 / 3.6)
    i_any, i_gear = least_damped(lam, share), least_damped(lam, share, gear)
    z = lambda i: -lam[i].real / abs(lam[i])
    assert z(i_any) <= z(i_gear) and gear[i_gear] > 0.5
