"""Benchmark: ride indices of the emu-trailer by the frequency and the time route, and a speed sweep.

Run by hand: ``python benchmarks/bench_ride.py [--vehicle emu-trailer] [--duration 60] [--repeat 3]``.
Prints the time of each (best of ``--repeat``) and the time route's deviation from the frequency
route per position (r.m.s., Wb r.m.s., Sperling), and the deviation of the uncorrelated-wheelset
shortcut (Σ|H_i|² S) that ignores the delays.
"""

from __future__ import annotations

import argparse

import numpy as np
from _timing import best_of

from railvib.ride.indices import psd_indices
from railvib.ride.sweeps import ride_against_speed
from railvib.ride.vehicle import ride
from railvib.spec import load_vehicle

POSITIONS = ["carbody@12.5", "carbody@3.75", "carbody@21.25", "transformer", "bogie1"]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--vehicle", default="emu-trailer")
    ap.add_argument("--track", default="german-low")
    ap.add_argument("--speed", type=float, default=300.0)
    ap.add_argument("--duration", type=float, default=60.0)
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    spec = load_vehicle(args.vehicle)
    tf, rf = best_of(lambda: ride(spec, args.track, args.speed, POSITIONS), args.repeat)
    tt, rt = best_of(lambda: ride(spec, args.track, args.speed, POSITIONS, method="time", seed=1,
                                  duration=args.duration), args.repeat)
    speeds = np.arange(100.0, 351.0, 10.0)
    ts, _ = best_of(lambda: ride_against_speed(spec, args.track, speeds, POSITIONS), args.repeat)
    print(f"frequency route: {tf * 1e3:.0f} ms ({rf.attrs['n_frequencies']} frequencies, {len(POSITIONS)} positions)")
    print(f"time route: {tt * 1e3:.0f} ms ({args.duration:g} s at {rt.attrs['fs_hz']:g} Hz, "
          f"{rt.attrs['discarded_s']:.3g} s lead-in)")
    print(f"speed sweep, {speeds.size} speeds: {ts * 1e3:.0f} ms")
    # the uncorrelated shortcut for comparison
    from railvib.analysis.frequency_response import frequency_response
    from railvib.models.vertical import vertical_system

    system = vertical_system(spec)
    f = rf.psd["frequency"].values
    outs = system.output_set([f"acceleration:{p}" for p in POSITIONS])
    h = frequency_response(system, [f"wheelset:{i}" for i in range(1, 5)], outs, f)["H"].values
    s_in = rf.psd["input_psd"].values
    for j, p in enumerate(POSITIONS):
        a, b = rf.indices[p], rt.indices[p]
        wrong = psd_indices(f, s_in * np.sum(np.abs(h[j]) ** 2, axis=0), band_hz=rf.band_hz)
        print(f"{p:>14}: time/frequency - 1: rms {b.rms / a.rms - 1:+.2e}, Wb {b.rms_wb / a.rms_wb - 1:+.2e}, "
              f"Wz {b.sperling / a.sperling - 1:+.2e}; uncorrelated wheelsets: Wb {wrong.rms_wb / a.rms_wb - 1:+.1%}")


if __name__ == "__main__":
    main()
