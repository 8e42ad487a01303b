"""Load time of a field-test-sized CSV record: 300 s at 1 kHz, time + 4 channels (the paper's Section 2).

Run: ``python benchmarks/bench_records.py``. Prints the file size and the best of five read times,
for :func:`railvib.measurement.read_record` and for the parsers it was chosen against.
"""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

import numpy as np

from railvib.measurement import Record, read_record, write_record_csv


def best_of(fn, repeat: int = 5) -> float:
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def main() -> None:
    fs, duration = 1000.0, 300.0
    rng = np.random.default_rng(0)
    n = int(fs * duration)
    names = ["equipment_z", "equipment_y", "carbody_z", "carbody_y"]
    record = Record.from_arrays({c: rng.normal(0, 0.5, n) for c in names}, fs)
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "field.csv"
        t_write = best_of(lambda: write_record_csv(record, path), repeat=1)
        size = path.stat().st_size / 1e6

        def split_parse():
            text = path.read_text().split("\n", 1)[1]
            return np.array(text.replace("\n", ",").rstrip(",").split(","), dtype=float)

        def fromstring_parse():
            text = path.read_text().split("\n", 1)[1]
            return np.fromstring(text.replace("\n", ","), sep=",")

        t_read = best_of(lambda: read_record(path))
        print(f"file: {n} rows x 5 columns, {size:.1f} MB; write_record_csv {t_write:.2f} s")
        print(f"read_record (np.loadtxt, C parser): {t_read:.3f} s")
        print(f"np.fromstring after replace:        {best_of(fromstring_parse):.3f} s")
        print(f"str.split + np.array:               {best_of(split_parse):.3f} s")


if __name__ == "__main__":
    main()
