"""The user guide's Python examples run, in order, in one namespace (docs/guide.md cannot drift from the code)."""

from __future__ import annotations

import re
from pathlib import Path

GUIDE = Path(__file__).resolve().parents[1] / "docs" / "guide.md"
BLOCK = re.compile(r"^```python\n(.*?)^```", re.DOTALL | re.MULTILINE)


def guide_blocks() -> list[str]:
    """The guide's ```python blocks, in the order they appear."""
    return BLOCK.findall(GUIDE.read_text(encoding="utf-8"))


def test_guide_has_examples_for_every_section():
    text = GUIDE.read_text(encoding="utf-8")
    sections = re.findall(r"^## (\d+)\. ", text, re.MULTILINE)
    assert sections == [str(i) for i in range(1, 12)]
    assert len(guide_blocks()) >= 20


def test_guide_examples_run(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("MPLBACKEND", "Agg")
    namespace: dict = {"__name__": "guide"}
    for i, code in enumerate(guide_blocks(), start=1):
        # the file name in the code object makes a traceback name the block that broke
        exec(compile(code, f"docs/guide.md python block {i}", "exec"), namespace)  # noqa: S102
    # the examples' files were written where the guide says, and the results mean what the text says
    written = {p.name for p in tmp_path.iterdir()}
    assert {"my-car.toml", "study.toml", "sweep.nc", "field.csv", "beam_cb.npz"} <= written
    assert (tmp_path / "two-stage" / "findings.txt").is_file()
    assert [f.label for f in namespace["families"].families] == ["10 Hz × [1, 2, 3, 4]"]
    assert 0.85 < namespace["up"].after.value / namespace["spec"].carbody.bending_stiffness < 0.97
    assert namespace["stability"](namespace["veh"], namespace["speeds"]).critical_speed_kmh is None
    assert namespace["worn"].critical_speed_kmh is not None
