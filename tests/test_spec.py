"""Vehicle files: the issue's file loads as written; every bad input is a clear one-line error."""

import dataclasses
import pickle
from importlib import resources

import pytest

from railvib.errors import RailvibError, SpecError
from railvib.spec import get_value, load_vehicle, parse_vehicle, preset_names, with_value

EMU = resources.files("railvib.spec.presets").joinpath("emu-trailer.toml").read_text()


def test_file_loads_as_written(tmp_path):
    p = tmp_path / "v.toml"
    p.write_text(EMU)
    spec = load_vehicle(p)
    assert spec.carbody.mass == 38000.0 and spec.carbody.flexible_modes == 4
    assert spec.unit("cooling-unit").frame.mount_stiffness == 1.0e6
    assert spec.unit("cooling-unit").frame_spacing == 1.0
    assert spec.design_speed == 300.0
    with pytest.raises(dataclasses.FrozenInstanceError):
        spec.carbody.mass = 1.0  # frozen


def test_presets_listed():
    names = preset_names()
    for n in ("emu-trailer", "paper-500kg", "paper-two-stage"):
        assert n in names
    for n in names:
        assert load_vehicle(n).description


def test_replace_makes_validated_variants(emu):
    v = with_value(emu, "equipment.transformer.mount_stiffness", 1e5)
    assert v.unit("transformer").mount_stiffness == 1e5
    assert emu.unit("transformer").mount_stiffness == 4e6
    assert get_value(v, "equipment[1].frame.mass") == 20.0
    with pytest.raises(SpecError, match=r"equipment\[0\]\.mass=-1 kg: must be > 0"):
        with_value(emu, "equipment.transformer.mass", -1.0)
    with pytest.raises(SpecError, match="did you mean 'mount_stiffness'"):
        with_value(emu, "equipment.transformer.mount_stifness", 1.0)
    with pytest.raises(SpecError, match="no item 'transformr'.*did you mean 'transformer'"):
        with_value(emu, "equipment.transformr.mass", 1.0)
    assert emu.replace(design_speed=250.0).design_speed == 250.0


def bad(old, new, count=1):
    assert old in EMU, old
    return EMU.replace(old, new, count)


CASES = [
    (bad("mass = 38000.0 ", "mas = 38000.0 "), r"carbody\.mas: unknown key; did you mean 'mass'\?"),
    (bad("length = 25.0 ", ""), r"carbody\.length: required key is missing"),
    (bad("mass = 38000.0", 'mass = "heavy"'), r"carbody\.mass='heavy': expected a number in kg"),
    (bad("mass = 38000.0", "mass = nan"), r"carbody\.mass=nan: expected a finite number"),
    (bad("mass = 38000.0", "mass = inf"), r"carbody\.mass=inf: expected a finite number"),
    (bad("mass = 38000.0", "mass = 0.0"), r"carbody\.mass=0 kg: must be > 0"),
    (bad("pitch_inertia = 1.7e6", "pitch_inertia = -1.0"), r"carbody\.pitch_inertia=-1 kg m\^2: must be > 0"),
    (bad("bending_stiffness = 4.5e9", "bending_stiffness = 0"), r"carbody\.bending_stiffness=0 N m\^2: must be > 0"),
    (bad("stiffness = 0.8e6", "stiffness = -5.0"), r"secondary\.stiffness=-5 N/m: must be > 0"),
    (bad("damping = 40.0e3 ", "damping = -1.0 "), r"secondary\.damping=-1 N s/m: must be >= 0"),
    (bad("position = 12.5", "position = 30.0"), r"equipment\[0\]\.position=30 m: must lie on the carbody"),
    (bad("position = 18.0", "position = 24.8"), r"equipment\[1\]\.mount_spacing=1 m: mount points at 24.3 and 25.3 m"),
    (bad('name = "cooling-unit"', 'name = "transformer"'), r"equipment\[1\]\.name='transformer': already used"),
    (bad("flexible_modes = 4", "flexible_modes = -1"), r"carbody\.flexible_modes=-1: expected an integer from 0 to 50"),
    (bad("flexible_modes = 4", "flexible_modes = 51"), r"carbody\.flexible_modes=51: expected an integer from 0 to 50"),
    (bad("flexible_modes = 4", "flexible_modes = 2.5"), r"carbody\.flexible_modes=2\.5: expected an integer"),
    (bad("  mass = 20.0", "  mass = -20.0"), r"equipment\[1\]\.frame\.mass=-20 kg: must be > 0"),
    (bad("dynamic_stiffness_ratio = 1.0", "dynamic_stiffness_ratio = 0.5"),
     r"equipment\[0\]\.dynamic_stiffness_ratio=0\.5: must be >= 1"),
    (bad("centre_half_distance = 8.75", "centre_half_distance = 13.0"), r"bogies\.centre_half_distance=13 m: must be < length/2"),
    (bad("[primary]", "[primry]"), r"primry: unknown key; did you mean 'primary'\?"),
    (EMU + "\nfoo = [", r"not valid TOML"),
]


@pytest.mark.parametrize("text, message", CASES)
def test_bad_input(text, message):
    with pytest.raises(SpecError, match=message) as info:
        parse_vehicle(text)
    assert "\n" not in str(info.value)
    assert isinstance(info.value, ValueError) and isinstance(info.value, RailvibError)


def test_errors_pickle():
    err = SpecError("carbody.mass=-1 kg: must be > 0")
    back = pickle.loads(pickle.dumps(err))
    assert type(back) is SpecError and str(back) == str(err)


def test_missing_file_and_unknown_preset(tmp_path):
    with pytest.raises(SpecError, match="does not exist"):
        load_vehicle(tmp_path / "nope.toml")
    with pytest.raises(SpecError, match="neither a file nor a preset; did you mean 'emu-trailer'"):
        load_vehicle("emu-trailr")


def test_both_damping_keys_rejected():
    with pytest.raises(SpecError, match="give either modal_damping_ratio or structural_damping"):
        parse_vehicle(bad("modal_damping_ratio = 0.02", "modal_damping_ratio = 0.02\nstructural_damping = 1e6"))
