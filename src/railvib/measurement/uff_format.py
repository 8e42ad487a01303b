"""Universal File Format dataset 58 (function at a nodal DOF) as time records, through ``pyuff``.

Only datasets with ``func_type == 1`` (time response) and even abscissa spacing are read; all of them
must share the sample rate, start time and length. The format stores the time step with six
significant digits (E13.5), so a sample rate within 1e-5 (relative) of a whole number of Hz is
snapped to it (1/9.76563e-4 s → 1024 Hz). A channel is named by the dataset's ``id1`` line
when it is set, else ``"<rsp_ent_name>:<rsp_node>:<rsp_dir>"``. Its unit comes from
``ordinate_axis_units_lab`` (converted to SI like CSV units).

``pyuff`` is optional (``pip install railvib[io]``) and imported inside the functions.
"""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np

from railvib.errors import SpecError
from railvib.measurement.records import Record, _atomic_path, check_quality
from railvib.measurement.units import to_si

_TIME_RESPONSE = 1
_SPEC_DATA_TYPE = {"m": 8, "m/s": 11, "m/s^2": 12, "N": 13}  # UFF 'specific data type' codes; time is 17
_DIRECTIONS = {1: "+x", 2: "+y", 3: "+z", -1: "-x", -2: "-y", -3: "-z", 0: "scalar"}


def _pyuff():
    try:
        import pyuff
    except ImportError as exc:  # pragma: no cover - depends on the environment
        raise SpecError(
            "UFF file: module='pyuff' is not installed; expected it for .uff/.unv (pip install 'pyuff<3')"
        ) from exc
    return pyuff


def _channel_name(dset: dict) -> str:
    id1 = str(dset.get("id1", "")).strip()
    if id1 and id1.upper() != "NONE":
        return id1
    ent = str(dset.get("rsp_ent_name", "NONE")).strip()
    node = dset.get("rsp_node", 0)
    direction = _DIRECTIONS.get(int(dset.get("rsp_dir", 0)), str(dset.get("rsp_dir")))
    return f"{ent}:{node}:{direction}"


def read_uff58(path: str | Path) -> Record:
    """Read the time-response datasets 58 of a UFF file as one record."""
    path = Path(path)
    if not path.is_file():
        raise SpecError(f"record file: path='{path}' does not exist; expected a UFF file")
    pyuff = _pyuff()
    try:
        uff = pyuff.UFF(str(path))
        types = list(uff.get_set_types())
        sets = uff.read_sets() if types else []
    except Exception as exc:  # noqa: BLE001 - pyuff raises bare Exceptions on malformed files
        raise SpecError(f"record file '{path}': not readable as UFF ({exc}); expected a UFF file") from None
    if isinstance(sets, dict):
        sets = [sets]
    series = [s for s in sets if s.get("type") == 58 and int(s.get("func_type", -1)) == _TIME_RESPONSE]
    if not series:
        found = sorted({int(t) for t in types})
        raise SpecError(
            f"record file '{path}': no dataset 58 with func_type=1 (time response) among "
            f"dataset types {found}; expected at least one"
        )
    first = series[0]
    step, t0, n = float(first["abscissa_inc"]), float(first["abscissa_min"]), len(first["data"])
    channels, units, notes = {}, {}, []
    for s in series:
        name = _channel_name(s)
        if int(s.get("abscissa_spacing", 1)) != 1:
            raise SpecError(f"record file '{path}': channel '{name}' abscissa_spacing=0; expected even (1)")
        this = (float(s["abscissa_inc"]), float(s["abscissa_min"]), len(s["data"]))
        if not np.allclose(this, (step, t0, n), rtol=1e-9, atol=1e-12):
            raise SpecError(
                f"record file '{path}': channel '{name}' (step, start, length)={this}; expected "
                f"{(step, t0, n)} like channel '{_channel_name(first)}'"
            )
        if name in channels:
            raise SpecError(f"record file '{path}': channel name='{name}' repeats; expected unique names")
        values = np.asarray(s["data"], dtype=float)
        if np.iscomplexobj(s["data"]):
            raise SpecError(f"record file '{path}': channel '{name}' is complex; expected real samples")
        label = str(s.get("ordinate_axis_units_lab", "")).strip()
        unit = ""
        if label and label.upper() != "NONE":
            factor, unit, known = to_si(label)
            if not known:
                warnings.warn(
                    f"record file '{path}': channel '{name}' unit='{label}' is not known; values kept as read",
                    UserWarning,
                    stacklevel=3,
                )
            elif factor != 1.0:
                values = values * factor
                notes.append(f"{name}: {label} -> {unit} (x {factor:g})")
        else:
            notes.append(f"{name}: no unit given, values kept as read")
        channels[name], units[name] = values, unit
    fs = 1.0 / step
    if fs > 1.0 and abs(fs - round(fs)) <= 1e-5 * fs:  # the step is stored with 6 digits (E13.5)
        fs = float(round(fs))
    attrs = {"source": str(path), "conversions": "; ".join(notes) if notes else "none"}
    record = Record.from_arrays(channels, fs, units=units, t0=t0, attrs=attrs)
    check_quality(record)
    return record


def write_uff58(record: Record, path: str | Path) -> Path:
    """Write each channel as a dataset 58 time response (ASCII, double precision), atomically.

    The channel name goes to ``id1``, its unit to ``ordinate_axis_units_lab``; ``rsp_node`` numbers
    the channels from 1.
    """
    path = Path(path)
    pyuff = _pyuff()
    with _atomic_path(path) as tmp:
        Path(tmp).unlink()  # pyuff appends to an existing file
        uff = pyuff.UFF(tmp)
        sets = [
            pyuff.prepare_58(
                func_type=_TIME_RESPONSE,
                id1=name,
                rsp_node=i + 1,
                rsp_dir=0,
                ref_node=0,
                ref_dir=0,
                data=record.values(name),
                x=record.time,
                abscissa_spacing=1,
                abscissa_min=float(record.time[0]),
                abscissa_inc=1.0 / record.sample_rate,
                abscissa_axis_units_lab="s",
                abscissa_spec_data_type=17,
                ordinate_spec_data_type=_SPEC_DATA_TYPE.get(record.unit(name), 1),
                orddenom_spec_data_type=0,
                z_axis_spec_data_type=0,
                ordinate_axis_units_lab=record.unit(name) or "NONE",
            )
            for i, name in enumerate(record.channels)
        ]
        uff.write_sets(sets, mode="add")
    return path
