"""Benchmark: one slider update of the design explorer, server side (``railvib explore``).

Run by hand: ``python benchmarks/bench_explore.py [--vehicle emu-trailer] [--steps 20]``.
A slider update is the design change (:meth:`railvib.app.design.Design.set`, the whole vehicle validated),
the responses that answer it (:func:`railvib.app.compute.responses`: system, modes, FRF, transmissibility,
unbalance) and the checks that follow (:func:`railvib.app.compute.checks`: the report's warnings, static
deflection per mount, ride). The stiffness of the first unit's mounts is swept over a decade, as a drag
would; ``page`` is the same update through the page itself (Panel widgets and Bokeh sources, no browser;
served nowhere, the page computes its checks on its own thread, where a served page has a process for
them, :mod:`railvib.app.checker`).
Prints median and largest time of each and the load average at start and end (the machine is shared);
the issue's targets are 150 ms (vertical) and 1 s (3D). ``--rounds N`` repeats the drag N times, each
over new values (a value seen before would find its model kept), and prints the best round. There is no
peer tool to set beside it (no vehicle-dynamics tool has a live design view). What the browser adds (the
websocket, Bokeh's drawing) is measured by ``tests/test_explore_browser.py``, which writes its numbers
to its test folder.
"""

from __future__ import annotations

import argparse
import os
import statistics
import tempfile
import time
from pathlib import Path

import numpy as np

from railvib.app.compute import checks, responses
from railvib.app.design import load_design


def _sweep(design, path: str, values) -> dict[str, list[float]]:
    out: dict[str, list[float]] = {"set": [], "responses": [], "checks": [], "total": []}
    unit = design.spec.equipment[0].name if design.spec.equipment else None
    for v in values:
        t0 = time.perf_counter()
        spec = design.set(path, float(f"{v:.4g}"))
        t1 = time.perf_counter()
        r = responses(spec, unit)
        t2 = time.perf_counter()
        checks(spec, r.modes, "german-low", spec.design_speed, unit)
        t3 = time.perf_counter()
        for key, dt in zip(out, (t1 - t0, t2 - t1, t3 - t2, t3 - t0)):
            out[key].append(dt)
    return out


def _page(vehicle: str, path: str, values) -> list[float]:
    from railvib.app.page import Explorer

    with tempfile.TemporaryDirectory() as folder:
        ex = Explorer(vehicle, Path(folder))
        ex.view()
        ex.wait(600)
        row = ex._rows[path]
        times = []
        for v in values:
            t0 = time.perf_counter()
            row.slider.value = np.log10(v)
            ex.wait(600)
            times.append(time.perf_counter() - t0)
        return times


def _line(name: str, times: list[float]) -> str:
    return f"  {name:<10} median {statistics.median(times) * 1e3:8.1f} ms   largest {max(times) * 1e3:8.1f} ms"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--vehicle", default="emu-trailer")
    ap.add_argument("--steps", type=int, default=20)
    ap.add_argument("--rounds", type=int, default=1, help="drags over new values; the best round is printed")
    ap.add_argument("--no-page", action="store_true", help="skip the update through the Panel page")
    args = ap.parse_args()
    load0 = os.getloadavg()[0]
    with tempfile.TemporaryDirectory() as folder:
        design = load_design(args.vehicle, Path(folder))
        if not design.spec.equipment:
            raise SystemExit(f"{args.vehicle}: no unit to move a slider of")
        eq = design.spec.equipment[0]
        path = f"equipment.{eq.name}.mount_stiffness"
        t0 = time.perf_counter()
        r = responses(design.spec, eq.name)
        checks(design.spec, r.modes, "german-low", design.spec.design_speed, eq.name)
        first = time.perf_counter() - t0
        rounds = []
        for r in range(args.rounds):
            values = eq.mount_stiffness * np.geomspace(0.3, 3.0, args.steps) * (1 + 0.01 * r)
            rounds.append(_sweep(design, path, values))
        times = min(rounds, key=lambda t: statistics.median(t["total"]))
    print(f"railvib explore, {args.vehicle}: {args.steps} updates of {path} over {values[0]:.3g}-{values[-1]:.3g} N/m "
          f"(first view, cold: {first:.2f} s; best of {args.rounds} round(s))")
    for name, ts in times.items():
        print(_line(name, ts))
    if not args.no_page:
        print(_line("page", _page(args.vehicle, path, values * 1.005)))
    print(f"load average (1 min): {load0:.2f} at start, {os.getloadavg()[0]:.2f} at end")


if __name__ == "__main__":
    main()
