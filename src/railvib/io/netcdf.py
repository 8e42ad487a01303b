"""Saving results: whole files or nothing.

Complex variables are stored as ``NAME__real`` and ``NAME__imag`` (NetCDF has no complex type) and
joined again by :func:`load_dataset`; object (string) variables become fixed strings. The file is
written to a temporary name beside the target and renamed into place, so a reader never sees half a
file.

Format: classic NetCDF (NetCDF3, 64-bit offsets, scipy's writer) wherever the dataset fits it without
loss, which is every result railvib computes: floats, int8/16/32, booleans, strings, numeric and text
attributes, and int64 values within the int32 range (NetCDF3 has no int64: such variables are listed in
the ``int64_variables`` attribute and read back as int64). It takes a few milliseconds a file, against
about 0.1 s for NetCDF4/HDF5 through h5netcdf. Anything else (unsigned or larger integers, lists of
strings in attributes, dates) is written as NetCDF4 by h5netcdf when installed (``railvib[io]``).
:func:`load_dataset` reads either, by the file's signature; any NetCDF reader reads both.
"""

from __future__ import annotations

import contextlib
import functools
import numbers
import sys
from pathlib import Path

import numpy as np
import xarray as xr

from railvib.errors import AnalysisError
from railvib.io.atomic import atomic_path

_RE, _IM = "__real", "__imag"
_NOTE = "complex_values"
_INT64 = "int64_variables"
_I32 = np.iinfo(np.int32)


def _engine() -> str:
    try:
        import h5netcdf  # noqa: F401

        return "h5netcdf"
    except ImportError:
        return "scipy"


def encode(ds: xr.Dataset) -> xr.Dataset:
    """A copy of ``ds`` with complex variables split and strings made fixed-width."""
    out = ds.copy()
    split = []
    for name in list(out.variables):
        var = out[name]
        if np.iscomplexobj(var.values):
            if name in out.coords:
                raise AnalysisError(f"variable {name!r}: complex coordinates cannot be saved")
            out[name + _RE] = var.real.assign_attrs(var.attrs)
            out[name + _IM] = var.imag.assign_attrs(var.attrs)
            out = out.drop_vars(name)
            split.append(str(name))
        elif var.dtype == object:
            out[name] = var.astype(str)
    for k, v in list(out.attrs.items()):
        if isinstance(v, bool):
            out.attrs[k] = int(v)
        elif v is None:
            out.attrs[k] = ""
    if split:  # a reader with plain xarray learns how to get the complex values back
        out.attrs[_NOTE] = (f"complex variables {', '.join(split)} are stored as NAME{_RE} and NAME{_IM}; "
                            "railvib.load_result(path) joins them")
    return out


def decode(ds: xr.Dataset) -> xr.Dataset:
    """Inverse of :func:`encode`."""
    out = ds
    if _NOTE in out.attrs:
        out = out.copy()
        del out.attrs[_NOTE]
    for name in list(ds.data_vars):
        if name.endswith(_RE) and name[: -len(_RE)] + _IM in ds:
            base = name[: -len(_RE)]
            out = out.assign({base: (ds[name] + 1j * ds[base + _IM]).assign_attrs(ds[name].attrs)})
            out = out.drop_vars([name, base + _IM])
    return out


def _fits_attr(value) -> bool:
    """True for an attribute value NetCDF3 stores as it is (text, a number, numbers)."""
    if isinstance(value, str):
        return True
    if isinstance(value, (bool, np.bool_)):
        return False
    if isinstance(value, numbers.Number):
        return not isinstance(value, numbers.Integral) or _I32.min <= int(value) <= _I32.max
    if isinstance(value, (list, tuple, np.ndarray)):
        arr = np.asarray(value)
        return arr.ndim == 1 and arr.size > 0 and (arr.dtype.kind == "f" or (
            arr.dtype.kind == "i" and _I32.min <= arr.min() and arr.max() <= _I32.max))
    return False


@functools.cache
def _reserved() -> frozenset[str]:
    """Names scipy's writer keeps on its file and variable objects: an attribute of one of these names
    would overwrite them (scipy sets attributes as Python attributes)."""
    import io

    from scipy.io import netcdf_file

    f = netcdf_file(io.BytesIO(), "w")
    names = set(dir(f)) | set(dir(f.createVariable("x", "d", ())))
    f.fp = io.BytesIO()  # nothing to write
    return frozenset(names)


def classic(ds: xr.Dataset) -> xr.Dataset | None:
    """``ds`` (as :func:`encode` gives it) ready for NetCDF3 without loss, or None where it does not fit
    (see the module notes)."""
    reserved = _reserved()
    if reserved & {str(k) for k in ds.attrs} or any(reserved & {str(k) for k in v.attrs} for v in ds.variables.values()):
        return None
    wide = []
    for name, var in ds.variables.items():
        kind, size = var.dtype.kind, var.dtype.itemsize
        if kind == "i" and size == 8:
            values = var.values
            if values.size and not (_I32.min <= values.min() and values.max() <= _I32.max):
                return None
            wide.append(str(name))
        elif not (kind in "fbUS" or (kind == "i" and size <= 4)) or var.chunks is not None or 0 in var.shape:
            return None
        if not all(_fits_attr(v) for v in var.attrs.values()):
            return None
    if not all(_fits_attr(v) for v in ds.attrs.values()) or _INT64 in ds.attrs:
        return None
    if not wide:
        return ds
    out = ds.copy()
    out.attrs[_INT64] = " ".join(wide)
    return out


@contextlib.contextmanager
def _without_distributed():
    """xarray's writer asks dask which scheduler runs, and that imports ``distributed`` (0.5 s). A process
    that has not imported it runs no distributed client, so the answer is the same without the import."""
    if "distributed" in sys.modules or "dask" not in sys.modules:
        yield
        return
    blocked = ("distributed", "dask.distributed")
    for name in blocked:
        sys.modules.setdefault(name, None)  # `import` raises ImportError
    try:
        yield
    finally:
        for name in blocked:
            if sys.modules.get(name, 0) is None:
                del sys.modules[name]


def save_dataset(ds: xr.Dataset, path: str | Path) -> Path:
    """Write ``ds`` to NetCDF at ``path`` atomically (temporary file, then rename); NetCDF3 where it fits
    (see the module notes)."""
    path = Path(path)
    encoded = encode(ds)
    small = classic(encoded)
    with atomic_path(path) as tmp, _without_distributed():
        try:
            if small is not None:
                small.to_netcdf(tmp, engine="scipy", format="NETCDF3_64BIT")
        except (TypeError, ValueError):  # something the checks above did not foresee: NetCDF4
            small = None
        if small is None:
            encoded.to_netcdf(tmp, engine=_engine())
    return path


def _engine_of(path: Path) -> str:
    """The engine that reads ``path``: scipy for classic NetCDF (signature ``CDF``), else the NetCDF4 one."""
    with open(path, "rb") as fh:
        return "scipy" if fh.read(3) == b"CDF" else _engine()


def load_dataset(path: str | Path) -> xr.Dataset:
    """Read a file written by :func:`save_dataset`."""
    with xr.open_dataset(path, engine=_engine_of(Path(path))) as ds:
        ds = ds.load()
    wide = str(ds.attrs.get(_INT64, "")).split()
    if wide:
        ds = ds.assign({n: ds[n].astype(np.int64) for n in wide if n in ds.data_vars})
        ds = ds.assign_coords({n: ds[n].astype(np.int64) for n in wide if n in ds.coords})
        ds.attrs = {k: v for k, v in ds.attrs.items() if k != _INT64}
    return decode(ds)
