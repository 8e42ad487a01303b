"""Saving a result by the suffix of its file name: ``.nc``, ``.zarr``, ``.csv`` or ``.json``.

Every format is written whole or not at all (:mod:`railvib.io.atomic`), and :func:`load_result` reads
each one back into the Dataset that was saved.

- ``.nc``: NetCDF through :func:`railvib.io.netcdf.save_dataset` (complex variables split into
  ``NAME__real`` / ``NAME__imag``; :func:`railvib.io.netcdf.load_dataset` joins them again).
- ``.zarr``: a Zarr store (a folder), split the same way; needs the ``dask`` extra
  (``pip install 'railvib[dask]'``).
- ``.csv``: one tidy table, one row per combination of the coordinates (the first data variable's
  dimension order, last dimension fastest), one column per coordinate and per variable. Headers carry
  units as ``name [unit]`` (from each variable's ``attrs["units"]``); where the unit changes from row
  to row (an FRF of an acceleration and a force) the result's own ``unit`` coordinate is a column. A
  complex variable becomes two columns, ``NAME_magnitude [unit]`` and ``NAME_phase [deg]`` (phase in
  degrees, ``(-180, 180]``): what an engineer plots, and lossless to the float's precision. Lines
  starting with ``#`` come first: the table's dimensions, the dimensions each coordinate and variable
  spans (so a reader can undo the broadcast), and the ``attrs``, one ``# key = value`` each
  (``pandas.read_csv(path, comment="#")`` skips them). A CSV holds one table, so every variable must
  span the dimensions of the first or a subset of them; a dataset of several tables (mode shapes
  beside mode frequencies) is an error naming the formats that hold it.
- ``.json``: ``{"attrs", "coords", "data_vars"}``, each variable ``{"dims", "attrs", "data"}`` with
  nested lists as :meth:`xarray.Dataset.to_dict` gives them; a complex variable's data is
  ``{"real": ..., "imag": ...}``; NaN is ``null``.
"""

from __future__ import annotations

import json
import math
import os
from pathlib import Path

import numpy as np
import xarray as xr

from railvib.errors import OutputError
from railvib.io.atomic import atomic_directory, atomic_open
from railvib.io.netcdf import decode, encode, load_dataset, save_dataset

FORMATS = (".nc", ".zarr", ".csv", ".json")
"""The suffixes :func:`save_result` writes."""

_MAG, _PHASE = "_magnitude", "_phase"
_DASK_HINT = "pip install 'railvib[dask]'"


def result_format(path: str | Path) -> str:
    """The format of ``path`` by its suffix; OutputError naming the choices for any other suffix."""
    suffix = Path(path).suffix.lower()
    if suffix not in FORMATS:
        raise OutputError(f"output '{path}': suffix={suffix or 'none'!r}; expected one of {', '.join(FORMATS)}")
    return suffix


def save_result(ds: xr.Dataset | xr.DataArray, path: str | Path) -> Path:
    """Write ``ds`` to ``path`` in the format its suffix names (see the module docstring).

    Parameters
    ----------
    ds
        The result; a DataArray is saved as a Dataset of one variable (its name, or ``value``).
    path
        ``.nc``, ``.zarr``, ``.csv`` or ``.json``.

    Returns
    -------
    pathlib.Path
        The path written.
    """
    if isinstance(ds, xr.DataArray):
        ds = ds.to_dataset(name=str(ds.name) if ds.name is not None else "value")
    path = Path(path)
    suffix = result_format(path)
    if suffix == ".nc":
        return save_dataset(ds, path)
    if suffix == ".zarr":
        _save_zarr(ds, path)
    elif suffix == ".csv":
        text = to_csv(ds)
        with atomic_open(path, "w") as fh:
            fh.write(text)
    else:
        text = json.dumps(to_json_dict(ds), allow_nan=False)
        with atomic_open(path, "w") as fh:
            fh.write(text + "\n")
    return path


