"""``railvib design`` (text, JSON, chart, errors) and the report's design section."""

import json

import pytest

from railvib.cli.main import main


def test_design_json_and_chart(tmp_path, capsys):
    pytest.importorskip("matplotlib")
    chart = tmp_path / "chart.png"
    assert main(["design", "emu-trailer", "--unit", "transformer", "--max-static-deflection", "0.004",
                 "--avoid", "25", "--json", "--chart", str(chart)]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["unit"] == "transformer" and out["static_deflection"] <= 0.004 * (1 + 1e-9)
    assert out["stages"][0]["stiffness"] > 0 and out["chart"] == str(chart)
    assert chart.stat().st_size > 10_000
    assert sorted(p.name for p in tmp_path.iterdir()) == ["chart.png"]


def test_design_text_says_why(capsys):
    assert main(["design", "emu-trailer", "--unit", "transformer", "--set", "equipment.transformer.mass=2000"]) == 0
    text = capsys.readouterr().out
    assert "Den Hartog" in text and "paper" in text and "static deflection" in text and "N/m" in text


@pytest.mark.parametrize("args, match", [
    (["--unit", "pump"], "pump"),
    (["--unit", "transformer", "--max-static-deflection", "-1"], "max_static_deflection"),
    (["--unit", "transformer", "--avoid-margin", "2"], "avoid_margin"),
    (["--unit", "transformer", "--objective", "comfort"], "invalid choice"),
])
def test_design_errors(capsys, args, match):
    try:
        status = main(["design", "emu-trailer", *args])
    except SystemExit as exc:  # argparse's own usage errors
        status = exc.code
    assert status == 2
    err = capsys.readouterr().err
    assert err.startswith("railvib: error:") and match in err and err.count("\n") == 1


def test_report_section_has_every_unit(emu):
    pytest.importorskip("matplotlib")
    from railvib.report.design import section

    sec = section(emu)
    assert sec.key == "design" and not sec.warnings
    table = sec.paragraphs[1]
    assert table.count("<tr>") == 1 + 1 + 2  # header, transformer, cooling-unit's two stages
    assert set(sec.figures) == {"design-transformer", "design-cooling-unit"}
    fig = sec.figures["design-cooling-unit"]()
    assert len(fig.axes) == 2
    assert "design-cooling-unit-stage2" in sec.datasets
