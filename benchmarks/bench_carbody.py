"""Benchmark: ``railvib carbody modes`` / ``carbody reduce --method craig-bampton`` on the built-in shell carbody.

Run by hand: ``OMP_NUM_THREADS=1 python benchmarks/bench_carbody.py [--repeat 3] [--no-peer]``. Targets
(issue 15): modes <= 6 s first, <= 1 s cached; Craig-Bampton <= 12 s first, <= 1 s cached.

railvib: the command lines in fresh processes with an empty cache folder (``RAILVIB_CACHE_DIR``, a
temporary folder), then again (cached), and with ``--no-cache``. "first" for the reduction starts from
an empty cache too (the free-free modes it compares with are computed in the same run). Each row gives
the wall time and the CPU time (user + system) of the process: with one BLAS thread a command runs on one
core, so on a shared machine its CPU time is what it would take on a quiet one.

Peer: no outside tool meshes this carbody, so the peer is railvib's previous path, in this process:
element matrices rotated by the dense 24 x 24 triple product and SuperLU's general factorisation
(COLAMD, partial pivoting) for the shift-invert Lanczos and the constraint modes (nor the block
tridiagonal Cholesky for the constraint modes). Agreement: the largest relative difference of the
frequencies and of the reduced stiffness and mass matrices.
"""

from __future__ import annotations

import argparse
import contextlib
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
from _cli import machine


def run_times(argv: list[str], repeat: int, env: dict[str, str] | None = None) -> list[tuple[float, float]]:
    """(wall, CPU) seconds of ``repeat`` runs of ``python -m railvib.cli ARGV`` in fresh processes; CPU is the
    child's user + system time. Raises on failure."""
    out = []
    for _ in range(repeat):
        r0, t0 = resource.getrusage(resource.RUSAGE_CHILDREN), time.perf_counter()
        subprocess.run([sys.executable, "-m", "railvib.cli", *argv], check=True, stdout=subprocess.DEVNULL,
                       stderr=subprocess.PIPE, env={**os.environ, **(env or {})})
        r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
        out.append((time.perf_counter() - t0, r1.ru_utime - r0.ru_utime + r1.ru_stime - r0.ru_stime))
    return out


def report(rows: dict[str, list[tuple[float, float]]], title: str) -> None:
    """Best and median wall and CPU time per row."""
    print(f"{title:40s} {'wall best':>9s} {'median':>7s} {'CPU best':>9s} {'median':>7s}  [s]")
    for name, t in rows.items():
        wall, cpu = [w for w, _ in t], [c for _, c in t]
        print(f"{name:40s} {min(wall):9.2f} {statistics.median(wall):7.2f} {min(cpu):9.2f} {statistics.median(cpu):7.2f}")


def rel(a, b) -> float:
    return float(np.max(np.abs(np.asarray(a) - np.asarray(b))) / np.max(np.abs(b)))


@contextlib.contextmanager
def previous_path():
    """The assembly transform and the factorisation railvib used before issue 15."""
    import scipy.sparse as sp
    import scipy.sparse.linalg as spla

    from railvib.fe import factor, reduction, shell_element

    class GeneralLU:
        def __init__(self, matrix) -> None:
            self._lu, self.shape = spla.splu(sp.csc_matrix(matrix)), matrix.shape

        def solve(self, rhs):
            return self._lu.solve(np.asarray(rhs, dtype=float))

        def operator(self):
            return spla.LinearOperator(self.shape, matvec=self._lu.solve, dtype=float)

    def dense_transform(kl, rot):
        tmat = np.zeros((kl.shape[0], 24, 24))
        for b in range(8):
            tmat[:, 3 * b:3 * b + 3, 3 * b:3 * b + 3] = rot
        return np.einsum("eki,ekl,elj->eij", tmat, kl, tmat)

    def one_factor(matrix, rhs, lu):
        return lu.solve(rhs)

    saved = factor.SPDFactor, reduction.SPDFactor, shell_element.to_global, reduction.solve_many
    factor.SPDFactor = reduction.SPDFactor = GeneralLU
    shell_element.to_global = dense_transform
    reduction.solve_many = one_factor
    try:
        yield
    finally:
        factor.SPDFactor, reduction.SPDFactor, shell_element.to_global, reduction.solve_many = saved


def in_process():
    """(seconds, modes, reduced model) of the modes and the Craig-Bampton reduction, no cache."""
    from railvib.fe.cache import caching
    from railvib.fe.carbody_file import load_carbody
    from railvib.fe.model import free_free_modes
    from railvib.fe.reduction import craig_bampton, map_points
    from railvib.fe.shell import carbody_shell

    body = load_carbody()
    with caching(False):
        t0 = time.perf_counter()
        model = carbody_shell(body.spec).model
        modes = free_free_modes(model, body.n_modes)
        t1 = time.perf_counter()
        red = craig_bampton(model, map_points(model, body.interface.points), body.interface.fixed_modes)
        t2 = time.perf_counter()
    return (t1 - t0, t2 - t1 + (t1 - t0)), modes, red


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--no-peer", action="store_true", help="skip the previous path (about a minute here)")
    args = ap.parse_args()
    print(f"built-in shell carbody (32 340 DOFs), 12 modes, Craig-Bampton 63 nodes + 20 fixed modes; {machine()}")
    out = Path(tempfile.mkdtemp(prefix="railvib-bench-"))
    rows = {}
    for name, argv in (("modes", ["carbody", "modes"]),
                       ("craig-bampton", ["carbody", "reduce", "--method", "craig-bampton", "-o", str(out / "cb.npz")])):
        first = []
        for k in range(args.repeat):
            env = {"RAILVIB_CACHE_DIR": str(out / f"cache-{name}-{k}")}
            first += run_times(argv, 1, env)
        rows[f"{name}, first (empty cache)"] = first
        rows[f"{name}, cached"] = run_times(argv, args.repeat, env)
        rows[f"{name}, --no-cache"] = run_times([*argv, "--no-cache"], 1)
    report(rows, "railvib command")
    (t_modes, t_cb), modes, red = in_process()
    print(f"in process: modes {t_modes:.2f} s, modes + Craig-Bampton {t_cb:.2f} s (assembly included)")
    if not args.no_peer:
        with previous_path():
            (p_modes, p_cb), modes0, red0 = in_process()
        print(f"previous path: modes {p_modes:.2f} s ({p_modes / t_modes:.1f} x), modes + Craig-Bampton "
              f"{p_cb:.2f} s ({p_cb / t_cb:.1f} x)")
        print(f"agreement: frequencies {rel(modes.frequencies_hz, modes0.frequencies_hz):.1e}, fixed-interface "
              f"{rel(red.fixed_interface_hz, red0.fixed_interface_hz):.1e}, reduced K "
              f"{rel(red.stiffness, red0.stiffness):.1e}, reduced M {rel(red.mass, red0.mass):.1e} (relative)")
    print(f"load after: {machine()}")


if __name__ == "__main__":
    main()
