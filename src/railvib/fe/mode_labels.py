"""Mode families of a beam-like body from its shapes: vertical/lateral bending, torsion, rhombus, ...

The body is cut into cross-sections (nodes of equal x). In each section the in-plane motion (uy, uz) of a
mode is fitted, mass-weighted, by an affine field about the section's centre of mass (yc, zc)::

    [uy, uz] = [ty, tz] + A [y - yc, z - zc]

and split into parts with a meaning: translation tz (vertical bending), ty (lateral bending), the
antisymmetric part θ = (A₂₁ - A₁₂)/2 (torsion), the symmetric shear (A₁₂ + A₂₁)/2 (rhombus: the section
becomes a parallelogram), the normal strains A₁₁, A₂₂ (breathing). What the affine field leaves
(panel bending) and the axial motion ux are "other". The family is the part with the largest kinetic
energy Σ m |u|² over all sections. Sections with fewer than three nodes (a beam) get translations only.
"""

from __future__ import annotations

import numpy as np

FAMILIES = ("vertical bending", "lateral bending", "torsion", "rhombus", "breathing", "other")


def family_energies(node_xyz: np.ndarray, shapes: np.ndarray, node_mass: np.ndarray,
                    x_tol: float = 1e-6) -> np.ndarray:
    """(n, 6) share of each family in the kinetic energy of each mode (rows sum to 1), see FAMILIES."""
    xyz = np.asarray(node_xyz, dtype=float)
    phi = np.asarray(shapes, dtype=float)
    m = np.asarray(node_mass, dtype=float)
    n = phi.shape[2]
    energy = np.zeros((n, len(FAMILIES)))
    energy[:, 5] += np.einsum("p,pn->n", m, phi[:, 0, :] ** 2)  # axial: other
    keys = np.round(xyz[:, 0] / x_tol).astype(np.int64)
    for key in np.unique(keys):
        s = np.flatnonzero(keys == key)
        ms = m[s]
        if ms.sum() <= 0:
            continue
        uy, uz = phi[s, 1, :], phi[s, 2, :]
        total = np.einsum("p,pn->n", ms, uy**2 + uz**2)
        yc, zc = np.average(xyz[s, 1], weights=ms), np.average(xyz[s, 2], weights=ms)
        dy, dz = xyz[s, 1] - yc, xyz[s, 2] - zc
        ty, tz = np.average(uy, axis=0, weights=ms), np.average(uz, axis=0, weights=ms)
        msum = ms.sum()
        energy[:, 0] += msum * tz**2
        energy[:, 1] += msum * ty**2
        fitted = msum * (ty**2 + tz**2)
        span = max(np.ptp(dy), np.ptp(dz))
        if s.size >= 3 and np.linalg.matrix_rank(np.column_stack([dy, dz]), tol=1e-9 * max(span, 1e-30)) == 2:
            g = np.column_stack([dy, dz]) * np.sqrt(ms)[:, None]
            ay = np.linalg.lstsq(g, (uy - ty) * np.sqrt(ms)[:, None], rcond=None)[0]  # (2, n): A11, A12
            az = np.linalg.lstsq(g, (uz - tz) * np.sqrt(ms)[:, None], rcond=None)[0]  # A21, A22
            a11, a12, a21, a22 = ay[0], ay[1], az[0], az[1]
            r2 = np.sum(ms * (dy**2 + dz**2))  # |(-dz, dy)|² = |(dz, dy)|²
            energy[:, 2] += ((a21 - a12) / 2) ** 2 * r2  # rigid rotation of the section
            energy[:, 3] += ((a12 + a21) / 2) ** 2 * r2  # shear distortion (rhombus)
            energy[:, 4] += np.einsum("p,pn->n", ms, np.outer(dy, a11) ** 2 + np.outer(dz, a22) ** 2)
            fy = np.outer(dy, a11) + np.outer(dz, a12)
            fz = np.outer(dy, a21) + np.outer(dz, a22)
            fitted = fitted + np.einsum("p,pn->n", ms, fy**2 + fz**2)
        energy[:, 5] += np.maximum(total - fitted, 0.0)
    tot = energy.sum(axis=1, keepdims=True)
    return energy / np.where(tot > 0, tot, 1.0)


def mode_families(node_xyz, shapes, node_mass) -> np.ndarray:
    """(n,) family name of each mode (the one of largest energy share)."""
    return np.array(FAMILIES, dtype=object)[np.argmax(family_energies(node_xyz, shapes, node_mass), axis=1)]


def ordinal(k: int) -> str:
    """1 -> '1st', 2 -> '2nd', 11 -> '11th'."""
    suffix = "th" if 10 <= k % 100 <= 20 else {1: "st", 2: "nd", 3: "rd"}.get(k % 10, "th")
    return f"{k}{suffix}"


def ordinal_labels(families) -> np.ndarray:
    """Number the modes of each family in order: ['1st torsion', '1st vertical bending', '2nd torsion']."""
    count: dict[str, int] = {}
    out = []
    for fam in families:
        count[fam] = count.get(fam, 0) + 1
        out.append(f"{ordinal(count[fam])} {fam}")
    return np.array(out, dtype=str)
