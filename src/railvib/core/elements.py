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
    static value (:attr:`static_stiffness`). ``loss_factor`` η makes the spring hysteretic in the
    frequency domain: its dynamic stiffness becomes ``static × ratio × (1 + iη)`` (frequency analyses
    only; the time domain needs a Zener or generalised-Maxwell model, see :mod:`railvib.core.rubber`).
    """

    name: str
    a: PointRef
    b: PointRef | None
    stiffness: np.ndarray
    damping: np.ndarray
    input: str | None = None
    dynamic_ratio: float = 1.0
    group: str = ""
    loss_factor: float = 0.0

    def __post_init__(self) -> None:
        if not (np.isfinite(self.loss_factor) and self.loss_factor >= 0):
            raise ModelError(f"element {self.name!r}: loss_factor={self.loss_factor!r} must be >= 0")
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

    @property
    def hysteretic_stiffness(self) -> np.ndarray:
        """``η × dynamic stiffness``: the loss part, entering frequency analyses as ``i`` times it."""
        return self.dynamic_stiffness * self.loss_factor


@dataclass(frozen=True, eq=False)
class PointForce:
    """A force input of unit amplitude applied at a point along ``direction`` (global axes)."""

    name: str
    at: PointRef
    direction: tuple[float, float, float] = (0.0, 0.0, 1.0)


@dataclass(frozen=True, eq=False)
class MaxwellBranch:
    """A spring in series with a damper along one line (a Maxwell element), with an internal state.

    The branch acts along the unit vector ``direction`` (global axes) between point ``a`` and point
    ``b`` (or an input, or the ground). Its elongation along the line is ``δ = nᵀ(u_a − u_b)``; the
    internal state is the damper's stroke ``s`` (m), so the branch force is ``f = k (δ − s)`` and
    ``c s' = f``. This is the force-state form ``f' = k δ' − (k/c) f`` written in a displacement
    (stroke) state, which keeps the input's rate out of the state equation and the assembled
    stiffness matrix symmetric. The dynamic stiffness is ``k iωc / (k + iωc)``; the branch carries no
    static load. Yaw dampers with their series stiffness, and with a parallel :class:`SpringDamper`
    the Zener and generalised-Maxwell rubber models, are built from these branches.

    Parameters
    ----------
    name
        Unique name; the internal state is called ``NAME.stroke``.
    a, b
        The points it connects (``b`` None: an input or the ground).
    stiffness
        Series stiffness k in N/m, > 0.
    damping
        Damper coefficient c in N s/m, > 0.
    direction
        Line of action (normalised here).
    input
        Name of a displacement input that moves the far end, or None.
    group
        Element group (force outputs add the branch force to the group's total).
    """

    name: str
    a: PointRef
    b: PointRef | None
    stiffness: float
    damping: float
    direction: tuple[float, float, float] = (0.0, 0.0, 1.0)
    input: str | None = None
    group: str = ""

    def __post_init__(self) -> None:
        k, c = float(self.stiffness), float(self.damping)
        if not (np.isfinite(k) and k > 0):
            raise ModelError(f"element {self.name!r}: series stiffness={self.stiffness!r} N/m must be > 0 "
                             "(a Maxwell branch without series stiffness transmits no force)")
        if not (np.isfinite(c) and c > 0):
            raise ModelError(f"element {self.name!r}: damping={self.damping!r} N s/m must be > 0 "
                             "(use a SpringDamper for a spring alone)")
        n = np.asarray(self.direction, float)
        if n.shape != (3,) or not np.all(np.isfinite(n)) or not np.linalg.norm(n) > 0:
            raise ModelError(f"element {self.name!r}: direction={self.direction!r} must be 3 finite values, not all 0")
        if self.b is not None and self.input is not None:
            raise ModelError(f"element {self.name!r}: give a second point or an input, not both")
        object.__setattr__(self, "stiffness", k)
        object.__setattr__(self, "damping", c)
        object.__setattr__(self, "direction", tuple(float(v) for v in n / np.linalg.norm(n)))

    @property
    def relaxation_time(self) -> float:
        """``c / k`` in s: the branch's time constant."""
        return self.damping / self.stiffness

    def dynamic_stiffness(self, omega) -> np.ndarray:
        """Complex stiffness ``k iωc / (k + iωc)`` along the line at ``omega`` (rad/s)."""
        iwc = 1j * np.asarray(omega, float) * self.damping
        return self.stiffness * iwc / (self.stiffness + iwc)


def maxwell_xyz(name: str, a: PointRef, b: PointRef | None, stiffness, damping, *, input: str | None = None,
                group: str = "") -> tuple[MaxwellBranch, ...]:
    """Maxwell branches along global x, y and z (``NAME.x``...), one per direction with stiffness > 0.

    ``stiffness`` and ``damping`` are 3 values (x, y, z); a direction with zero stiffness gets no branch.
    """
    ks, cs = np.broadcast_to(np.asarray(stiffness, float), (3,)), np.broadcast_to(np.asarray(damping, float), (3,))
    out = []
    for axis, (k, c) in zip("xyz", zip(ks, cs)):
        if k == 0.0:
            continue
        direction = tuple(float(axis == d) for d in "xyz")
        out.append(MaxwellBranch(f"{name}.{axis}", a, b, float(k), float(c), direction, input, group))
    return tuple(out)
