"""Private helpers shared by the track modules: two-column CSV reading and band integrals."""

from __future__ import annotations

import csv
import math
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from railvib.errors import SpecError

# Gauss-Legendre nodes on [-1, 1] used per panel/bin.
_GL_X, _GL_W = np.polynomial.legendre.leggauss(6)


def read_two_columns(path: str | Path, what: str) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Read a two-column numeric CSV file (comma or whitespace separated).

    Blank lines and lines starting with ``#`` are skipped; one non-numeric header line is allowed
    before the first data row. Raises :class:`SpecError` naming the file, the line and the problem.
    """
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except OSError as exc:
        raise SpecError(f"{what} file '{p}': cannot be read ({exc.strerror or exc})") from None
    first: list[float] = []
    second: list[float] = []
    header_seen = False
    for lineno, row in enumerate(csv.reader(text.splitlines()), start=1):
        cells = [c.strip() for c in row]
        if len(cells) == 1:
            cells = cells[0].split()
        cells = [c for c in cells if c]
        if not cells or cells[0].startswith("#"):
            continue
        try:
            values = [float(c) for c in cells]
        except ValueError:
            if not first and not header_seen:
                header_seen = True
                continue
            raise SpecError(
                f"{what} file '{p}' line {lineno}: {','.join(cells)!r} is not two numbers"
            ) from None
        if len(values) != 2:
            raise SpecError(f"{what} file '{p}' line {lineno}: {len(values)} columns, expected 2")
        if not all(math.isfinite(v) for v in values):
            raise SpecError(f"{what} file '{p}' line {lineno}: {values} must be finite numbers")
        first.append(values[0])
        second.append(values[1])
    return np.asarray(first), np.asarray(second)


def bin_integrals(
    func: Callable[[NDArray[np.float64]], NDArray[np.float64]],
    edges: NDArray[np.float64],
) -> NDArray[np.float64]:
    """Integral of ``func`` over each interval ``[edges[i], edges[i+1]]`` (6-point Gauss-Legendre)."""
    a = edges[:-1, None]
    b = edges[1:, None]
    half = 0.5 * (b - a)
    x = 0.5 * (a + b) + half * _GL_X[None, :]
    return (func(x) * _GL_W[None, :]).sum(axis=1) * half[:, 0]


def band_integral(
    func: Callable[[NDArray[np.float64]], NDArray[np.float64]],
    lo: float,
    hi: float,
    breakpoints: Sequence[float] = (),
    panels: int = 400,
) -> float:
    """``∫_lo^hi func(n) dn`` on log-spaced panels, with extra panel edges at ``breakpoints``."""
    edges = np.geomspace(lo, hi, panels + 1)
    inner = [b for b in breakpoints if lo < b < hi]
    if inner:
        edges = np.unique(np.concatenate([edges, inner]))
    return float(bin_integrals(func, edges).sum())
