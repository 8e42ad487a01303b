"""Start-up: ``railvib presets`` and ``railvib --help`` import only what they use (no xarray, no scipy).

Timings live in ``benchmarks/bench_startup.py``; here only the imports are checked, in a fresh
interpreter, so an eager import added anywhere on the path shows up as a failure.
"""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

HEAVY = ("xarray", "scipy", "pandas", "matplotlib")

_PROBE = """
import contextlib, io, json, sys
from railvib.cli.main import main
out = io.StringIO()
with contextlib.redirect_stdout(out):
    try:
        code = main({argv!r})
    except SystemExit as exc:
        code = exc.code
print(json.dumps({{"code": code, "loaded": sorted({{m.split(".")[0] for m in sys.modules}}), "out": out.getvalue()}}))
"""


def _probe(argv: list[str]) -> dict:
    run = subprocess.run([sys.executable, "-c", _PROBE.format(argv=argv)], capture_output=True, text=True,
                         check=True)
    return json.loads(run.stdout.strip().splitlines()[-1])


@pytest.mark.parametrize("argv", [["presets"], ["--help"], ["carbody", "--help"]])
def test_light_commands_import_no_numerics(argv):
    got = _probe(argv)
    assert got["code"] in (0, None)
    assert got["out"].strip()
    assert not set(HEAVY) & set(got["loaded"]), f"railvib {' '.join(argv)} imported {set(HEAVY) & set(got['loaded'])}"


def test_presets_lists_every_preset():
    from railvib.spec import preset_names

    out = _probe(["presets"])["out"]
    assert [line.split()[0] for line in out.strip().splitlines()] == list(preset_names())


def test_a_vertical_vehicle_builds_without_contact_or_scipy_optimize():
    # the wheel-rail contact (and scipy.optimize, 0.3-0.5 s to import) only for 3D models
    probe = ("import sys; from railvib.models.build import system; system('emu-trailer'); "
             "print(sorted(m for m in ('railvib.contact', 'scipy.optimize') if m in sys.modules))")
    run = subprocess.run([sys.executable, "-c", probe], check=False, capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stderr
    assert run.stdout.strip() == "[]"
