"""Benchmark: ``railvib study section4`` (target <= 8 s), first and cached, with and without figures.

Run by hand: ``OMP_NUM_THREADS=1 python benchmarks/bench_study_section4.py [--repeat 2] [--no-peer]``;
``--timeline [--before SRC] [--repeat N]``: the first run's quiet-machine estimate instead (below).

railvib: the command line in fresh processes, the FE cache in an empty temporary folder for "first",
then again for "cached"; ``--no-figures`` shows what the figures cost. Peer: the same study in this
process on railvib's previous FE path (dense element transform, general pivoting SuperLU; see
``bench_carbody.py``), without the cache; agreement: the largest relative difference of Table 2's
frequencies and of the Fig. 13 acceleration amplitudes. Rows give wall and CPU time (user + system of the
process, see ``bench_carbody.py``).

Quiet-machine estimate (``--timeline``): the command runs in a fresh process that records CPU seconds
at the points where its processes meet: the study's forked work aside (:class:`railvib.fe.aside.Aside`:
the parent's CPU when it forked and asked for each answer, the forked process's when it sent it) and the
writing (the parent's CPU and the figure worker's, which start together). On a quiet machine with two
cores each process has its own core, so the wall time is the parent's CPU up to the writing, plus what it
would have waited for the answers aside, plus the longer of the parent's and the figure worker's CPU in
the writing. On a shared machine this is the fair figure (wall time there measures the other jobs).
``--before SRC`` runs the same for another railvib tree (e.g. ``git worktree add /tmp/base HEAD~3``,
``SRC=/tmp/base/src``), alternating with this one.
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
from _cli import machine
from bench_carbody import previous_path, rel, report, run_times

TIMELINE = r"""
import json, resource, sys, time
from railvib.studies import common
try:
    from railvib.fe import aside
except ImportError:
    aside = None
asides, marks = [], {}
if aside is not None:
    init = aside.Aside.__init__
    def record(self, *works):
        init(self, *works)
        asides.append(self)
    aside.Aside.__init__ = record
write = common.StudyResult.write
def timed(self, *a, **k):
    c0, t0 = resource.getrusage(resource.RUSAGE_CHILDREN), time.process_time()
    out = write(self, *a, **k)
    c1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    marks.update(before=t0, parent=time.process_time() - t0,
                 worker=c1.ru_utime + c1.ru_stime - c0.ru_utime - c0.ru_stime)
    return out
common.StudyResult.write = timed
from railvib.cli.main import main
main(sys.argv[1:])
# quiet wall clock = parent CPU + the waits before; an answer is ready at its fork's wall time + its CPU
asks = sorted(((s.asked_cpu[k], s, k) for s in asides for k in s.asked_cpu if k in s.answer_cpu), key=lambda a: a[0])
wait, waits = 0.0, []
for asked, s, k in asks:
    at_fork = sum(w for a, w in waits if a < s.fork_cpu)
    w = max(0.0, s.fork_cpu + at_fork + s.answer_cpu[k] - (asked + wait))
    waits.append((asked, w))
    wait += w
marks["wait"] = wait
marks["total_cpu"] = time.process_time()
print(json.dumps(marks), file=sys.stderr)
"""


def timeline(src: str | None, cache: Path, out: Path) -> dict[str, float]:
    """Quiet-machine estimate of one first run (see the module notes): its parts in CPU seconds."""
    import json
    import os
    import subprocess

    env = {**os.environ, "RAILVIB_CACHE_DIR": str(cache)}
    if src:
        env["PYTHONPATH"] = src
    r = subprocess.run([sys.executable, "-c", TIMELINE, "study", "section4", "-o", str(out), "--quiet"], env=env,
                       check=True, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    m = json.loads(r.stderr.strip().splitlines()[-1])
    m["quiet_wall"] = m["before"] + m["wait"] + max(m["parent"], m["worker"])
    return m


def timelines(before: str | None, repeat: int) -> None:
    tmp = Path(tempfile.mkdtemp(prefix="railvib-bench-"))
    trees = ([("before", before)] if before else []) + [("now", None)]
    print(f"railvib study section4, first run, quiet-machine estimate (CPU s); {machine()}")
    print(f"{'tree':8s} {'to write':>8s} {'waits':>6s} {'write parent':>12s} {'figure worker':>13s} {'estimate':>8s}")
    for k in range(repeat):
        for name, src in trees:
            m = timeline(src, tmp / f"cache-{name}-{k}", tmp / f"out-{name}")
            print(f"{name:8s} {m['before']:8.2f} {m['wait']:6.2f} {m['parent']:12.2f} {m['worker']:13.2f} "
                  f"{m['quiet_wall']:8.2f}   load {os.getloadavg()[0]:.2f}")


def study(cache: bool):
    from railvib.models import carbody_shell3d
    from railvib.studies.section4 import run

    carbody_shell3d._shell.cache_clear()  # the in-memory copies too: each run meshes and reduces afresh
    carbody_shell3d._reduce.cache_clear()
    t0 = time.perf_counter()
    result = run(cache=cache)
    return time.perf_counter() - t0, result


def numbers(result) -> tuple[np.ndarray, np.ndarray]:
    table, steady = result.data["table2_carbody_modes"], result.data["fig13_14_unbalance"]
    freqs = np.concatenate([table[v].values.ravel() for v in table.data_vars if "hz" in v])
    acc = np.concatenate([steady[v].values.ravel() for v in steady.data_vars if v.startswith("acceleration")])
    return freqs, acc


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=2)
    ap.add_argument("--no-peer", action="store_true", help="skip the previous FE path (about a minute here)")
    ap.add_argument("--timeline", action="store_true", help="the first run's quiet-machine estimate only")
    ap.add_argument("--before", metavar="SRC", help="with --timeline: another railvib's src folder, alternated")
    args = ap.parse_args()
    if args.timeline:
        timelines(args.before, args.repeat)
        return
    print(f"railvib study section4 (paper-3d, shell carbody 0.75 m, Guyan + Craig-Bampton Table 2); {machine()}")
    tmp = Path(tempfile.mkdtemp(prefix="railvib-bench-"))
    rows = {}
    for label, extra in (("with figures", []), ("--no-figures", ["--no-figures"])):
        argv = ["study", "section4", "-o", str(tmp / "out"), *extra]
        first = [run_times(argv, 1, {"RAILVIB_CACHE_DIR": str(tmp / f"c{label}{k}")})[0] for k in range(args.repeat)]
        rows[f"first (empty cache), {label}"] = first
        rows[f"cached, {label}"] = run_times(argv, args.repeat, {"RAILVIB_CACHE_DIR": str(tmp / f"c{label}0")})
    report(rows, "railvib study section4")
    study(cache=False)  # imports and warm-up
    t_new, new = study(cache=False)
    print(f"in process, no cache, no figures: {t_new:.2f} s")
    if not args.no_peer:
        with previous_path():
            t_old, old = study(cache=False)
        (f1, a1), (f0, a0) = numbers(new), numbers(old)
        print(f"previous FE path: {t_old:.2f} s ({t_old / t_new:.1f} x); agreement: Table 2 {rel(f1, f0):.1e}, "
              f"Fig. 13 accelerations {rel(a1, a0):.1e} (relative)")
    print(f"load after: {machine()}")


if __name__ == "__main__":
    main()
