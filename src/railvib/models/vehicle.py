"""The vehicle builder: one spec, one plane, one machine under every analysis.

Bodies: ``carbody`` (rigid DOFs and flexible modes, :mod:`railvib.models.carbody`), ``bogie1`` (front) and
``bogie2``, each equipment unit and its frame (:mod:`railvib.models.unit_layout`, the one unit builder) and,
in 3D, ``wheelset1`` … ``wheelset4`` on the rails (:mod:`railvib.models.rail`). Elements: the running gear
of :mod:`railvib.models.suspension` and every unit's mounts.

Planes. ``"3d"`` (a 3D file): all six rigid DOFs of the carbody, bogies and units, the wheelsets' lateral
motion and yaw, the wheel–rail contact at speed, the track's four channels. ``"vertical"`` (any file): the
bodies' bounce and pitch, the carbody's vertical flexible modes, the wheelsets following the vertical
profile ``wheelset:N``; a 3D file keeps its heights, so longitudinal stiffness acting away from a body's
centre of gravity (the air springs', the mounts') stiffens its pitch as in 3D, and its units stand on the
same mounts as in 3D. ``support="airspring"`` removes the bogies and puts every air spring on one base
input ``airspring`` (the seed paper's shaker set-up for its amplitude–frequency curves).

The model is assembled once; the rail constraint (:class:`railvib.core.constraint.Constraint`) carries it
to the kept DOFs; the speed enters only the contact's damping ``C(V) = C0 + C_creep/V + V G``
(:meth:`VehicleModel.system`). The static preload of the air springs and axle boxes adds its gravity
stiffness to the bodies' roll and pitch (:mod:`railvib.models.preload`; ``gravity_stiffness = false``
leaves it out); anti-roll bars add roll stiffness of the carbody section over each bogie against the bogie.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
from typing import TYPE_CHECKING

import numpy as np

from railvib.core.assembly import DisplacementInput, Model
from railvib.core.body import RIGID_DOFS, Body
from railvib.core.constraint import Constraint
from railvib.core.elements import PointRef
from railvib.core.system import Input, LinearSystem, Output
from railvib.errors import AnalysisError, ModelError
from railvib.models.carbody import carbody_basis
from railvib.models.geometry import Geometry, has_3d
from railvib.models.rail import contacts as wheel_rail_contacts
from railvib.models.rail import rail_constraint, track_inputs, wheelset_bodies
from railvib.models.suspension import running_gear
from railvib.models.unit_layout import planar_layout, units_for_vehicle
from railvib.spec.vehicle import VehicleSpec

if TYPE_CHECKING:
    from railvib.contact import WheelsetContact

PLANES = ("3d", "vertical")
SUPPORTS = ("bogies", "airspring")
PLANE_DOFS = {"3d": RIGID_DOFS, "vertical": ("z", "ry")}


@dataclass(frozen=True, eq=False)
class VehicleModel:
    """The assembled vehicle in one plane, ready for any speed.

    ``C(V) = c0 + c_creep / V + V g_gyro``; ``m``, ``k``, ``b0``, ``b1`` do not depend on V. The last
    ``n_internal`` DOFs are the strokes of the Maxwell branches (first-order internal states). ``model`` is the
    element-level model on the full DOFs and ``constraint`` carries it to the kept ones.
    """

    spec: VehicleSpec
    plane: str
    support: str
    dofs: tuple[str, ...]
    dof_body: tuple[str, ...]
    dof_motion: tuple[str, ...]
    bodies: tuple[str, ...]
    inputs: tuple[Input, ...]
    m: np.ndarray
    c0: np.ndarray
    k: np.ndarray
    c_creep: np.ndarray
    g_gyro: np.ndarray
    b0: np.ndarray
    b1: np.ndarray
    n_internal: int
    contacts: tuple[WheelsetContact, ...]
    model: Model = field(repr=False)
    constraint: Constraint = field(repr=False)
    kh: np.ndarray | None = field(default=None, repr=False)
    b0h: np.ndarray | None = field(default=None, repr=False)
    k_added: np.ndarray | None = field(default=None, repr=False)  # K of the constraint-level terms (bars, contact)

    @property
    def n(self) -> int:
        return len(self.dofs)

    @property
    def t(self) -> np.ndarray:
        return self.constraint.t

    @property
    def p(self) -> np.ndarray:
        return self.constraint.p

    @property
    def speed_dependent(self) -> bool:
        return bool(self.contacts)

    def damping(self, speed: float | None = None) -> np.ndarray:
        """C(V) at ``speed`` (m/s; a vehicle without contact ignores it)."""
        if not self.contacts:
            return self.c0
        if speed is None or not (np.isfinite(speed) and speed > 0):
            raise AnalysisError(f"speed={speed!r} m/s: must be a finite number > 0")
        return self.c0 + self.c_creep / speed + speed * self.g_gyro

    def system(self, speed: float | None = None) -> LinearSystem:
        """The linear system at ``speed`` (m/s; needed only with wheel–rail contact)."""
        return LinearSystem(dofs=self.dofs, dof_body=self.dof_body, dof_motion=self.dof_motion, m=self.m,
                            c=self.damping(speed), k=self.k, inputs=self.inputs, b0=self.b0, b1=self.b1,
                            resolver=self._resolver, bodies=self.bodies, n_internal=self.n_internal,
                            kh=self.kh, b0h=self.b0h, carbody_length=float(self.spec.carbody.length))

    def _resolver(self, system: LinearSystem, name: str) -> Output:
        return self.resolve(name)

    def resolve(self, name: str) -> Output:
        """An output by name (the grammar of :meth:`railvib.core.assembly.Model.resolve`), on the kept DOFs."""
        return self.constraint.output(self.model.resolve(name), len(self.model.inputs))

    def rows(self, row: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """A row on the full model's DOFs as (on the kept DOFs, on the constraint's inputs)."""
        return self.constraint.rows(row)

    @cached_property
    def static_stiffness(self) -> np.ndarray:
        """The static stiffness on the kept DOFs (mounts at their static value, branches relaxed in place)."""
        k = self.constraint.matrix(self._k_full(static=True))
        return k if self.k_added is None else k + self.k_added

    @cached_property
    def gravity_load(self) -> np.ndarray:
        return self.constraint.t.T @ self.model.gravity_load()

    def _k_full(self, static: bool = False) -> np.ndarray:
        k = self.model.stiffness_matrix(static=static)
        if has_3d(self.spec) and self.spec.gravity_stiffness and self.support == "bogies":
            from railvib.models.preload import geometric_stiffness, static_preloads

            k = k + geometric_stiffness(self.model, static_preloads(self.spec))
        return k


def _bodies(spec, geo: Geometry, plane: str, support: str, base_dir) -> tuple[list[Body], dict[str, PointRef]]:
    cb = spec.carbody
    dofs = PLANE_DOFS[plane]
    if has_3d(spec):
        c3, b3 = spec.carbody3d, spec.bogies3d
        inertia_c = np.diag([c3.roll_inertia, cb.pitch_inertia, c3.yaw_inertia])
        inertia_b = np.diag([b3.roll_inertia, spec.bogies.pitch_inertia, b3.yaw_inertia])
    else:
        inertia_c = np.diag([0.0, cb.pitch_inertia, 0.0])
        inertia_b = np.diag([0.0, spec.bogies.pitch_inertia, 0.0])
    bodies = [Body("carbody", cb.mass, inertia_c, dofs, carbody_basis(spec, plane, base_dir))]
    if support == "bogies":
        bodies += [Body(f"bogie{i + 1}", spec.bogies.mass, inertia_b, dofs) for i in range(2)]
        if plane == "3d":
            bodies += wheelset_bodies(spec)
    points = {b.name: PointRef(b.name, (0.0, 0.0, 0.0)) for b in bodies}
    return bodies, points


def core_model(spec: VehicleSpec, plane: str, support: str = "bogies", base_dir=None) -> tuple[Model, list]:
    """The element-level model on the full DOFs of ``plane``, and the anti-roll bars (bogie, stiffness)."""
    geo = Geometry(spec)
    bodies, points = _bodies(spec, geo, plane, support, base_dir)
    gear = running_gear(spec, geo, plane, support)
    layout = None if geo.spatial else planar_layout()
    units = units_for_vehicle(spec, lambda x, y, h: geo.point("carbody", x, y, h), layout,
                              floor_height=geo.floor_height, dofs=None if plane == "3d" else PLANE_DOFS[plane])
    points.update(units.points)
    inputs = []
    if plane == "vertical":
        inputs = [DisplacementInput(n) for n in (track_inputs(plane) if support == "bogies" else ["airspring"])]
    model = Model(tuple(bodies + list(units.bodies)), tuple(gear.elements + list(units.elements)), units.forces,
                  tuple(inputs), points, locate=geo.locate, branches=tuple(gear.branches + list(units.branches)))
    return model, gear.bars


def vehicle_model(spec: VehicleSpec, *, plane: str | None = None, support: str = "bogies",
                  base_dir=None) -> VehicleModel:
    """The vehicle of ``spec`` in ``plane`` (None: the file's own, 3D for a 3D file; see the module notes).

    ``base_dir``: where a relative ``carbody3d.modal_file`` is found.
    """
    if plane is None:
        plane = "3d" if has_3d(spec) else "vertical"
    if plane not in PLANES:
        raise ModelError(f"plane={plane!r}: expected one of {', '.join(PLANES)}")
    if plane == "3d" and not has_3d(spec):
        raise ModelError(f"vehicle {spec.name!r} is a vertical vehicle (no 3D sections: carbody3d, bogies3d, wheelsets, "
                         "primary3d, secondary3d)")
    if support not in SUPPORTS:
        raise ModelError(f"support={support!r}: expected one of {', '.join(SUPPORTS)}")
    if support != "bogies" and plane != "vertical":
        raise ModelError(f"support={support!r}: only the vertical plane stands on the air springs")
    model, bars = core_model(spec, plane, support, base_dir)
    full = model.assemble()
    if plane == "3d":
        constraint, kept = rail_constraint(spec, model)
        dofs = tuple(f"{b.name}.{d}" for b, d in kept) + full.dofs[model.n_body_dofs:]
        dof_body = tuple(b.name for b, _ in kept) + full.dof_body[model.n_body_dofs:]
        dof_motion = tuple(b.dof_motions[b.dof_names.index(d)] for b, d in kept) + full.dof_motion[model.n_body_dofs:]
        bodies = tuple(dict.fromkeys(b.name for b, _ in kept))
    else:
        constraint = Constraint.identity(model.n)
        dofs, dof_body, dof_motion, bodies = full.dofs, full.dof_body, full.dof_motion, full.bodies
    k_full = full.k
    if has_3d(spec) and spec.gravity_stiffness and support == "bogies":
        from railvib.models.preload import geometric_stiffness, static_preloads

        k_full = k_full + geometric_stiffness(model, static_preloads(spec))
    red = constraint.reduce(full.m, full.c, k_full, full.b0, full.b1, *(model.hysteretic_matrices() or (None, None)))
    m, c0, k, b0, b1 = red["m"], red["c"], red["k"], red["b0"], red["b1"]
    k_elements = k.copy()  # before the constraint-level terms (bars, contact) are added in place
    nfor, nr = len(full.inputs), constraint.t.shape[1]
    inputs = tuple(full.inputs) + tuple(Input(n, "displacement") for n in constraint.inputs)
    geo = Geometry(spec)
    for i, kphi in bars:  # roll of the carbody section over the bogie against the bogie's roll
        xb, h = geo.bogie_x(i), spec.carbody3d.cg_height
        roll = [(model.point_map(geo.point(body, xb, 1.0, h))[2] - model.point_map(geo.point(body, xb, -1.0, h))[2]) / 2
                for body in ("carbody", f"bogie{i + 1}")]  # rotation about x of the section: Δu_z / Δy
        row, rowp = constraint.rows(roll[0] - roll[1])
        k += kphi * np.outer(row, row)
        b0[:, nfor:] -= kphi * np.outer(row, rowp)
    c_creep, g_gyro = np.zeros((nr, nr)), np.zeros((nr, nr))
    contacts = wheel_rail_contacts(spec) if plane == "3d" else ()
    l0 = spec.wheelsets.contact_half_gauge if contacts else 1.0
    track = list(constraint.inputs)
    for w, con in enumerate(contacts):
        e = np.zeros((2, nr))
        e[0, dofs.index(f"wheelset{w + 1}.y")] = 1.0
        e[1, dofs.index(f"wheelset{w + 1}.rz")] = 1.0
        kc = con.stiffness()
        k += e.T @ kc @ e
        c_creep += e.T @ con.creep_damping() @ e
        g_gyro += e.T @ con.gyroscopic_matrix() @ e
        b0[:, nfor + track.index(f"alignment:{w + 1}")] += e.T @ kc[:, 0]
        b0[:, nfor + track.index(f"crosslevel:{w + 1}")] += -con.axle_load / (2 * l0) * e[0]
    k_added = (k - k_elements) if (bars or contacts) else None
    return VehicleModel(spec=spec, plane=plane, support=support, dofs=dofs, dof_body=dof_body, dof_motion=dof_motion,
                        bodies=bodies, inputs=inputs, m=m, c0=c0, k=k, c_creep=c_creep, g_gyro=g_gyro, b0=b0, b1=b1,
                        n_internal=len(model.branches), contacts=contacts, model=model, constraint=constraint,
                        kh=red["kh"], b0h=red["b0h"], k_added=k_added)
