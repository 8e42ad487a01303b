"""Modal analysis: natural frequencies, damped modes, labels and kinetic-energy shares.

Damped modes come from the eigenvalues λ of the first-order system (so non-symmetric 3D systems
work too): natural frequency |λ|/2π, damping ratio −Re λ/|λ|. Each mode is labelled by the body
with the largest share of kinetic energy and, within it, the DOF with the largest share
(``"carbody bending 1"``, ``"transformer bounce"``). Overdamped roots (real λ) are not modes of
vibration; they are counted in the result's attrs. Undamped frequencies (the eigenproblem K φ = ω² M φ,
on the symmetric part of K) are given beside them.

Internal states (Maxwell branches) are part of the first-order system, so their effect on the damped
modes is exact; their relaxation roots are real (counted as overdamped). They carry no kinetic energy.
The undamped frequencies condense them out statically (branches relaxed, carrying no force).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla
import xarray as xr

from railvib.core.system import LinearSystem

#: A root counts as rigid (zero frequency) below this many Hz.
RIGID_TOL_HZ = 1e-6


@dataclass(frozen=True, eq=False)
class Modes:
    """Modes of a system as a labelled Dataset.

    Variables: ``frequency_hz``, ``damped_frequency_hz``, ``damping_ratio``, ``undamped_frequency_hz``,
    ``label`` (dim ``mode``); ``energy`` (``mode``, ``body``); ``shape_real``/``shape_imag``
    (``mode``, ``dof``), normalised so the DOF with the largest kinetic energy is 1.
    """

    data: xr.Dataset

    def __len__(self) -> int:
        return self.data.sizes["mode"]

    @property
    def frequency_hz(self) -> np.ndarray:
        return self.data["frequency_hz"].values

    @property
    def damping_ratio(self) -> np.ndarray:
        return self.data["damping_ratio"].values

    @property
    def labels(self) -> list[str]:
        return [str(v) for v in self.data["label"].values]

    @property
    def shapes(self) -> np.ndarray:
        """Complex mode shapes, (mode, dof)."""
        return self.data["shape_real"].values + 1j * self.data["shape_imag"].values

    def energy(self, mode: int) -> dict[str, float]:
        e = self.data["energy"].isel(mode=mode)
        return {str(b): float(v) for b, v in zip(e["body"].values, e.values)}

    def find(self, label: str) -> int:
        """Index of the first (lowest) mode with this label."""
        from railvib.errors import ModelError, nearest

        labels = self.labels
        if label not in labels:
            raise ModelError(f"mode {label!r} not found; {nearest(label, labels)}")
        return labels.index(label)

    def to_records(self) -> list[dict]:
        """The JSON shape of ``railvib modes --json``."""
        return [
            {"frequency_hz": float(f), "damping_ratio": float(z), "label": lab, "energy": self.energy(i)}
            for i, (f, z, lab) in enumerate(zip(self.frequency_hz, self.damping_ratio, self.labels))
        ]

    def along(self, system: LinearSystem, x: np.ndarray, body: str = "carbody", direction: str = "z") -> xr.DataArray:
        """Real part of each mode's displacement along a body (``BODY@X`` outputs), (mode, x)."""
        q = "displacement" if direction == "z" else f"displacement.{direction}"
        rows = system.output_set([f"{q}:{body}@{xi:.6g}" for xi in x]).sd
        vals = (self.shapes @ rows.T).real
        return xr.DataArray(vals, dims=("mode", "x"), coords={"mode": self.data["mode"].values, "x": np.asarray(x)},
                            attrs={"units": "1", "long_name": f"mode shape along the {body}", "x_units": "m"})

    def plot(self, system: LinearSystem, length: float, **kwargs):
        """Carbody mode shapes (``length``: the carbody length, m); returns a matplotlib Figure."""
        from railvib.plotting.modes import plot_mode_shapes

        return plot_mode_shapes(self, system, length, **kwargs)


