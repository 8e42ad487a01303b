"""Field-test generator and model updating: run time and accuracy over seeds (the paper's Section 2).

Run: ``python benchmarks/bench_measure.py``. Prints

- the best of three times to generate a 300 s, 1 kHz record of emu-trailer (unit + two carbody
  channels), to write it as CSV, and to update the bending stiffness from it;
- for a carbody 10 % softer than the file (EI × 0.9, bending 1 at 10.12 Hz) and records of 60, 120 and
  300 s, seeds 0–5: the error of the recovered EI and of the identified damping ratio against the
  model's (0.0369).
"""

from __future__ import annotations

import tempfile
import warnings
from pathlib import Path

import numpy as np
from _timing import best_of

from railvib.measurement.generator import field_test_record, write_field_record
from railvib.measurement.updating import model_mode, update_bending_stiffness
from railvib.spec import load_vehicle, with_value


def main() -> None:
    emu = load_vehicle("emu-trailer")
    true = with_value(emu, "carbody.bending_stiffness", 0.9 * emu.carbody.bending_stiffness)
    t_gen, rec = best_of(lambda: field_test_record(true, duration=300.0, carbody_x=(18.0, 12.5)))
    with tempfile.TemporaryDirectory() as tmp:
        t_csv, _ = best_of(lambda: write_field_record(rec, Path(tmp) / "rec.csv"))
    t_upd, _ = best_of(lambda: update_bending_stiffness(rec, emu))
    print(f"generate 300 s x 3 channels: {t_gen:.2f} s; write CSV: {t_csv:.2f} s; update: {t_upd:.2f} s")
    truth = model_mode(true)
    print(f"true bending 1: {truth.frequency_hz:.3f} Hz, damping ratio {truth.damping_ratio:.4f}")
    for duration in (60.0, 120.0, 300.0):
        ei, zeta = [], []
        for seed in range(6):
            r = field_test_record(true, duration=duration, seed=seed, carbody_x=(18.0, 12.5))
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                res = update_bending_stiffness(r, emu)
            ei.append(100 * (res.after.value / true.carbody.bending_stiffness - 1))
            zeta.append(100 * (res.identified.damping_ratio / truth.damping_ratio - 1))
        print(f"{duration:5.0f} s: EI error % {np.round(ei, 2)} (max |.| {np.max(np.abs(ei)):.2f}); "
              f"damping error % {np.round(zeta, 1)}")


if __name__ == "__main__":
    main()
