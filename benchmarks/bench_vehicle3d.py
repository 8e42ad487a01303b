"""Benchmark: the 3D vehicle (issue 8 speed targets).

Run by hand: ``python benchmarks/bench_vehicle3d.py [--vehicle crh380a] [--flexible 20] [--repeat 5]``;
on a shared machine set ``OPENBLAS_NUM_THREADS=1`` (threads fighting for two cores made one 98-state
``eig`` ten times slower than on one thread).
Times (best of ``--repeat``) and targets:

* modes at one speed of the vehicle with ``--flexible`` carbody modes (vertical, lateral, torsion
  split 10/6/4 for 20): < 50 ms, model built once (``vehicle3d``) and timed separately;
* a 100-speed stability sweep (50–600 km/h, with the Brent refinement of the crossing): < 5 s;
* frequency response at 2 000 frequencies (4 alignment inputs, 3 floor outputs, modal route): < 0.2 s.
"""

from __future__ import annotations

import argparse

import numpy as np
from _timing import best_of

from railvib.analysis.frequency_response import frequency_response
from railvib.analysis.modes import modal_analysis
from railvib.analysis.stability import stability
from railvib.models.vehicle3d import vehicle3d
from railvib.spec import load_vehicle, with_values


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--vehicle", default="crh380a")
    ap.add_argument("--flexible", type=int, default=20)
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()
    nv = args.flexible // 2
    nl = (args.flexible - nv) * 3 // 5
    nt = args.flexible - nv - nl
    spec = with_values(load_vehicle(args.vehicle), {"carbody.flexible_modes": nv, "carbody3d.lateral_modes": nl,
                                                    "carbody3d.torsion_modes": nt})
    t_build, v = best_of(lambda: vehicle3d(spec), args.repeat)
    system = v.system(300 / 3.6)
    print(f"{spec.name}: {v.n - v.n_internal} DOFs ({nv} vertical, {nl} lateral, {nt} torsion modes) + "
          f"{v.n_internal} damper states; build {t_build * 1e3:.1f} ms")
    t_modes, modes = best_of(lambda: modal_analysis(v.system(300 / 3.6)), args.repeat)
    print(f"modes at 300 km/h: {len(modes)} modes in {t_modes * 1e3:.1f} ms (target < 50 ms)")
    speeds = np.linspace(50.0, 600.0, 100)
    t_st, st = best_of(lambda: stability(v, speeds), max(1, args.repeat // 2))
    print(f"stability, 100 speeds: {t_st:.2f} s (target < 5 s); critical {st.critical_speed_kmh} km/h, {st.mode}")
    f = np.linspace(0.1, 100.0, 2000)
    # lateral floor outputs to lateral inputs (the vertical and longitudinal ones vanish by symmetry)
    outs = system.output_set([f"acceleration.y:carbody@{x},0,1.25" for x in (3.75, 12.5, 21.25)])
    ins = [f"alignment:{w}" for w in range(1, 5)]
    t_frf, h = best_of(lambda: frequency_response(system, ins, outs, f), args.repeat)
    print(f"FRF, 2000 frequencies x {len(ins)} inputs x 3 outputs: {t_frf * 1e3:.1f} ms (target < 200 ms), "
          f"method {h.attrs['method']}")
    t_dir, _ = best_of(lambda: frequency_response(system, ins, outs, f, method="direct"), 1)
    print(f"  (direct solves: {t_dir * 1e3:.1f} ms)")


if __name__ == "__main__":
    main()
