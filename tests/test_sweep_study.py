"""Study files: what runs, and one-line errors for what cannot."""

import numpy as np
import pytest

from railvib.errors import ModelError, SpecError
from railvib.sweep import load_study, make_plan, parse_study

ISSUE_STUDY = '''vehicle = "emu-trailer"
[vary]
"equipment.transformer.mount_stiffness" = { logspace = [5.0, 7.5, 26] }
"equipment.transformer.mass" = [500.0, 4000.0]
[[metric]]
name = "carbody_peak"
kind = "frf_peak"
input = "force:transformer"
output = "acceleration:carbody@12.5"
band = [0.5, 100.0]
[[metric]]
name = "first_bending_hz"
kind = "mode_frequency"
mode = "carbody bending 1"
'''

MODE = '[[metric]]\nname = "f"\nkind = "mode_frequency"\nmode = "carbody bending 1"\n'


def test_issue_study_parses():
    st = parse_study(ISSUE_STUDY)
    assert st.keys == ("equipment.transformer.mount_stiffness", "equipment.transformer.mass")
    assert st.shape == (26, 2) and st.dims == st.keys
    np.testing.assert_allclose(st.values[0][[0, -1]], [1e5, 10**7.5])
    pts = st.points(3, 5)  # C order: the last key varies fastest
    np.testing.assert_allclose(pts, [[st.values[0][1], 4000.0], [st.values[0][2], 500.0]])


def test_vehicle_file_relative_to_study(tmp_path):
    import shutil
    from pathlib import Path

    from railvib.spec import load_vehicle
    from railvib.spec.presets import __file__ as presets_init

    src = Path(presets_init).parent / "paper-500kg.toml"
    (tmp_path / "cars").mkdir()
    shutil.copy(src, tmp_path / "cars" / "v.toml")
    unit = load_vehicle(str(src)).equipment[0].name
    (tmp_path / "s.toml").write_text(f'vehicle = "cars/v.toml"\n[vary]\n"equipment.{unit}.mass" = [400.0]\n{MODE}')
    assert load_study(tmp_path / "s.toml").size == 1


@pytest.mark.parametrize("text, match", [
    ('vehicle = "emu-trailer"\n[vary]\n"equipment.transformer.mount_stifness" = [1e6]\n' + MODE, "mount_stiffness"),
    ('vehicle = "emu-trailer"\n[vary]\n"equipment.transformr.mass" = [1e3]\n' + MODE, "transformer"),
    ('vehicle = "emu-trailer"\n[vary]\n"equipment.transformer.name" = [1.0]\n' + MODE, "not a number"),
    ('vehicle = "emu-trailer"\n[vary]\n"carbody.mass" = { linspace = [1, 2] }\n' + MODE, "start, stop, count"),
    ('vehicle = "emu-trailer"\n[vary]\n"carbody.mass" = []\n' + MODE, "non-empty list"),
    ('vehicle = "emu-trailer"\ncombine = "zip"\n[vary]\n"carbody.mass" = [1.0, 2.0]\n"carbody.length" = [25.0]\n'
     + MODE, "one length"),
    ('vehicle = "emu-trailer"\ncombine = "outer"\n[vary]\n"carbody.mass" = [1.0]\n' + MODE, "product"),
    ('vehicle = "emu-trailer"\n[vary]\n"carbody.mass" = [1.0]\n[[metric]]\nname = "x"\nkind = "frf_peek"\n', "frf_peak"),
    ('vehicle = "emu-trailer"\n[vary]\n"carbody.mass" = [1.0]\n', "metric"),
    ('vehicle = "emu-trailer"\nvary = 3\n' + MODE, "vary"),
    ('vehicle = "emu-trailer"\nbatchsize = 3\n[vary]\n"carbody.mass" = [1.0]\n' + MODE, "batch_size"),
    ('vehicle = "emu-trailer"\n[vary]\n"carbody.mass" = [1.0]\n' + MODE + MODE, "already used"),
    (('vehicle = "emu-trailer"\n[vary]\n"carbody.mass" = [1.0]\n[[metric]]\nname = "p"\nkind = "frf_peak"\n'
     'input = "force:transformer"\noutput = "acceleration:carbody"\nband = [10.0, 1.0]\n'), "f_lo < f_hi"),
    ('vehicle = "no-such-car"\n[vary]\n"carbody.mass" = [1.0]\n' + MODE, "no-such-car"),
])
def test_bad_study_is_a_one_line_spec_error(text, match):
    with pytest.raises(SpecError, match=match) as err:
        parse_study(text)
    assert "\n" not in err.value.message


@pytest.mark.parametrize("metric, match", [
    ('kind = "mode_frequency"\nmode = "carbody bendng 1"', "carbody bending 1"),
    ('kind = "frf_peak"\ninput = "force:transformer"\noutput = "acceleration:carbdy@3"\nband = [1.0, 2.0]', "carbody"),
    ('kind = "frf_peak"\ninput = "force:transformor"\noutput = "acceleration:carbody@3"\nband = [1.0, 2.0]', "transformer"),
    ('kind = "frf_rms"\ninput = "force:transformer"\noutput = "acceleration:carbody@30"\nband = [1.0, 2.0]', "0 to 25"),
    ('kind = "static_deflection"\nunit = "transformer"\nstage = 2', "single-stage"),
    ('kind = "unbalance_response"\nunit = "pump"\nU = 0.02\nfrequency = 25.0\noutput = "acceleration:carbody@3"', "pump"),
])
def test_unknown_mode_or_point_fails_before_running(metric, match):
    st = parse_study(f'vehicle = "emu-trailer"\n[vary]\n"carbody.mass" = [4e4]\n[[metric]]\nname = "m"\n{metric}\n')
    with pytest.raises((ModelError, SpecError), match=match) as err:
        make_plan(st)
    assert "\n" not in err.value.message
