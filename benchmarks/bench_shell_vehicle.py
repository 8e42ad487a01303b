"""Benchmark: the reduced shell carbody in the 3D vehicle and ``railvib study section4`` (issue 9).

Run by hand: ``OPENBLAS_NUM_THREADS=1 python benchmarks/bench_shell_vehicle.py [--element 0.75] [--method guyan]``.
Times: mesh + reduction of the shell (``carbody3d.flexibility = "shell"``, with rotations and without),
the vehicle build with the cached reduction, modes at the design speed, and the whole study
(target: under ~60 s).
"""

from __future__ import annotations

import argparse
import time

from railvib.analysis.modes import modal_analysis
from railvib.models import carbody_shell3d
from railvib.models.vehicle3d import vehicle3d
from railvib.spec import load_vehicle, with_values


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--element", type=float, default=0.75)
    ap.add_argument("--method", default="guyan")
    ap.add_argument("--study", action="store_true", help="also time the whole study")
    a = ap.parse_args()
    for rot in (True, False):
        spec = with_values(load_vehicle("paper-3d"), {"carbody3d.shell_element_size": a.element,
                                                      "carbody3d.shell_reduction": a.method,
                                                      "carbody3d.shell_rotations": rot})
        carbody_shell3d._shell.cache_clear()
        carbody_shell3d._reduce.cache_clear()
        t0 = time.perf_counter()
        rs = carbody_shell3d.reduced_shell(spec)
        t1 = time.perf_counter()
        veh = vehicle3d(spec)
        t2 = time.perf_counter()
        modal_analysis(veh.system(spec.design_speed / 3.6))
        t3 = time.perf_counter()
        print(f"rotations={rot}: {rs.n_dof} FE DOFs, {rs.n_interface} interface nodes; mesh+{a.method} {t1 - t0:.2f} s, "
              f"vehicle build {t2 - t1:.3f} s, modes {t3 - t2:.3f} s; first modes "
              f"{', '.join(f'{f:.2f}' for f in rs.frequencies_hz[:4])} Hz")
    if a.study:
        from railvib.studies import section4

        t0 = time.perf_counter()
        section4.run(element_size=a.element, method=a.method)
        print(f"study section4: {time.perf_counter() - t0:.1f} s")


if __name__ == "__main__":
    main()
