"""Delimited-text records (CSV, semicolon, tab or whitespace separated).

Layout read::

    # comment lines start with '#', anywhere before the data
    time [s], equipment_z [g], carbody_z [m/s^2]     <- names, units optional as "name [unit]"
    s,        g,              m/s^2                  <- or units as a second header row
    0.000,    0.0123,         -0.0456
    ...

The time column (``time_column``, matched case-insensitively) gives the sample rate; its steps must be
constant to ``time_tolerance`` (relative). Without a time column the sample rate must be given.
Channel values are converted to SI (``g``, ``mm/s^2``... → ``m/s^2``) and ``attrs["conversions"]`` of
the record lists each conversion. Decimal commas are not supported.

Parsing uses :func:`numpy.loadtxt`, which numpy ≥ 1.23 implements in C: 300 s × 1 kHz × 4 channels
(17 MB) load in about 0.1 s here, as fast as ``numpy.fromstring`` and five times faster than splitting
the text in Python (see ``benchmarks/bench_records.py``).
"""

from __future__ import annotations

import re
import warnings
from pathlib import Path

import numpy as np

from railvib.errors import SpecError
from railvib.measurement.records import Record, _atomic_path, check_quality
from railvib.measurement.units import to_si

_NAME_UNIT = re.compile(r"^(?P<name>.*?)\s*[\[(](?P<unit>[^\])]*)[\])]\s*$")
_MAX_HEADER_LINES = 200


def _is_number(token: str) -> bool:
    try:
        float(token)
    except ValueError:
        return False
    return True


def _split(line: str, delimiter: str | None) -> list[str]:
    tokens = line.split(delimiter) if delimiter else line.split()
    return [t.strip().strip('"').strip("'").strip() for t in tokens]


def _sniff_delimiter(line: str) -> str | None:
    for d in (",", ";", "\t"):
        if d in line:
            return d
    return None


def _scan_header(path: Path) -> tuple[list[list[str]], int, str | None]:
    """Header rows (tokens), number of lines before the first data row, and the delimiter."""
    header: list[list[str]] = []
    delimiter: str | None = None
    sniffed = False
    with open(path, encoding="utf-8-sig", errors="replace") as fh:
        for lineno, line in enumerate(fh):
            if lineno > _MAX_HEADER_LINES:
                break
            text = line.strip()
            if not text or text.startswith("#"):
                continue
            if not sniffed:
                delimiter, sniffed = _sniff_delimiter(text), True
            tokens = _split(text, delimiter)
            if all(_is_number(t) for t in tokens):
                return header, lineno, delimiter
            header.append(tokens)
    raise SpecError(
        f"record file '{path}': no numeric data found; expected rows of numbers "
        "after at most two header rows (names, units)"
    )


def _names_and_units(path: Path, header: list[list[str]], n_cols: int) -> tuple[list[str], list[str]]:
    if len(header) > 2:
        raise SpecError(
            f"record file '{path}': header rows={len(header)}; expected at most 2 (names, units) "
            "before the data; start other lines with '#'"
        )
    if not header:
        return [f"channel_{i + 1}" for i in range(n_cols)], [""] * n_cols
    names, units = [], []
    for token in header[0]:
        m = _NAME_UNIT.match(token)
        names.append(m["name"].strip() if m else token)
        units.append(m["unit"].strip() if m else "")
    if len(header) == 2:
        second = header[1]
        if len(second) != len(names):
            raise SpecError(
                f"record file '{path}': unit row has {len(second)} fields; expected {len(names)} "
                "(one per column of the name row)"
            )
        units = [u or s for u, s in zip(units, second)]
    if len(names) != n_cols:
        raise SpecError(
            f"record file '{path}': header names {len(names)} columns but data rows have {n_cols}; "
            "expected the same number"
        )
    empty = [i + 1 for i, n in enumerate(names) if not n]
    if empty:
        raise SpecError(f"record file '{path}': columns={empty} have no name; expected a name per column")
    dupes = sorted({n for n in names if names.count(n) > 1})
    if dupes:
        raise SpecError(f"record file '{path}': channel names={dupes} repeat; expected unique names")
    return names, units


