"""xarray's dask probes, answered without importing dask while nothing has imported it.

For every array it wraps, xarray asks whether it is a dask array (``array_type("dask")``, which imports
``dask.array``) or a dask collection (``is_dask_collection``, which imports ``dask.base``), and before
writing NetCDF which dask scheduler is active (``get_dask_scheduler``, which imports dask and tries
``dask.distributed``): 0.5-1 s on a study that holds numpy arrays only. No object can be a dask array or
collection, and no scheduler can be chosen in code, before dask is imported, so until then the answers
are "no" and dask's default, ``"threaded"`` (what xarray's probe returns with no scheduler set; it only
decides the file lock and, for chunked data, closing after each write), without the import. From the
moment anything imports dask, xarray's own probes answer (the dask array type is read then, so a dask
array made later is still recognised).

Only xarray's private probe cache and three module functions are touched, and only where they have the
names this was written against (xarray 2024-2026); anything else leaves xarray as it is.
"""

from __future__ import annotations

import sys

_INSTALLED: list[bool] = []


class _DaskProbe:
    """Stands in for xarray's ``DuckArrayModule("dask")`` until dask is imported."""

    def __init__(self, pycompat) -> None:
        self._pycompat = pycompat

    def _real(self):
        real = self._pycompat.DuckArrayModule("dask")
        self._pycompat._cached_duck_array_modules["dask"] = real  # from now on xarray's own entry
        return real

    @property
    def type(self) -> tuple[type, ...]:
        if "dask.array" not in sys.modules:
            return ()
        return self._real().type

    def __getattr__(self, name: str):  # module, version, available: xarray's answer, dask imported
        return getattr(self._real(), name)


def _dask_installed() -> bool:
    import importlib.util

    return importlib.util.find_spec("dask") is not None


def install() -> bool:
    """Put the probes in place (once per process); False where xarray is not the expected shape or dask
    is already imported (then nothing is changed)."""
    if _INSTALLED:
        return _INSTALLED[0]
    ok = False
    try:
        from xarray.namedarray import pycompat, utils
    except ImportError:
        pycompat = utils = None
    try:
        from xarray.backends import locks, writers
    except ImportError:
        locks = writers = None
    cache = getattr(pycompat, "_cached_duck_array_modules", None)
    probe = getattr(utils, "is_dask_collection", None)
    scheduler = getattr(locks, "get_dask_scheduler", None)
    if isinstance(cache, dict) and callable(probe) and callable(scheduler) and hasattr(pycompat, "DuckArrayModule") \
            and getattr(writers, "get_dask_scheduler", None) is scheduler \
            and "dask" not in sys.modules and "dask" not in cache:
        cache["dask"] = _DaskProbe(pycompat)

        def is_dask_collection(x: object) -> bool:
            return "dask" in sys.modules and probe(x)

        def get_dask_scheduler(get=None, collection=None) -> str | None:
            if "dask" not in sys.modules and get is None and collection is None:
                return "threaded" if _dask_installed() else None
            return scheduler(get, collection)

        utils.is_dask_collection = is_dask_collection
        locks.get_dask_scheduler = writers.get_dask_scheduler = get_dask_scheduler
        ok = True
    _INSTALLED.append(ok)
    return ok