def load_result(path: str | Path) -> xr.Dataset:
    """Read a file written by :func:`save_result` back into a Dataset (complex values joined).

    From CSV the ``attrs`` come back as text (the ``# key = value`` lines) and strings as objects.
    """
    path = Path(path)
    suffix = result_format(path)
    if suffix == ".nc":
        return load_dataset(path)
    if suffix == ".zarr":
        _zarr()
        with xr.open_zarr(path, consolidated=False) as ds:
            return decode(ds.load())
    if suffix == ".csv":
        return from_csv(path.read_text(encoding="utf-8"))
    return from_json_dict(json.loads(path.read_text(encoding="utf-8")))


# -- zarr ----------------------------------------------------------------------------------------------
def _zarr():
    try:
        import zarr
    except ImportError:
        raise OutputError(f"output .zarr: needs the zarr package; expected it installed ({_DASK_HINT})") from None
    return zarr


def _is_zarr_store(path: Path) -> bool:
    return any((path / name).is_file() for name in (".zgroup", ".zattrs", "zarr.json"))


def _save_zarr(ds: xr.Dataset, path: Path) -> None:
    """Zarr (format 2) built in a stage beside ``path`` and put in place whole; an older store is replaced.

    :func:`railvib.io.atomic.atomic_directory` with the store's own ``.zgroup`` as the marker of a folder
    it may replace (so no marker file of its own joins the store).
    """
    _zarr()
    path = Path(os.path.abspath(path))
    if path.exists() and not (path.is_dir() and (_is_zarr_store(path) or not any(path.iterdir()))):
        raise OutputError(f"output '{path}': exists and is not a Zarr store; expected a new name or a .zarr store")
    with atomic_directory(path, marker=".zgroup") as stage:
        encode(ds).to_zarr(stage, mode="w", consolidated=False, zarr_format=2)


# -- csv -----------------------------------------------------------------------------------------------
def _unit(var: xr.DataArray) -> str:
    return str(var.attrs.get("units", var.attrs.get("unit", "")))


def _header(name: str, unit: str) -> str:
    return f"{name} [{unit}]" if unit else name


def _table_dims(ds: xr.Dataset) -> tuple[str, ...]:
    if not ds.data_vars:
        raise OutputError("output .csv: the result has no data variables; expected at least one")
    first = next(iter(ds.data_vars.values()))
    dims = tuple(first.dims)
    for name, var in ds.variables.items():
        if not set(var.dims) <= set(dims):
            raise OutputError(
                f"output .csv: variable {name!r} spans {var.dims} beside {first.name!r} over {dims}; a CSV file "
                f"holds one table; expected .nc, .zarr or .json for this result"
            )
    return dims


def split_tables(ds: xr.Dataset) -> dict[str, xr.Dataset]:
    """``ds`` as tables that each fit one CSV file: the data variables grouped by their dimensions.

    Returns ``{"": ds}`` when every variable spans the first one's dimensions or a subset of them (one
    table, as :func:`to_csv` writes it); else one Dataset per distinct set of dimensions, keyed by the
    dimension names joined with ``_`` (``"mode"``, ``"mode_dof"``; ``"scalars"`` for variables without
    dimensions), each with the coordinates its variables use.
    """
    try:
        _table_dims(ds)
        return {"": ds}
    except OutputError:
        pass
    groups: dict[tuple, list] = {}
    for name, var in ds.data_vars.items():
        groups.setdefault(tuple(var.dims), []).append(name)
    tables = {}
    for dims, names in groups.items():
        table = ds[names]
        table = table.drop_vars([c for c in table.coords if not set(table[c].dims) <= set(dims)])
        tables["_".join(dims) or "scalars"] = table
    return tables