def _sample_rate_from_time(
    path: Path, t: np.ndarray, first_line: int, name: str, tolerance: float
) -> tuple[float, float]:
    if t.size < 2:
        raise SpecError(f"record file '{path}': n_samples={t.size}; expected at least 2 rows")
    step = (t[-1] - t[0]) / (t.size - 1)
    if not step > 0:
        raise SpecError(
            f"record file '{path}': time column '{name}' runs from {t[0]:g} to {t[-1]:g} s; "
            "expected increasing times"
        )
    dev = np.abs(np.diff(t) - step)
    worst = int(np.argmax(dev))
    if dev[worst] > tolerance * step:
        raise SpecError(
            f"record file '{path}': time column '{name}' has uneven steps: worst step "
            f"{t[worst + 1] - t[worst]:.6g} s after t={t[worst]:.6g} s (line {first_line + worst + 2}); "
            f"expected {step:.6g} s ± {100 * tolerance:g} %"
        )
    fs = float(f"{1.0 / step:.9g}")  # drop the rounding of printed time stamps
    return fs, float(t[0])


def read_csv(
    path: str | Path,
    sample_rate: float | None = None,
    time_column: str | None = "time",
    time_tolerance: float = 0.01,
) -> Record:
    """Read a delimited-text record; see the module docstring for the layout.

    Parameters
    ----------
    path
        The file.
    sample_rate
        Hz. Required without a time column; with one it must agree with it (to 1e-4).
    time_column
        Name of the time column (case-insensitive), or None when there is none.
    time_tolerance
        Largest allowed deviation of a time step from the mean step, relative to that step.
    """
    path = Path(path)
    if not path.is_file():
        raise SpecError(f"record file: path='{path}' does not exist; expected a delimited text file")
    header, first_line, delimiter = _scan_header(path)
    try:
        data = np.loadtxt(path, delimiter=delimiter, skiprows=first_line, comments="#", ndmin=2)
    except ValueError as exc:
        detail = str(exc).splitlines()[0]
        raise SpecError(
            f"record file '{path}': {detail} (data start at line {first_line + 1}); expected numbers only"
        ) from None
    if data.size == 0:
        raise SpecError(f"record file '{path}': no numeric data found; expected rows of numbers")
    names, units = _names_and_units(path, header, data.shape[1])

    t_idx = None
    if time_column is not None:
        lower = [n.lower() for n in names]
        if time_column.lower() in lower:
            t_idx = lower.index(time_column.lower())
    notes: list[str] = []
    if t_idx is not None:
        factor, si, known = to_si(units[t_idx] or "s")
        if si != "s":
            raise SpecError(
                f"record file '{path}': time column '{names[t_idx]}' unit='{units[t_idx]}'; expected s or ms"
            )
        fs, t0 = _sample_rate_from_time(
            path, data[:, t_idx] * factor, first_line, names[t_idx], time_tolerance
        )
        if sample_rate is not None and abs(sample_rate - fs) > 1e-4 * fs:
            raise SpecError(
                f"record file '{path}': sample_rate={sample_rate:g} Hz given but time column "
                f"'{names[t_idx]}' gives {fs:g} Hz; expected them to agree (or leave sample_rate out)"
            )
    elif sample_rate is None:
        raise SpecError(
            f"record file '{path}': time_column={time_column!r} not in columns {names} and "
            "sample_rate=None; expected a time column or a sample_rate in Hz"
        )
    else:
        fs, t0 = float(sample_rate), 0.0

    channels, channel_units = {}, {}
    for i, (name, unit) in enumerate(zip(names, units)):
        if i == t_idx:
            continue
        values = data[:, i]
        if unit:
            factor, si, known = to_si(unit)
            if not known:
                warnings.warn(
                    f"record file '{path}': channel '{name}' unit='{unit}' is not known; values kept as read",
                    UserWarning,
                    stacklevel=3,
                )
            elif factor != 1.0 or si != unit:
                values = values * factor
                notes.append(f"{name}: {unit} -> {si} (x {factor:g})")
            unit = si
        else:
            notes.append(f"{name}: no unit given, values kept as read")
        channels[name], channel_units[name] = values, unit
    if not channels:
        raise SpecError(f"record file '{path}': only a time column; expected at least one channel")
    attrs = {"source": str(path), "conversions": "; ".join(notes) if notes else "none"}
    record = Record.from_arrays(channels, fs, units=channel_units, t0=t0, attrs=attrs)
    check_quality(record)
    return record


def write_csv(record: Record, path: Path) -> Path:
    """Write ``time [s]`` and ``name [unit]`` columns with 12 significant digits, atomically."""
    header = ",".join(["time [s]"] + [f"{c} [{record.unit(c)}]" for c in record.channels])
    table = np.column_stack([record.time] + [record.values(c) for c in record.channels])
    with _atomic_path(path) as tmp:
        np.savetxt(tmp, table, fmt="%.12g", delimiter=",", header=header, comments="")
    return path