def _labels(energy_dof: np.ndarray, dof_body: Sequence[str], dof_motion: Sequence[str], bodies: Sequence[str]):
    body_arr = np.asarray(dof_body)
    out = []
    for e in energy_dof:
        shares = np.array([e[body_arr == b].sum() for b in bodies])
        b = bodies[int(np.argmax(shares))]
        idx = np.flatnonzero(body_arr == b)
        d = idx[int(np.argmax(e[idx]))]
        out.append(f"{b} {dof_motion[d]}")
    seen: dict[str, int] = {}
    unique = []
    for lab in out:  # a second mode with the same label gets a number, so names stay unique
        seen[lab] = seen.get(lab, 0) + 1
        unique.append(lab if seen[lab] == 1 else f"{lab} ({seen[lab]})")
    return unique


def modal_analysis(system: LinearSystem) -> Modes:
    """Damped and undamped modes of ``system``, sorted by natural frequency."""
    n = system.n
    m, c, k = system.m, system.c, system.k
    if system.n_internal:
        a = system.state_matrix()
    else:
        a = np.block([[np.zeros((n, n)), np.eye(n)], [-np.linalg.solve(m, k), -np.linalg.solve(m, c)]])
    lam, vec = np.linalg.eig(a)
    scale = np.maximum(np.abs(lam), 1.0)
    oscillating = lam.imag > 1e-9 * scale
    rigid = np.abs(lam) < 2 * np.pi * RIGID_TOL_HZ
    # a rigid-body mode gives a double zero root: keep one per pair
    rigid_idx = np.flatnonzero(rigid)[::2]
    keep = np.concatenate([rigid_idx, np.flatnonzero(oscillating & ~rigid)])
    n_overdamped = int(np.sum((np.abs(lam.imag) <= 1e-9 * scale) & ~rigid))
    lam, psi = lam[keep], vec[:n, keep]
    wn = np.abs(lam)
    order = np.argsort(wn, kind="stable")
    lam, psi, wn = lam[order], psi[:, order], wn[order]
    zeta = np.where(wn > 0, -lam.real / np.where(wn > 0, wn, 1.0), 0.0)
    # kinetic energy per DOF (diagonal of M; exact for the block-diagonal body mass matrices)
    e_dof = (np.abs(psi.T) ** 2) * np.diag(m)
    total = e_dof.sum(axis=1, keepdims=True)
    e_dof /= np.where(total > 0, total, 1.0)
    bodies = list(system.bodies) or sorted(set(system.dof_body))
    body_arr = np.asarray(system.dof_body)
    energy = np.stack([e_dof[:, body_arr == b].sum(axis=1) for b in bodies], axis=1)
    ref = np.argmax(e_dof, axis=1)
    psi = psi / psi[ref, np.arange(psi.shape[1])]
    labels = _labels(e_dof, system.dof_body, system.dof_motion, bodies)
    ksym, msym = 0.5 * (k + k.T), m
    if system.n_internal:  # internal states relaxed: statically condensed out (a branch then carries no force)
        ns = system.n_second
        ksym = ksym[:ns, :ns] - ksym[:ns, ns:] @ np.linalg.solve(ksym[ns:, ns:], ksym[ns:, :ns])
        msym = m[:ns, :ns]
    w2 = sla.eigh(ksym, msym, eigvals_only=True)
    undamped = np.sqrt(np.clip(w2, 0.0, None)) / (2 * np.pi)
    nm = len(lam)
    und = np.full(nm, np.nan)
    und[: min(nm, undamped.size)] = undamped[: min(nm, undamped.size)]
    ds = xr.Dataset(
        {
            "frequency_hz": ("mode", wn / (2 * np.pi), {"units": "Hz", "long_name": "natural frequency |lambda|/2pi"}),
            "damped_frequency_hz": ("mode", lam.imag / (2 * np.pi), {"units": "Hz"}),
            "damping_ratio": ("mode", zeta, {"units": "1"}),
            "undamped_frequency_hz": ("mode", und, {"units": "Hz", "long_name": "undamped frequency, ascending"}),
            "label": ("mode", np.array(labels, dtype=object)),
            "energy": (("mode", "body"), energy, {"units": "1", "long_name": "kinetic energy share"}),
            "shape_real": (("mode", "dof"), psi.T.real),
            "shape_imag": (("mode", "dof"), psi.T.imag),
        },
        coords={"mode": np.arange(1, nm + 1), "body": bodies, "dof": list(system.dofs)},
        attrs={"overdamped_roots": n_overdamped, "title": "modes",
               **({"hysteretic": "left out: hysteretic damping is frequency-domain only"} if system.hysteretic else {})},
    )
    return Modes(ds)
