"""The report section of a 3D vehicle."""

import pytest

from railvib.errors import ModelError
from railvib.io.netcdf import save_dataset
from railvib.report.vehicle3d import section
from railvib.spec import load_vehicle, with_value


def test_section_of_a_3d_vehicle(tmp_path):
    spec = with_value(load_vehicle("manchester-like"), "design_speed", 300.0)
    sec = section(spec)
    text = " ".join(sec.paragraphs)
    assert "critical speed" in text and "Sperling lateral" in text and "wheelset" in text
    assert any("below 1.1 x the design speed" in w for w in sec.warnings)
    fig = sec.figures["root_locus"]()
    fig.savefig(tmp_path / "locus.png")
    for name, ds in sec.datasets.items():
        save_dataset(ds, tmp_path / f"{name}.nc")
    assert (tmp_path / "stability.nc").stat().st_size > 0


def test_section_needs_a_3d_vehicle():
    with pytest.raises(ModelError, match="3D vehicle"):
        section(load_vehicle("emu-trailer"))
