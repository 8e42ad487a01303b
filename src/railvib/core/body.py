"""Bodies: rigid, or flexible (rigid reference DOFs plus modal coordinates).

Axes (see ``docs/develop.md``): x forward (the direction of travel), y to the left, z up. A body's
reference point is its centre of gravity; a point on it is given by its offset ``r`` from there.
Translations of a point are ``u = u0 + θ × r`` for small rotations, that is ``[I, −skew(r)]`` on the
rigid DOFs, plus the mode shapes at the point for a flexible body. A body may carry any subset of the
six rigid DOFs (the vertical model uses ``z`` and ``ry``), so one core serves the vertical and the
3D model.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from railvib.errors import ModelError

RIGID_DOFS = ("x", "y", "z", "rx", "ry", "rz")
RIGID_MOTION = {"x": "longitudinal", "y": "lateral", "z": "bounce", "rx": "roll", "ry": "pitch", "rz": "yaw"}


def rigid_point_map(r: np.ndarray) -> np.ndarray:
    """The 3 x 6 map from (x, y, z, rx, ry, rz) of a rigid body to the translation of a point at ``r``."""
    rx, ry, rz = np.asarray(r, float)
    skew = np.array([[0.0, -rz, ry], [rz, 0.0, -rx], [-ry, rx, 0.0]])
    return np.hstack([np.eye(3), -skew])


@dataclass(frozen=True, eq=False)
class ModalBasis:
    """Flexible modes of a body: frequencies, modal masses and damping, and shapes at any point.

    ``shape(r)`` returns the 3 x n translations of the point at offset ``r`` for unit modal
    coordinates. The modes are taken orthogonal to the rigid-body motion (true for free–free modes),
    so the mass matrix stays block diagonal.
    """

    frequencies_hz: np.ndarray
    modal_mass: np.ndarray
    damping_ratio: np.ndarray
    labels: tuple[str, ...]
    shape: Callable[[np.ndarray], np.ndarray] = field(repr=False)

    @property
    def n(self) -> int:
        return len(self.frequencies_hz)

    def stiffness(self) -> np.ndarray:
        return self.modal_mass * (2 * np.pi * self.frequencies_hz) ** 2

    def damping(self) -> np.ndarray:
        return 2 * self.damping_ratio * self.modal_mass * 2 * np.pi * self.frequencies_hz


@dataclass(frozen=True, eq=False)
class Body:
    """A rigid body with some of the six rigid DOFs, optionally flexible.

    Parameters
    ----------
    name
        Unique name (``carbody``, ``bogie1``, ``transformer``, ``transformer.frame``).
    mass
        Mass in kg.
    inertia
        3 x 3 inertia tensor about the centre of gravity, kg m².
    dofs
        The rigid DOFs this body carries, a subset of :data:`RIGID_DOFS`.
    modes
        Flexible modes, or None for a rigid body.
    """

    name: str
    mass: float
    inertia: np.ndarray
    dofs: tuple[str, ...]
    modes: ModalBasis | None = None

    def __post_init__(self) -> None:
        unknown = [d for d in self.dofs if d not in RIGID_DOFS]
        if unknown:
            raise ModelError(f"body {self.name!r}: dofs {unknown} unknown; expected a subset of {RIGID_DOFS}")

    @property
    def n_rigid(self) -> int:
        return len(self.dofs)

    @property
    def n(self) -> int:
        return self.n_rigid + (self.modes.n if self.modes else 0)

    @property
    def dof_names(self) -> tuple[str, ...]:
        flex = tuple(f"q{i + 1}" for i in range(self.modes.n)) if self.modes else ()
        return self.dofs + flex

    @property
    def dof_motions(self) -> tuple[str, ...]:
        flex = self.modes.labels if self.modes else ()
        return tuple(RIGID_MOTION[d] for d in self.dofs) + tuple(flex)

    def _rigid_columns(self) -> list[int]:
        return [RIGID_DOFS.index(d) for d in self.dofs]

    def mass_matrix(self) -> np.ndarray:
        full = np.zeros((6, 6))
        full[:3, :3] = self.mass * np.eye(3)
        full[3:, 3:] = self.inertia
        cols = self._rigid_columns()
        m = np.zeros((self.n, self.n))
        m[: self.n_rigid, : self.n_rigid] = full[np.ix_(cols, cols)]
        if self.modes:
            i = np.arange(self.n_rigid, self.n)
            m[i, i] = self.modes.modal_mass
        return m

    def stiffness_matrix(self) -> np.ndarray:
        k = np.zeros((self.n, self.n))
        if self.modes:
            i = np.arange(self.n_rigid, self.n)
            k[i, i] = self.modes.stiffness()
        return k

    def damping_matrix(self) -> np.ndarray:
        c = np.zeros((self.n, self.n))
        if self.modes:
            i = np.arange(self.n_rigid, self.n)
            c[i, i] = self.modes.damping()
        return c

    def point_map(self, r) -> np.ndarray:
        """3 x n map from this body's DOFs to the translation of the point at offset ``r``."""
        r = np.asarray(r, float)
        rigid = rigid_point_map(r)[:, self._rigid_columns()]
        if self.modes is None:
            return rigid
        return np.hstack([rigid, np.asarray(self.modes.shape(r), float).reshape(3, self.modes.n)])
