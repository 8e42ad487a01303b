"""Benchmark: ``railvib report`` (emu-trailer with figures, target <= 5 s on a quiet 2-core machine), in total
and per part.

Run by hand on a quiet machine (nothing else running: check ``uptime`` shows a load below 0.3 first):
``OPENBLAS_NUM_THREADS=1 python benchmarks/bench_report.py [VEHICLE] [--repeat 3]``.

Prints, best of ``--repeat``:
* the command line in fresh processes: with figures, ``--no-figures``, ``--skip design`` (the advisor's
  part is the difference);
* in process, after a warm-up: the imports the report needs (a fresh interpreter), each part of the
  sections (vehicle, modes, units, base, static; ride; advisor; 3D) and the writing of the data files;
* the figures: drawn one after the other in this process against the report's way (workers forked beside
  the numerics, :mod:`railvib.report.figures`), and each figure's own time.
The load average before and after is printed: a run with a load above 0.5 is not a quiet measurement.

``--timeline N [--before SRC]``: ``railvib report`` N times in fresh processes (alternating with the
railvib in SRC, a ``src`` folder, where given), each process's CPU time (the parent, the advisor's
process, the figure workers, the data files), and the quiet-machine estimate: the run replayed on two
cores from those CPU times, the parent's forks and waits in their order, runnable processes sharing the
cores evenly (:func:`replay`). On a shared machine CPU times are inflated too, so the estimate is high.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
from _cli import machine, run_times
from _timing import best_of


def imports() -> float:
    """Seconds to import what the report needs, in a fresh interpreter."""
    code = ("import time; t = time.perf_counter(); import railvib.report.build, railvib.report.vehicle, "
            "railvib.report.ride, railvib.report.figures; print(time.perf_counter() - t)")
    out = subprocess.run([sys.executable, "-c", code], check=True, capture_output=True, text=True)
    return float(out.stdout.strip())


def best(fn, repeat: int) -> tuple[float, float]:
    """The shortest wall time and the shortest CPU time (this process) of ``repeat`` runs of ``fn()``."""
    walls, cpus = [], []
    for _ in range(repeat):
        t0, c0 = time.perf_counter(), time.process_time()
        fn()
        walls.append(time.perf_counter() - t0)
        cpus.append(time.process_time() - c0)
    return min(walls), min(cpus)


def parts(name: str, repeat: int) -> dict[str, tuple[float, float]]:
    from railvib.report.build import available_sections, build_sections
    from railvib.report.settings import resolve
    from railvib.report.vehicle import vertical_sections
    from railvib.spec import load_vehicle

    spec = load_vehicle(name)
    settings = resolve(spec)
    build_sections(spec, skip=("design",))  # warm-up: imports, FE caches
    out = {"vehicle, modes, units, base, static": best(lambda: vertical_sections(spec, None, settings), repeat)}
    extras = {"design": {"max_static_deflection": settings.max_static_deflection},
              "ride": {"track": settings.track, "speeds": settings.speeds},
              "vehicle3d": {"track": settings.track, "settings": settings}}
    import importlib

    for part in available_sections(spec):
        mod = importlib.import_module(f"railvib.report.{part}")
        out[part] = best(lambda m=mod, p=part: m.section(spec, **extras.get(p, {})), 1 if part == "design"
                         else repeat)
    return out


def figures(name: str, repeat: int) -> tuple[dict[str, tuple[float, float]], tuple, float, tuple]:
    """Each figure's time (built and saved in this process, as the report saves it), all serially, the
    report's drawer (wall), writing the data files and index.html."""
    import io

    from railvib.report import figures as drawing
    from railvib.report.build import build_sections, write_report
    from railvib.report.figures import FigureDrawer

    png = {"compress_level": getattr(drawing, "PNG_LEVEL", 6)}
    from railvib.spec import load_vehicle

    sections = build_sections(load_vehicle(name), skip=("design",))
    each = {}
    for s in sections:
        for fig_name, build in s.figures.items():
            each[fig_name] = best(lambda b=build: b().savefig(io.BytesIO(), dpi=100, format="png", pil_kwargs=png),
                                  repeat)
    serial = tuple(sum(t[i] for t in each.values()) for i in (0, 1))
    tmp = Path(tempfile.mkdtemp(prefix="railvib-bench-"))

    def pooled():
        with FigureDrawer() as d:
            for s in sections:
                d.add(s.figures)
            d.finish()

    pool = best_of(pooled, repeat)[0]
    write = best(lambda: write_report(sections, tmp / "r", "t", figures=False), repeat)
    return each, serial, pool, write


_TRACE = r"""
import json, os, sys, time
import multiprocessing.process as mpp
log, out = sys.argv[1], sys.argv[2]
t0 = time.perf_counter()
def note(**kw):
    with open(log, "a") as fh:
        fh.write(json.dumps(kw) + "\n")
start, join, run = mpp.BaseProcess.start, mpp.BaseProcess.join, mpp.BaseProcess.run
def traced_start(self):
    note(ev="fork", name=self.name, cpu=time.process_time(), wall=time.perf_counter() - t0)
    return start(self)
def traced_join(self, timeout=None):
    r = join(self, timeout)
    note(ev="join", name=self.name, cpu=time.process_time(), wall=time.perf_counter() - t0)
    return r
def traced_run(self):
    try:
        return run(self)
    finally:
        t = os.times()
        target = getattr(self, "_target", None)
        note(ev="child", name=self.name, cpu=t.user + t.system, wall=time.perf_counter() - t0,
             what=getattr(target, "__qualname__", "?"))
mpp.BaseProcess.start, mpp.BaseProcess.join, mpp.BaseProcess.run = traced_start, traced_join, traced_run
from railvib.cli.main import main
code = main(["report", "-o", out, "--quiet"] + sys.argv[3:])
note(ev="end", cpu=time.process_time(), wall=time.perf_counter() - t0)
sys.exit(code)
"""


