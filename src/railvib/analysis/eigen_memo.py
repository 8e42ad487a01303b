"""Eigen-decompositions remembered by the content of their matrices.

A vehicle's frequency responses are asked for again and again on one system (other outputs, other
inputs, another frequency grid): its modes do not change, and their eigensolution is the largest
part of a small model's modal FRF. :func:`memo` keeps the result of a decomposition under a digest of
the bytes of its input matrices, so a changed matrix (a new design point, an array edited in place)
is a new key and never a stale result.

The memory is bounded (:data:`MAX_BYTES`, least recently used first out); results larger than a
quarter of it are not kept. Stored arrays are read-only: callers copy what they hand on.
"""

from __future__ import annotations

import hashlib
import threading
from collections import OrderedDict
from collections.abc import Callable

import numpy as np

__all__ = ["MAX_BYTES", "clear", "memo"]

MAX_BYTES = 64 * 2**20
"""Largest total size of the remembered results (bytes)."""

_store: OrderedDict[tuple, tuple] = OrderedDict()
_sizes: dict[tuple, int] = {}
_total = 0  # bytes in _store
_lock = threading.Lock()


def _digest(kind: str, arrays: tuple[np.ndarray, ...]) -> tuple:
    """The cache key: the kind, each array's shape and type (compared exactly), and the SHA-1 of their
    bytes (a cache key, not a signature: SHA-1 is the fastest of hashlib's on CPUs with SHA
    instructions, and on others about blake2b's speed)."""
    h = hashlib.sha1(usedforsecurity=False)
    for a in arrays:
        h.update(a if a.flags.c_contiguous else np.ascontiguousarray(a))
    return kind, tuple([(a.shape, a.dtype) for a in arrays]), h.digest()


def memo(kind: str, arrays: tuple[np.ndarray, ...], compute: Callable[[], tuple]) -> tuple:
    """``compute()``'s tuple for these input ``arrays``, computed once per content.

    Parameters
    ----------
    kind
        Name of the decomposition (part of the key: two decompositions of one matrix differ).
    arrays
        The inputs the result depends on, all of them.
    compute
        Zero-argument function of ``arrays`` returning a tuple of arrays and scalars.

    Returns
    -------
    tuple
        The result; its arrays are read-only and shared between callers.
    """
    global _total
    key = _digest(kind, arrays)
    with _lock:
        hit = _store.get(key)
        if hit is not None:
            _store.move_to_end(key)
            return hit
    result, size = [], 0
    for x in compute():
        if isinstance(x, np.ndarray):
            if x.base is not None:  # a view: a copy, so the memory does not keep (or share) its base
                x = x.copy()
            x.flags.writeable = False
            size += x.nbytes
        result.append(x)
    result = tuple(result)
    if size <= MAX_BYTES // 4:
        with _lock:
            if key not in _store:
                _store[key], _sizes[key] = result, size
                _total += size
                while _total > MAX_BYTES:
                    old, _ = _store.popitem(last=False)
                    _total -= _sizes.pop(old)
    return result


def clear() -> None:
    """Forget every remembered decomposition (benchmarks time the first call with it)."""
    global _total
    with _lock:
        _store.clear()
        _sizes.clear()
        _total = 0
