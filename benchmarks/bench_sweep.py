"""Benchmark: design points per second of a 1 000-frequency ``frf_peak`` sweep on emu-trailer.

Run by hand: ``python benchmarks/bench_sweep.py [--points 4000] [--loop 60] [--batch 512] [--dask 20000]``.
Sweeps the transformer's mount stiffness and mass in process (vectorised batches) and, side by side, runs
a plain Python loop over railvib's single-point functions (``with_values`` + ``vehicle_frf`` + ``max |H|``)
on a subset of the same points; prints both rates, their ratio, the largest relative difference of the
peaks, and the peak resident memory. The first sweep (the plan's checks of every value, the affine model)
is timed apart from the best of ``--repeat``; the sweep runs on one thread per core (the default) and on one
thread (``--threads 1``), alternating. With ``--dask N``: the same study at about N points on a
local Dask cluster of 1 and of 2 worker processes (one thread each; clusters started and warmed before
the clock starts, default chunks), and the speed-up. Targets (issue 15): at least 5 000 points/s in
process; at least 1.6 x from 1 to 2 workers at 20 000 points.
"""

from __future__ import annotations

import argparse
import os
import resource
import time

import numpy as np

from railvib.analysis.vehicle_response import vehicle_frf
from railvib.spec import with_values
from railvib.sweep import parse_study, sweep

STUDY = """vehicle = "emu-trailer"
batch_size = {batch}
[vary]
"equipment.transformer.mount_stiffness" = {{ logspace = [5.0, 7.5, {nk}] }}
"equipment.transformer.mass" = {{ linspace = [300.0, 4000.0, {nm}] }}
[[metric]]
name = "carbody_peak"
kind = "frf_peak"
input = "force:transformer"
output = "acceleration:carbody@12.5"
band = [0.5, 100.0]
points = 1000
"""


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--points", type=int, default=4000, help="design points of the sweep (about)")
    ap.add_argument("--loop", type=int, default=60, help="points of the plain loop")
    ap.add_argument("--batch", type=int, default=512)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--dask", type=int, default=0, metavar="N", help="also time N points on 1 and 2 Dask workers")
    args = ap.parse_args()
    print(f"set-up: {os.cpu_count()} cores, OPENBLAS_NUM_THREADS={os.environ.get('OPENBLAS_NUM_THREADS', 'unset')}, "
          f"one process; load {os.getloadavg()[0]:.2f}")
    nm = 20
    nk = max(1, args.points // nm)
    study = parse_study(STUDY.format(batch=args.batch, nk=nk, nm=nm))
    t0 = time.perf_counter()
    sweep(study)  # the first run: imports, the plan's value checks, the affine model
    t_first = time.perf_counter() - t0
    from railvib.sweep.runner import default_threads

    threads = default_threads()
    times, cpus, times1 = [], [], []
    for _ in range(args.repeat):  # one thread and one per core, alternating
        t0, c0 = time.perf_counter(), time.process_time()
        ds1 = sweep(study, threads=1)
        times1.append(time.perf_counter() - t0)
        cpus.append(time.process_time() - c0)
        t0 = time.perf_counter()
        ds = sweep(study, threads=threads)
        times.append(time.perf_counter() - t0)
    np.testing.assert_array_equal(ds["carbody_peak"].values, ds1["carbody_peak"].values)
    t_sweep, t_one = min(times), min(times1)
    rate = study.size / t_sweep
    assert ds.attrs["invalid_points"] == 0

    pts = study.points()
    pick = np.linspace(0, study.size - 1, args.loop).round().astype(int)
    freq = np.geomspace(0.5, 100.0, 1000)
    peaks = []
    t0 = time.perf_counter()
    for j in pick:
        spec = with_values(study.vehicle, dict(zip(study.keys, pts[j])))
        h = vehicle_frf(spec, ["force:transformer"], ["acceleration:carbody@12.5"], freq)["H"].values
        peaks.append(np.abs(h).max())
    t_loop = time.perf_counter() - t0
    loop_rate = len(pick) / t_loop
    got = ds["carbody_peak"].values.ravel()[pick]
    err = float(np.max(np.abs(got - np.array(peaks)) / np.array(peaks)))
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(f"emu-trailer, frf_peak over 1000 frequencies, {study.size} design points, batch {args.batch}")
    print(f"  sweep, {threads} threads : {t_sweep:8.3f} s  {rate:10.0f} points/s (best of {args.repeat}; the default, one per core)")
    print(f"  sweep, 1 thread  : {t_one:8.3f} s  {study.size / t_one:10.0f} points/s (--threads 1; the same numbers)")
    print(f"  1 thread, CPU    : {min(cpus):8.3f} s  {study.size / min(cpus):10.0f} points/s (the fairer figure when shared)")
    print(f"  first sweep      : {t_first:8.3f} s  {study.size / t_first:10.0f} points/s (imports, value checks, model)")
    print(f"  plain loop       : {t_loop:8.3f} s  {loop_rate:10.0f} points/s ({len(pick)} points)")
    print(f"  ratio            : {rate / loop_rate:8.1f} x (1 thread: {study.size / t_one / loop_rate:.1f} x)")
    print(f"  max rel. difference of the peaks: {err:.2e};  direct fallbacks: {ds.attrs['direct_fallback_points']}")
    print(f"  peak resident memory: {rss:.0f} MiB")
    if args.dask:
        dask_scaling(args.dask, args.batch, nm)
    print(f"load at the end {os.getloadavg()[0]:.2f}")


def dask_scaling(points: int, batch: int, nm: int) -> None:
    """Seconds of one sweep of about ``points`` points on 1 and on 2 local worker processes."""
    from distributed import Client, LocalCluster

    from railvib.sweep import run_sweep
    from railvib.sweep.runner import local_worker_config

    study = parse_study(STUDY.format(batch=batch, nk=max(1, points // nm), nm=nm))
    ref = sweep(study)["carbody_peak"].values
    times = {}
    for workers in (1, 2):
        with local_worker_config():  # as railvib's own --workers cluster
            cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, host="127.0.0.1",
                                   dashboard_address=None)
        with cluster, Client(cluster) as client:
            client.run(lambda: __import__("railvib.sweep.plan"))  # worker imports before the clock
            best = float("inf")
            for _ in range(2):
                t0 = time.perf_counter()
                ds = run_sweep(study, client=client, progress=False)
                best = min(best, time.perf_counter() - t0)
            np.testing.assert_allclose(ds["carbody_peak"].values, ref, rtol=1e-12)
            times[workers] = best
    print(f"Dask, {study.size} points, default chunks, 1 thread per worker (best of 2):")
    for w, t in times.items():
        print(f"  {w} worker{'s' if w > 1 else ' '}        : {t:8.3f} s  {study.size / t:10.0f} points/s")
    print(f"  speed-up 1 -> 2   : {times[1] / times[2]:8.2f} x (the in-process result to 1e-12)")


if __name__ == "__main__":
    main()
