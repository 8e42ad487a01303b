"""Benchmark: frequency response at 2 000 frequencies against scipy.signal.freqresp and python-control.

Run by hand: ``python benchmarks/bench_frf.py [--dofs 24] [--inputs 2] [--nf 2000]``. Prints the time of
each method (best of ``--repeat``), the ratios and the largest discrepancy from railvib's direct
solves relative to each (output, input) pair's peak. ``scipy.signal.freqresp`` is SISO only: it runs
once per (output, input) pair on a ``StateSpace`` with that pair's B column and C row (it converts to
zeros/poles/gain inside). Neither tool has the ``E w'`` feedthrough, so ``iω E`` is added to theirs.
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

from railvib.analysis.frequency_response import _state_space, frequency_response


def peak_rel(h: np.ndarray, ref: np.ndarray) -> float:
    """Largest |h - ref| relative to each (output, input) pair's peak |ref| (arrays (p, m, nf))."""
    return float(np.max(np.abs(h - ref) / np.abs(ref).max(axis=-1, keepdims=True)))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dofs", type=int, default=24)
    ap.add_argument("--inputs", type=int, default=2)
    ap.add_argument("--vehicle", default=None, help="a built-in vehicle (its wheelset inputs) instead of the chain")
    ap.add_argument("--nf", type=int, default=2000)
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()

    system, outputs, label, cols = model_from_args(args)
    freq = np.linspace(0.1, 100.0, args.nf)
    omega = 2 * np.pi * freq
    ss = _state_space(system, outputs, cols)
    p, m = ss.d.shape
    print(f"model: {label} ({ss.a.shape[0]} states), {m} inputs, {p} outputs, {args.nf} frequencies")

    results: dict[str, tuple[float, np.ndarray]] = {}
    t, ds = best_of(lambda: frequency_response(system, None, outputs, freq, "modal"), args.repeat)
    results["railvib modal"] = (t, ds.H.values)
    assert ds.attrs["method"] == "modal", ds.attrs
    t, ds = best_of(lambda: frequency_response(system, None, outputs, freq, "direct"), args.repeat)
    results["railvib direct"] = (t, ds.H.values)

    def scipy_freqresp() -> np.ndarray:
        h = np.empty((p, m, omega.size), complex)
        for i in range(p):
            for j in range(m):
                siso = scipy.signal.StateSpace(ss.a, ss.b[:, j:j + 1], ss.c[i:i + 1], ss.d[i:i + 1, j:j + 1])
                h[i, j] = scipy.signal.freqresp(siso, omega)[1] + 1j * omega * ss.e[i, j]
        return h

    t, h = best_of(scipy_freqresp, max(1, args.repeat // 2))
    results["scipy.signal.freqresp"] = (t, h)
    try:
        import control
    except ImportError:
        print("python-control is not installed; skipped")
    else:
        def control_fr() -> np.ndarray:
            sys_ = control.ss(ss.a, ss.b, ss.c, ss.d)
            resp = control.frequency_response(sys_, omega)
            return np.asarray(resp.complex).reshape(p, m, -1) + 1j * omega * ss.e[:, :, None]

        t, h = best_of(control_fr, max(1, args.repeat // 2))
        results[f"python-control {control.__version__}"] = (t, h)

    ref = results["railvib direct"][1]
    base = results["railvib modal"][0]
    print(f"{'method':28s} {'time [ms]':>10s} {'/ modal':>9s} {'max dev. / peak':>16s}")
    for name, (t, h) in results.items():
        print(f"{name:28s} {1e3 * t:10.2f} {t / base:9.1f} {peak_rel(h, ref):16.2e}")


if __name__ == "__main__":
    main()