def to_csv(ds: xr.Dataset) -> str:
    """The tidy CSV text of ``ds`` (the ``.csv`` format of the module docstring)."""
    dims = _table_dims(ds)
    for d in dims:
        if d not in ds.coords:
            ds = ds.assign_coords({d: np.arange(ds.sizes[d])})
    shape = tuple(ds.sizes[d] for d in dims)
    columns: dict[str, np.ndarray] = {}
    extra = [c for c in ds.coords if c not in dims]
    for name in [*dims, *extra, *ds.data_vars]:
        var = ds[name]
        values = _broadcast(np.asarray(var.values), var.dims, dims, shape)
        unit = _unit(var)
        if np.iscomplexobj(values):
            columns[_header(name + _MAG, unit)] = np.abs(values)
            columns[_header(name + _PHASE, "deg")] = np.degrees(np.angle(values))
        else:
            columns[_header(name, unit)] = values
    lines = [f"# dims = {','.join(dims)}"]
    if extra:
        lines.append(f"# coords = {_spans(ds, extra)}")
    lines.append(f"# variables = {_spans(ds, list(ds.data_vars))}")
    for key, value in ds.attrs.items():
        text = str(value).replace("\n", " ")
        lines.append(f"# {key} = {text}")
    lines.append(",".join(_csv_field(h) for h in columns))
    cells = [_column_text(v) for v in columns.values()]
    lines += map(",".join, zip(*cells))
    return "\n".join(lines) + "\n"


def _spans(ds: xr.Dataset, names: list) -> str:
    return "; ".join(f"{n}({','.join(ds[n].dims)})" for n in names)


def _parse_spans(text: str) -> dict[str, list[str]]:
    out = {}
    for item in filter(None, (t.strip() for t in text.split(";"))):
        name, _, dims = item[:-1].rpartition("(")
        out[name] = [d for d in dims.split(",") if d]
    return out


def _broadcast(values: np.ndarray, var_dims: tuple, dims: tuple, shape: tuple) -> np.ndarray:
    """``values`` over ``var_dims`` spread over the full table ``dims`` and flattened (last dim fastest)."""
    order = [var_dims.index(d) for d in dims if d in var_dims]
    values = np.transpose(values, order) if order else values
    index = tuple(slice(None) if d in var_dims else np.newaxis for d in dims)
    return np.broadcast_to(values[index] if dims else values, shape).reshape(-1)


def _csv_field(text: str) -> str:
    text = str(text)
    if any(c in text for c in ',"\n\r'):
        return '"' + text.replace('"', '""') + '"'
    return text


def _column_text(values: np.ndarray) -> list[str]:
    """The cells of one column. A coordinate broadcast over the table repeats few distinct values, so
    each distinct value is formatted once (floats told apart by their bits: -0.0 is not 0.0)."""
    if values.dtype.kind in "USf" and values.size > 64:
        key = values.astype(float).view(np.uint64) if values.dtype.kind == "f" else values
        distinct, first, inverse = np.unique(key, return_index=True, return_inverse=True)
        if distinct.size * 4 <= values.size:
            text = _column_text(values.reshape(-1)[first])
            return [text[i] for i in inverse.reshape(-1).tolist()]
    if values.dtype.kind == "f":  # repr: the shortest text that reads back to the same float
        text = list(map(repr, values.astype(float).tolist()))
        for i in np.flatnonzero(np.isnan(values)):
            text[i] = ""
        return text
    if values.dtype.kind in "iub":
        return list(map(str, values.astype(int).tolist()))
    return [_csv_field(v) for v in values.tolist()]


def _split_header(text: str) -> tuple[str, str]:
    if text.endswith("]") and " [" in text:
        name, unit = text[:-1].rsplit(" [", 1)
        return name, unit
    return text, ""


