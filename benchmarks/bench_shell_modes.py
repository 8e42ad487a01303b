"""Benchmark: 30 free-free modes of the default shell carbody on a >= 50 000-DOF mesh.

Run: ``python benchmarks/bench_shell_modes.py [element_size_m]`` (default 0.19 m, 55 260 DOFs). Prints the DOF count,
the assembly and eigen-solution wall times, the peak resident memory and the modes with their families.
Target: under 60 s and under 4 GB.
"""

from __future__ import annotations

import resource
import sys
import time
from dataclasses import replace

from railvib.fe.shell import CarbodyShellSpec, carbody_shell


def main(element_size: float = 0.19, n_modes: int = 30) -> None:
    spec = replace(CarbodyShellSpec(), element_size=element_size)
    t0 = time.perf_counter()
    body = carbody_shell(spec)
    t1 = time.perf_counter()
    modes = body.modes(n_modes)
    t2 = time.perf_counter()
    families = body.families(modes)
    peak_gb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024**2
    print(f"element size {element_size} m: {body.model.n_dof} DOFs, {body.quads.shape[0]} elements, "
          f"mass {body.total_mass / 1000:.2f} t")
    print(f"assembly {t1 - t0:.1f} s, {n_modes} modes {t2 - t1:.1f} s, total {t2 - t0:.1f} s, "
          f"peak RSS {peak_gb:.2f} GB")
    for k, (f, fam) in enumerate(zip(modes.frequencies_hz, families), 1):
        print(f"{k:3d} {f:8.2f} Hz  {fam}")


if __name__ == "__main__":
    main(float(sys.argv[1]) if len(sys.argv) > 1 else 0.19)
