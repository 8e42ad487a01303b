"""Carbody flexibility for the 3D model: an analytic 3D beam, or FE modes from a modal file.

The beam is uniform and free–free along the carbody (x from the front end, ``x = L/2 − r_x``), its
axis through the centre of gravity:

* vertical bending (EI, the vertical spec's ``bending_stiffness``): ``u_z = φ_n(x)``,
  ``u_x = r_z φ_n'(x)`` (the section turns with the slope);
* lateral bending (``EI_z``): ``u_y = φ_n(x)``, ``u_x = r_y φ_n'(x)``;
* torsion (``GJ``) about the beam axis: twist ``θ_n(x) = √2 cos(nπx/L)``, ``u_y = −r_z θ``,
  ``u_z = r_y θ``, ``f_n = n/(2L) √(GJ L / I_xx)``.

φ_n are the free–free Euler–Bernoulli shapes of :mod:`railvib.carbody.beam` (``∫φ² dx = L``), so the
bending modal mass is the carbody mass; the twist has ``∫θ² dx = L`` and modal mass ``I_xx``. All
modes are orthogonal to the rigid-body motion (the core's assumption). Rotary inertia of the
sections and warping are neglected (Euler–Bernoulli, St-Venant torsion).

Or FE modes from a modal file (``flexibility = "file"``), or the built-in shell carbody
(``flexibility = "shell"``, :mod:`railvib.models.carbody_shell3d`).
"""

from __future__ import annotations

import math
from functools import partial

import numpy as np

from railvib.carbody import beam
from railvib.core.body import ModalBasis
from railvib.errors import SpecError


def _shape(r: np.ndarray, length: float, n_v: int, n_l: int, n_t: int, roots_v: np.ndarray,
           roots_l: np.ndarray) -> np.ndarray:
    r = np.asarray(r, float)
    x = length / 2 - r[0]
    out = np.zeros((3, n_v + n_l + n_t))
    for roots, n, axis, at in ((roots_v, n_v, 2, 0), (roots_l, n_l, 1, n_v)):
        if n:
            phi, dphi = _beam(x, length, roots)
            out[axis, at: at + n] = phi
            out[0, at: at + n] = r[axis] * dphi
    if n_t:
        k = np.arange(1, n_t + 1)
        theta = math.sqrt(2.0) * np.cos(k * math.pi * x / length)
        out[1, n_v + n_l:] = -r[2] * theta
        out[2, n_v + n_l:] = r[1] * theta
    return out


def _beam(x: float, length: float, roots: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """φ_n(x) and φ_n'(x) for the given roots β_n L (the same formulas as railvib.carbody.beam)."""
    phi, dphi = np.empty(roots.size), np.empty(roots.size)
    for j, bl in enumerate(roots):
        beta = bl / length
        sigma, rr = beam._sigma_parts(bl)
        bx = beta * x
        phi[j] = np.cos(bx) - sigma * np.sin(bx) + 0.5 * (1 + sigma) * np.exp(-bx) + rr * np.exp(bx - bl)
        dphi[j] = beta * (-np.sin(bx) - sigma * np.cos(bx) - 0.5 * (1 + sigma) * np.exp(-bx) + rr * np.exp(bx - bl))
    return phi, dphi


def beam_basis(spec) -> ModalBasis | None:
    """Vertical bending, lateral bending and torsion modes of the carbody beam (None if none)."""
    cb, c3 = spec.carbody, spec.carbody3d
    n_v, n_l, n_t = cb.flexible_modes, c3.lateral_modes, c3.torsion_modes
    if n_v + n_l + n_t == 0:
        return None
    L, m = cb.length, cb.mass
    freq, mass, labels = [], [], []
    if n_v:
        freq.append(beam.natural_frequencies(m, L, cb.bending_stiffness, n_v))
        mass.append(np.full(n_v, m))
        labels += [f"vertical bending {i + 1}" for i in range(n_v)]
    if n_l:
        freq.append(beam.natural_frequencies(m, L, c3.lateral_bending_stiffness, n_l))
        mass.append(np.full(n_l, m))
        labels += [f"lateral bending {i + 1}" for i in range(n_l)]
    if n_t:
        k = np.arange(1, n_t + 1)
        freq.append(k / (2 * L) * math.sqrt(c3.torsional_stiffness * L / c3.roll_inertia))
        mass.append(np.full(n_t, c3.roll_inertia))
        labels += [f"torsion {i + 1}" for i in range(n_t)]
    freq_all = np.concatenate(freq)
    if cb.structural_damping is not None and n_v:
        zeta_v = beam.kelvin_voigt_damping_ratios(m, L, cb.bending_stiffness, cb.structural_damping, n_v)
        zeta = np.concatenate([zeta_v, np.full(n_l + n_t, 0.02)])
    else:
        zeta = np.full(freq_all.size, cb.damping_ratio if cb.damping_ratio is not None else 0.02)
    shape = partial(_shape, length=L, n_v=n_v, n_l=n_l, n_t=n_t, roots_v=beam.free_free_roots(n_v),
                    roots_l=beam.free_free_roots(n_l))
    return ModalBasis(frequencies_hz=freq_all, modal_mass=np.concatenate(mass), damping_ratio=zeta,
                      labels=tuple(labels), shape=shape)


def file_basis(spec, base_dir=None) -> ModalBasis | None:
    """FE modes of the carbody from ``carbody3d.modal_file`` (any file
    :func:`railvib.fe.vehicle_modes.load_modal_file` reads), at nodes within ``modal_tolerance`` of every
    attachment point (or along x for line data, ``modal_interpolate = 'x'``)."""
    from pathlib import Path

    from railvib.fe.basis import modal_basis
    from railvib.fe.vehicle_modes import load_modal_file

    c3 = spec.carbody3d
    path = Path(c3.modal_file)
    if base_dir is not None and not path.is_absolute():
        path = Path(base_dir) / path
    data = load_modal_file(path)
    if c3.modal_file_modes:
        if c3.modal_file_modes > data.n_modes:
            raise SpecError(f"carbody3d.modal_file_modes={c3.modal_file_modes}: the file has {data.n_modes} modes")
        data = data.select_modes(np.arange(c3.modal_file_modes))
    zeta = spec.carbody.damping_ratio if spec.carbody.damping_ratio is not None else 0.02
    return modal_basis(data, c3.modal_file_cg, damping_ratio=zeta, tol=c3.modal_tolerance,
                       interpolate=c3.modal_interpolate or None, modal_mass=spec.carbody.mass)


def carbody_basis(spec, base_dir=None) -> ModalBasis | None:
    """The carbody's flexible modes as the spec asks (``carbody3d.flexibility``)."""
    if spec.carbody3d.flexibility == "file":
        return file_basis(spec, base_dir)
    if spec.carbody3d.flexibility == "shell":
        from railvib.models.carbody_shell3d import shell_basis

        return shell_basis(spec)
    return beam_basis(spec)