def replay(events: list[dict], cores: int = 2) -> float:
    """Seconds the traced run would take on ``cores`` idle cores: the parent's CPU between its forks and
    joins, each child's CPU from its fork, every runnable process at ``min(1, cores / runnable)`` of a core."""
    child_cpu = {e["name"]: e["cpu"] for e in events if e["ev"] == "child"}
    steps, last = [], 0.0  # the parent: ("cpu", s) | ("fork", name) | ("join", name)
    for e in events:
        if e["ev"] in ("fork", "join", "end"):
            steps.append(("cpu", max(0.0, e["cpu"] - last)))
            last = e["cpu"]
            if e["ev"] != "end":
                steps.append((e["ev"], e["name"]))
    left = {}  # running children: CPU left
    now, i, part = 0.0, 0, None
    while i < len(steps) or left:
        if part is None and i < len(steps):
            kind, val = steps[i]
            if kind == "fork":
                left[val] = child_cpu.get(val, 0.0)
                i += 1
                continue
            if kind == "join" and val not in left:
                i += 1
                continue
            part = (kind, val if kind == "cpu" else None)
        parent_runs = part is not None and part[0] == "cpu"
        n = len(left) + parent_runs
        if n == 0:
            part, i = None, i + 1
            continue
        rate = min(1.0, cores / n)
        dt = min([c / rate for c in left.values()] + ([part[1] / rate] if parent_runs else []))
        now += dt
        for k in list(left):
            left[k] -= dt * rate
            if left[k] <= 1e-12:
                del left[k]
        if parent_runs:
            part = ("cpu", part[1] - dt * rate)
            if part[1] <= 1e-12:
                part, i = None, i + 1
        elif part is not None and part[0] == "join" and steps[i][1] not in left:
            part, i = None, i + 1
    return now


def timeline(vehicle: str, runs: int, before: str | None) -> None:
    """The ``--timeline`` runs (see the module notes)."""
    import json
    import os

    tmp = Path(tempfile.mkdtemp(prefix="railvib-bench-"))
    srcs = ([("before", os.path.abspath(before))] if before else []) + [("now", None)]
    print(f"{'run':8s} {'wall':>6s} {'parent':>7s}  children (CPU s)  -> quiet estimate on 2 cores; load")
    for _ in range(runs):
        for label, src in srcs:
            log = tmp / "trace.jsonl"
            log.write_text("")
            env = {**os.environ, **({"PYTHONPATH": src} if src else {})}
            shutil_out = tmp / "out"
            t0 = time.perf_counter()
            subprocess.run([sys.executable, "-c", _TRACE, str(log), str(shutil_out), vehicle], check=True, env=env,
                           stdout=subprocess.DEVNULL)
            wall = time.perf_counter() - t0
            events = [json.loads(line) for line in log.read_text().splitlines()]
            end = next(e for e in events if e["ev"] == "end")
            kids = ", ".join(f"{e['what'].split('.')[-3] if 'locals' in e['what'] else e['what'].split('.')[-1]} "
                             f"{e['cpu']:.2f}" for e in events if e["ev"] == "child")
            print(f"{label:8s} {wall:6.2f} {end['cpu']:7.2f}  {kids}  -> {replay(events):.2f} s; "
                  f"load {os.getloadavg()[0]:.1f}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("vehicle", nargs="?", default="emu-trailer")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--timeline", type=int, metavar="N", help="N traced runs and the quiet estimate (module notes)")
    ap.add_argument("--before", metavar="SRC", help="with --timeline: alternate with the railvib in SRC")
    ap.add_argument("--no-cli", action="store_true", help="leave out the command lines (the parts in process only)")
    args = ap.parse_args()
    if args.timeline:
        timeline(args.vehicle, args.timeline, args.before)
        return
    print(f"railvib report {args.vehicle}; {machine()}")
    tmp = Path(tempfile.mkdtemp(prefix="railvib-bench-"))
    rows = {}
    for label, extra in (() if args.no_cli else (("with figures", []), ("--no-figures", ["--no-figures"]),
                                                 ("--skip design", ["--skip", "design"]),
                                                 ("--skip design --no-figures", ["--skip", "design", "--no-figures"]))):
        rows[label] = min(run_times(["report", args.vehicle, "-o", str(tmp / "out"), "--quiet", *extra], args.repeat))
    if rows:
        print(f"{'command line (fresh process)':44s} {'best [s]':>9s}")
        for label, t in rows.items():
            print(f"  railvib report {label:28s} {t:9.2f}")
        print(f"  of which the advisor (difference)            {rows['with figures'] - rows['--skip design']:9.2f}")
    print(f"imports the report needs (fresh interpreter)   {min(imports() for _ in range(args.repeat)):9.2f}")
    print(f"in process, best of the repeats:{'wall [s]':>21s} {'CPU [s]':>8s}")
    for part, (t, c) in parts(args.vehicle, args.repeat).items():
        print(f"  {part:44s} {t:9.2f} {c:8.2f}")
    each, serial, pool, write = figures(args.vehicle, args.repeat)
    print(f"  {'data files (NetCDF + CSV) and index.html':44s} {write[0]:9.2f} {write[1]:8.2f}")
    print(f"  {f'{len(each)} figures (advisor left out), one by one':44s} {serial[0]:9.2f} {serial[1]:8.2f}")
    print(f"  {'the same figures, the report drawer':44s} {pool:9.2f}")
    for fig_name, (t, c) in each.items():
        print(f"    {fig_name:42s} {t:9.3f} {c:8.3f}")
    print(f"load after: {machine()}")


if __name__ == "__main__":
    main()