def from_csv(text: str) -> xr.Dataset:
    """Inverse of :func:`to_csv`: the Dataset of a tidy CSV text written by railvib."""
    import csv
    import io

    import pandas as pd

    meta: dict[str, str] = {}
    body = []
    for line in text.splitlines():
        if line.startswith("# ") and not body:
            key, _, value = line[2:].partition(" = ")
            meta[key] = value
        else:
            body.append(line)
    dims = [d for d in meta.pop("dims", "").split(",") if d]
    extra = _parse_spans(meta.pop("coords", ""))
    spans = extra | _parse_spans(meta.pop("variables", ""))
    header = next(csv.reader([body[0]]))
    names, units = zip(*(_split_header(h) for h in header))
    frame = pd.read_csv(io.StringIO("\n".join(body[1:])), header=None, names=list(names), keep_default_na=False,
                        na_values=[""])
    if dims:  # in the order written (to_xarray sorts each index)
        ds = frame.set_index(dims).to_xarray().reindex({d: pd.unique(frame[d]) for d in dims})
    else:
        ds = xr.Dataset({n: ((), frame[n].iloc[0]) for n in names})
    for name, unit in zip(names, units):
        if unit and name in ds.variables:
            ds[name].attrs["units"] = unit
    for name in list(ds.data_vars):
        if name.endswith(_MAG) and name[: -len(_MAG)] + _PHASE in ds:
            base = name[: -len(_MAG)]
            z = ds[name] * np.exp(1j * np.radians(ds[base + _PHASE]))
            ds = ds.drop_vars([name, base + _PHASE]).assign({base: z.assign_attrs(ds[name].attrs)})
    for name, own in spans.items():  # each variable back on its own dimensions
        if name not in ds.variables:
            continue
        var = ds[name].isel({d: 0 for d in ds[name].dims if d not in own}, drop=True).transpose(*own)
        ds = ds.drop_vars(name)
        ds = ds.assign_coords({name: var}) if name in extra else ds.assign({name: var})
    ds.attrs.update(meta)
    return ds


# -- json ----------------------------------------------------------------------------------------------
def _plain(obj):
    """JSON-ready copy: numpy scalars to Python, NaN/inf to None, tuples to lists."""
    if isinstance(obj, dict):
        return {str(k): _plain(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_plain(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return _plain(obj.tolist())
    if isinstance(obj, np.generic):
        obj = obj.item()
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    if isinstance(obj, (str, int, float, bool)) or obj is None:
        return obj
    return str(obj)


def _variable(var: xr.DataArray) -> dict:
    values = np.asarray(var.values)
    if np.iscomplexobj(values):
        data = {"real": values.real.tolist(), "imag": values.imag.tolist()}
    elif values.dtype.kind == "M":
        data = values.astype(str).tolist()
    else:
        data = values.tolist()
    return {"dims": list(var.dims), "attrs": _plain(dict(var.attrs)), "data": _plain(data)}


def to_json_dict(ds: xr.Dataset) -> dict:
    """The ``.json`` form of ``ds`` (see the module docstring)."""
    return {
        "attrs": _plain(dict(ds.attrs)),
        "coords": {str(k): _variable(v) for k, v in ds.coords.items()},
        "data_vars": {str(k): _variable(v) for k, v in ds.data_vars.items()},
    }


def _array(entry: dict) -> tuple:
    data = entry["data"]
    if isinstance(data, dict) and set(data) == {"real", "imag"}:
        values = np.asarray(_nan(data["real"]), dtype=float) + 1j * np.asarray(_nan(data["imag"]), dtype=float)
    else:
        values = np.asarray(_nan(data))
    return (entry["dims"], values, entry.get("attrs", {}))


def _nan(data):
    if isinstance(data, list):
        return [_nan(v) for v in data]
    return math.nan if data is None else data


def from_json_dict(obj: dict) -> xr.Dataset:
    """Inverse of :func:`to_json_dict`."""
    coords = {k: _array(v) for k, v in obj.get("coords", {}).items()}
    data_vars = {k: _array(v) for k, v in obj.get("data_vars", {}).items()}
    return xr.Dataset(data_vars, coords=coords, attrs=obj.get("attrs", {}))
