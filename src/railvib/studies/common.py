"""What a study returns, and how it is written."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import xarray as xr

from railvib.analysis.digital_filter import welch as welch_psd  # noqa: F401 (the studies' name)
from railvib.io.netcdf import save_dataset
from railvib.io.outdir import inside, staged_directory
from railvib.studies import _lazy_dask

_lazy_dask.install()  # a study's Datasets hold numpy arrays: xarray need not import dask to see it


@dataclass(frozen=True)
class Finding:
    """One of the paper's claims and whether railvib's data bear it out, with the numbers."""

    claim: str
    holds: bool
    evidence: str

    def text(self) -> str:
        verdict = "HOLDS" if self.holds else "DOES NOT HOLD"
        return f"- [{verdict}] {self.claim}\n    {self.evidence}"


@dataclass(frozen=True, eq=False)
class StudyResult:
    """Datasets, figure builders and findings of one study."""

    name: str
    title: str
    data: dict[str, xr.Dataset]
    findings: tuple[Finding, ...]
    figures: dict[str, Callable[[], object]] = field(default_factory=dict)
    notes: tuple[str, ...] = ()

    def findings_text(self) -> str:
        lines = [f"railvib study {self.name}: {self.title}", ""]
        lines += [f.text() for f in self.findings]
        if self.notes:
            lines += ["", "Notes:"] + [f"- {n}" for n in self.notes]
        return "\n".join(lines) + "\n"

    def write(self, directory: str | Path, figures: bool = True) -> list[Path]:
        """Write NetCDF files, PNG figures and ``findings.txt`` into ``directory`` (whole or nothing)."""
        import shutil

        from railvib.progress import job
        from railvib.report.figures import FigureDrawer

        directory = Path(directory)
        # the figures are drawn by the report's drawer: in a forked worker beside this process, which
        # writes the data files meanwhile and then draws the figures left (one process where forking
        # does not pay)
        with FigureDrawer(enabled=figures) as drawer, staged_directory(directory) as tmp:
            drawer.add(self.figures)
            drawer.start()
            for key, ds in self.data.items():
                save_dataset(ds, inside(tmp, f"{key}.nc"))
            if figures:
                with job(f"{self.name} figures", len(self.figures), "figures") as bar:
                    for key, png in zip(self.figures, drawer.finish(bar)):
                        shutil.move(png, inside(tmp, f"{key}.png"))
            (tmp / "findings.txt").write_text(self.findings_text(), encoding="utf-8")
            names = sorted(p.name for p in tmp.iterdir())
        return [directory / n for n in names]


def band_rms(values: np.ndarray, freq: np.ndarray, band: tuple[float, float], axis: int = -1) -> np.ndarray:
    """r.m.s. over a band of a spectrum sampled on a uniform grid (mean of |v|² over the band, square-rooted)."""
    sel = (freq >= band[0]) & (freq <= band[1])
    return np.sqrt(np.mean(np.abs(np.compress(sel, values, axis=axis)) ** 2, axis=axis))


def suspension_frequency(stiffness_total: float, mass: float) -> float:
    """Bounce frequency of a mass on a rigid base, Hz."""
    return float(np.sqrt(stiffness_total / mass) / (2 * np.pi))
