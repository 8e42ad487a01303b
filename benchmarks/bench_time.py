"""Benchmark: 300 s of time response at 1 kHz against scipy.signal.lsim (interp=True, first-order hold).

Run by hand: ``python benchmarks/bench_time.py [--dofs 24] [--inputs 2] [--seconds 300] [--cases 1]``.
Prints the time of each (best of ``--repeat``), the ratio and the largest discrepancy relative to
each output's peak. lsim has no ``E w'`` feedthrough; the same ``numpy.gradient`` term railvib uses
is added to its output. With ``--cases N`` railvib runs N load cases in one recursion and lsim runs
them one after the other.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
import scipy.signal

sys.path.insert(0, str(Path(__file__).parent))
from _models import model_from_args
from _timing import best_of

from railvib.analysis.first_order import state_space
from railvib.analysis.time_response import time_response


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dofs", type=int, default=24)
    ap.add_argument("--inputs", type=int, default=2)
    ap.add_argument("--vehicle", default=None, help="a built-in vehicle (its wheelset inputs) instead of the chain")
    ap.add_argument("--seconds", type=float, default=300.0)
    ap.add_argument("--rate", type=float, default=1000.0)
    ap.add_argument("--cases", type=int, default=1)
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()

    system, outputs, label, cols = model_from_args(args)
    dt = 1.0 / args.rate
    t = np.arange(int(round(args.seconds * args.rate)) + 1) * dt
    rng = np.random.default_rng(0)
    # a band-limited random track-like input (m): filtered white noise
    sos = scipy.signal.butter(4, 30.0, fs=args.rate, output="sos")
    w = scipy.signal.sosfilt(sos, rng.normal(size=(t.size, len(cols), args.cases)) * 1e-3, axis=0)
    ss = state_space(system, outputs, cols)
    print(f"model: {label} ({ss.a.shape[0]} states), {len(cols)} inputs, {ss.c.shape[0]} outputs, "
          f"{t.size} samples, {args.cases} load case(s)")

    t_ours, ds = best_of(lambda: time_response(system, outputs, t, w), args.repeat)
    y_ours = ds.y.values

    lti = scipy.signal.StateSpace(ss.a, ss.b, ss.c, ss.d)

    def lsim_all() -> np.ndarray:
        ys = []
        for i in range(args.cases):
            _, y, _ = scipy.signal.lsim(lti, w[:, :, i], t, interp=True)
            ys.append(y.reshape(t.size, -1) + np.gradient(w[:, :, i], dt, axis=0) @ ss.e.T)
        return np.stack(ys, axis=-1)

    t_lsim, y_lsim = best_of(lsim_all, max(1, args.repeat - 1))
    dev = np.max(np.abs(y_ours - y_lsim) / np.abs(y_lsim).max(axis=0, keepdims=True))
    print(f"{'method':28s} {'time [s]':>10s} {'/ railvib':>10s}")
    print(f"{'railvib time_response':28s} {t_ours:10.3f} {1.0:10.1f}   (block size {ds.attrs['block_size']})")
    print(f"{'scipy.signal.lsim (FOH)':28s} {t_lsim:10.3f} {t_lsim / t_ours:10.1f}")
    print(f"largest deviation / output peak: {dev:.2e}")


if __name__ == "__main__":
    main()
