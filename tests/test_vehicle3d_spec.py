"""3D vehicle files: loading, defaults, the vertical view, and the bad-input list of issue 8."""

import pytest

from railvib.cli.main import main
from railvib.errors import AnalysisError, ModelError, SpecError
from railvib.models.vehicle3d import vehicle3d
from railvib.spec import load_vehicle, with_value
from railvib.spec.schema import from_mapping, to_mapping
from railvib.spec.vehicle import VehicleSpec
from railvib.spec.vehicle3d import GRAVITY, Vehicle3DSpec


@pytest.fixture(scope="module")
def crh():
    return load_vehicle("crh380a")


def test_vertical_files_stay_vertical_and_3d_presets_load(crh):
    assert type(load_vehicle("emu-trailer")) is VehicleSpec
    assert isinstance(crh, Vehicle3DSpec)
    assert isinstance(load_vehicle("manchester-like"), Vehicle3DSpec)
    assert "NOT the benchmark" in load_vehicle("manchester-like").description
    # the vertical keys keep their meaning: per axle and per bogie, halved per box and per air spring
    assert crh.primary.stiffness == pytest.approx(2 * 1.176e6)
    assert crh.secondary.stiffness == pytest.approx(2 * 260e3)
    # a round trip through plain data gives the same spec type and values
    again = from_mapping(Vehicle3DSpec, to_mapping(crh))
    assert again == crh


def test_axle_loads_balance_the_weight(crh):
    loads = crh.axle_loads()
    assert sum(loads) == pytest.approx(GRAVITY * crh.total_mass(), rel=1e-12)
    assert crh.total_mass() == pytest.approx(40840 + 2 * 2280 + 4 * 1901.8)


def test_wheel_load_that_does_not_balance(crh):
    with pytest.raises(SpecError, match=r"wheelsets\.axle_load=.*weighs .* kN \(-.* kN, -"):
        with_value(crh, "wheelsets.axle_load", 100e3)
    w = GRAVITY * crh.total_mass() / 4
    assert with_value(crh, "wheelsets.axle_load", w).axle_loads() == (w,) * 4


@pytest.mark.parametrize(("path", "value", "match"), [
    ("wheelsets.conicity", 0.0, r"wheelsets\.conicity=0: must be > 0"),
    ("wheelsets.conicity", -0.1, r"wheelsets\.conicity=-0.1: must be > 0"),
    ("yaw_dampers.series_stiffness", 0.0, r"yaw_dampers\.series_stiffness=0 N/m: must be > 0"),
    ("yaw_dampers.lateral_half_spacing", 2.0, r"yaw_dampers\.lateral_half_spacing=2 m: the point lies outside the carbody"),
    ("lateral_dampers.offset", 2.5, r"lateral_dampers\.offset=2.5 m: the point lies outside the bogie frame"),
    ("primary3d.lateral_half_spacing", 1.6, r"outside the bogie frame"),
])
def test_bad_input_is_one_line_spec_error(crh, path, value, match):
    with pytest.raises(SpecError, match=match) as info:
        with_value(crh, path, value)
    assert "\n" not in info.value.message


def test_speed_must_be_positive(crh):
    v = vehicle3d(crh)
    for speed in (0.0, -10.0, float("nan")):
        with pytest.raises(AnalysisError, match="speed"):
            v.system(speed)


def test_vertical_spec_is_not_a_3d_vehicle():
    with pytest.raises(ModelError, match="vertical vehicle"):
        vehicle3d(load_vehicle("emu-trailer"))


@pytest.mark.parametrize("argv", [
    ["stability", "crh380a", "--set", "wheelsets.conicity=0", "--speeds", "100:200:50"],
    ["stability", "crh380a", "--set", "yaw_dampers.series_stiffness=0", "--speeds", "100:200:50"],
    ["stability", "crh380a", "--set", "wheelsets.axle_load=100000", "--speeds", "100:200:50"],
    ["stability", "crh380a", "--set", "yaw_dampers.lateral_half_spacing=2.0", "--speeds", "100:200:50"],
    ["stability", "crh380a", "--speeds", "0:100:10"],
    ["modes", "crh380a", "--speed", "0"],
    ["modes", "crh380a", "--speed", "-50"],
])
def test_cli_bad_input_exit_2(argv, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("railvib: error: ") and "\n" not in err


def test_fe_modes_of_a_3d_vehicle_come_from_carbody3d(crh):
    with pytest.raises(SpecError, match=r"carbody\.modes='shell': the 3D model takes FE carbody modes"):
        with_value(crh, "carbody.modes", "shell")
