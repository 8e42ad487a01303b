"""Elements: what connects points, or a point and a prescribed input.

Every element acts between a point on body ``a`` and either a point on body ``b``, a prescribed
motion input (``input``: the rail under a wheelset, the base under the air springs), or the fixed
ground. Its relative displacement is ``d = u_a − u_b`` (3 translations, global axes) and its force on
``a`` is ``−(K d + C ḋ)``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from railvib.errors import ModelError

DIRECTIONS = {"x": 0, "y": 1, "z": 2}


@dataclass(frozen=True)
class PointRef:
    """A point: the body's name and the offset from its centre of gravity (m, x forward, y left, z up)."""

    body: str
    r: tuple[float, float, float]


def _diag3(values, label: str, what: str) -> np.ndarray:
    arr = np.asarray(values, float)
    if arr.shape == (3,):
        arr = np.diag(arr)
    if arr.shape != (3, 3) or not np.all(np.isfinite(arr)):
        raise ModelError(f"element {label!r}: {what} must be 3 values (x, y, z) or a 3 x 3 matrix, got {values!r}")
    return arr


@dataclass(frozen=True, eq=False)
class SpringDamper:
    """Parallel spring and damper in global x, y, z (diagonal or full 3 x 3 matrices).

    ``stiffness`` is what the dynamic model uses. For a rubber mount give the static stiffness and a
    ``dynamic_ratio``: the dynamic model then uses ``static × ratio`` while static deflection uses the
    static value (:attr:`static_stiffness`).
    """

    name: str
    a: PointRef
    b: PointRef | None
    stiffness: np.ndarray
    damping: np.ndarray
    input: str | None = None
    dynamic_ratio: float = 1.0
    group: str = ""

    def __post_init__(self) -> None:
        object.__setattr__(self, "stiffness", _diag3(self.stiffness, self.name, "stiffness"))
        object.__setattr__(self, "damping", _diag3(self.damping, self.name, "damping"))
        if self.b is not None and self.input is not None:
            raise ModelError(f"element {self.name!r}: give a second point or an input, not both")
        if not self.dynamic_ratio >= 1.0:
            raise ModelError(f"element {self.name!r}: dynamic_ratio={self.dynamic_ratio} must be >= 1")

    @property
    def dynamic_stiffness(self) -> np.ndarray:
        return self.stiffness * self.dynamic_ratio

    @property
    def static_stiffness(self) -> np.ndarray:
        return self.stiffness


@dataclass(frozen=True, eq=False)
class PointForce:
    """A force input of unit amplitude applied at a point along ``direction`` (global axes)."""

    name: str
    at: PointRef
    direction: tuple[float, float, float] = (0.0, 0.0, 1.0)
