"""The vehicle of ``railvib study section4``: a Guyan-reduced shell carbody on a rail-driven 3D running gear.

Carbody. The built-in shell carbody (:func:`railvib.fe.shell.carbody_shell`) is reduced by Guyan (as the
paper) or Craig–Bampton to the translations of interface nodes: rings of floor, roof and wall nodes at
stations along the body, plus the nodes where the suspension, the equipment mounts and the output point
attach (each point snaps to the nearest floor node; the model uses the node's coordinates). The
reduced free–free modes become the carbody's :class:`~railvib.core.body.ModalBasis`
(:func:`railvib.fe.basis.modal_basis`); its rigid mass, centre of gravity and inertia are the FE
model's, so rigid and flexible parts agree. The shell frame has x from the front end and the floor at
z = 0. Heights above the rail enter only on the bogie side (the carbody ends are floor nodes), so the
floor's own height above the rail does not enter the linear model.

Running gear. Two six-DOF bogie frames and the suspensions of a 3D vehicle spec
(:class:`railvib.spec.vehicle3d.Vehicle3DSpec`): air springs per side (x, y, z), traction rods (x),
yaw dampers (x) and lateral dampers (y) as Maxwell branches (internal states), primary per axle box.
The wheelsets follow the rails: each axle box spring's far end moves with ``wheelset:N`` (vertical
profile) and ``alignment:N`` (lateral) of its axle. No creep forces, so no hunting: this is the
kinematic track-input model for ride and equipment vibration, not a stability model (that is
:mod:`railvib.models.vehicle3d`). Carbody-side suspension points sit on floor nodes (the element keeps
its line of action; its carbody bracket height is taken as the floor's). Anti-roll bars, stops and
bump stops are left out (no effect on small vertical/lateral floor vibration at the equipment).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

from railvib.core.assembly import DisplacementInput, Model
from railvib.core.body import RIGID_DOFS, Body, ModalBasis
from railvib.core.elements import MaxwellBranch, PointRef, SpringDamper
from railvib.errors import ModelError
from railvib.fe.basis import FILE_TO_BODY, modal_basis
from railvib.fe.reduction import ModeComparison, compare_modes, craig_bampton, guyan, reduced_modes
from railvib.fe.shell import CarbodyShellSpec, carbody_shell
from railvib.models.equipment3d import EquipmentParts, RigidUnit, Stage, UnitLayout, equipment_parts

REDUCTIONS = ("guyan", "craig-bampton")


@dataclass(frozen=True, eq=False)
class ReducedCarbody:
    """A reduced shell carbody: rigid data, flexible basis, the Table-2 comparison and snapped points."""

    mass: float
    cg: np.ndarray  # shell frame (x from the front end, floor at z = 0)
    inertia: np.ndarray
    basis: ModalBasis
    comparison: ModeComparison
    points: np.ndarray  # the requested points snapped to floor nodes, shell frame (k, 3)
    n_dof: int
    n_interface: int
    method: str

    def offset(self, p_shell) -> tuple[float, float, float]:
        """Offset from the centre of gravity (body frame) of a shell-frame point."""
        return tuple(float(v) for v in FILE_TO_BODY * (np.asarray(p_shell, float) - self.cg))


def reduced_carbody(points, *, element_size: float = 0.75, stations: int = 9, n_modes: int = 12,
                    method: str = "guyan", fixed_modes: int = 12, damping_ratio: float = 0.02,
                    shell: CarbodyShellSpec | None = None) -> ReducedCarbody:
    """Mesh, reduce and turn into a basis the shell carbody, with ``points`` (shell frame) as interface nodes.

    ``stations`` rings of eight nodes (floor and roof corners and centres, wall mid-heights) along the
    length are master nodes too; ``method`` is ``"guyan"`` or ``"craig-bampton"`` (``fixed_modes``
    fixed-interface modes). The first ``n_modes`` reduced modes form the basis, labelled by the original
    mode they match best (MAC).
    """
    if method not in REDUCTIONS:
        raise ModelError(f"carbody reduction method={method!r}: expected one of {', '.join(REDUCTIONS)}")
    base = CarbodyShellSpec() if shell is None else shell
    sc = carbody_shell(dataclasses.replace(base, element_size=element_size))
    fe = sc.model
    xyz = fe.node_xyz
    floor = np.flatnonzero(np.abs(xyz[:, 2] - xyz[:, 2].min()) < 1e-9)
    pts = np.atleast_2d(np.asarray(points, float))
    _, near = cKDTree(xyz[floor]).query(pts)
    snap_rows = floor[near]
    L, w, h = sc.spec.length, sc.spec.width / 2, sc.spec.height
    ring = [(w, 0), (-w, 0), (w, h), (-w, h), (0, 0), (0, h), (w, h / 2), (-w, h / 2)]
    ring_pts = np.array([(x, y, sc.spec.z_floor + z) for x in np.linspace(0, L, stations) for y, z in ring])
    _, ring_rows = cKDTree(xyz).query(ring_pts)
    rows = np.unique(np.concatenate([snap_rows, ring_rows]))
    reduced = guyan(fe, rows) if method == "guyan" else craig_bampton(fe, rows, fixed_modes)
    full_modes = sc.modes(n_modes + 4)
    original = sc.modal_data(full_modes)
    red = reduced_modes(reduced, n_modes + 4)
    cmp = compare_modes(original, red, n_modes)
    red = red.select_modes(np.arange(n_modes))
    labels = [str(original.labels[j]) for j in np.argmax(cmp.mac, axis=0)[:n_modes]]
    from railvib.fe.modal_data import ModalData

    red = ModalData(red.frequencies_hz, np.array(labels, dtype=object), red.node_ids, red.node_xyz, red.shapes)
    m_node = fe.nodal_translational_mass()
    mass = float(m_node.sum())
    cg = (m_node[:, None] * xyz).sum(axis=0) / mass
    d = xyz - cg
    inertia = (m_node[:, None, None] * (np.einsum("ij,ij->i", d, d)[:, None, None] * np.eye(3)[None]
                                        - d[:, :, None] * d[:, None, :])).sum(axis=0)
    basis = modal_basis(red, cg, damping_ratio=damping_ratio, tol=1e-6, modal_mass=mass)
    return ReducedCarbody(mass, cg, inertia, basis, cmp, xyz[snap_rows], fe.n_dof, rows.size, method)


@dataclass(frozen=True)
class EquipmentLayout(UnitLayout):
    """The section-4 unit's layout: 0.6 m left of the centreline, mounts 1.0 m x 0.8 m (railvib's choices)."""

    y: float = 0.6
    half_length: float | None = 0.5
    unit_inertia_xz: tuple[float, float] | None = (8.0, 14.0)
    frame_inertia_xz: tuple[float, float] | None = (1.5, 3.0)


def equipment_points(spec, lay: EquipmentLayout) -> list[tuple[float, float, float]]:
    """Nominal shell-frame floor points of the frame mounts and the floor point above the unit."""
    eq = spec.equipment[0]
    x0 = eq.position
    pts = [(x0 + sx * lay.half_length, lay.y + sy * lay.half_width, 0.0) for sx, sy in ((1, 1), (1, -1), (-1, 1), (-1, -1))]
    return pts + [(x0, lay.y, 0.0)]


def unit_parts(spec, car: ReducedCarbody, mount_rows: slice, lay: EquipmentLayout, base: str | None = "carbody",
               base_input: str | None = None) -> EquipmentParts:
    """The spec's first unit (with its frame) on 3D mounts under the carbody floor."""
    eq = spec.equipment[0]
    if eq.frame is None:
        raise ModelError(f"equipment {eq.name!r}: section 4 needs a two-stage unit (a frame)")
    floor = [car.offset(p) for p in car.points[mount_rows]]
    fx = float(np.mean([p[0] for p in floor]))
    fy = float(np.mean([p[1] for p in floor]))
    fz = floor[0][2]
    unit = RigidUnit(eq.name, eq.mass, (lay.unit_inertia_xz[0], eq.pitch_inertia, lay.unit_inertia_xz[1]),
                     (fx, fy, fz - lay.unit_depth))
    frame = RigidUnit(f"{eq.name}.frame", eq.frame.mass,
                      (lay.frame_inertia_xz[0], eq.frame.pitch_inertia, lay.frame_inertia_xz[1]), (fx, fy, fz - lay.frame_depth))
    stage1 = Stage(tuple((p[0], p[1], fz - lay.mount_depth) for p in floor),
                   lay.law(eq.mount_stiffness, eq.mount_damping, eq.dynamic_stiffness_ratio))
    stage2 = Stage(tuple(floor), lay.law(eq.frame.mount_stiffness, eq.frame.mount_damping, eq.frame.dynamic_stiffness_ratio))
    return equipment_parts(unit, base, stage1, frame=frame, frame_mounts=stage2, base_input=base_input)


def suspension_points(spec, cg_x: float) -> list[tuple[float, float, float]]:
    """Nominal shell-frame floor points of air springs, yaw dampers, lateral dampers and traction rods."""
    lb = spec.bogies.centre_half_distance
    out = []
    for xb in (cg_x - lb, cg_x + lb):  # front bogie first (x from the front end)
        out += [(xb, s * spec.secondary3d.lateral_half_spacing, 0.0) for s in (1, -1)]
        if spec.yaw_dampers is not None:
            out += [(xb, s * spec.yaw_dampers.lateral_half_spacing, 0.0) for s in (1, -1)]
        if spec.lateral_dampers is not None:
            out.append((xb - spec.lateral_dampers.offset, 0.0, 0.0))
        if spec.traction_rods is not None:
            out.append((xb, 0.0, 0.0))
    return out


def _running_gear(spec, car: ReducedCarbody, rows: list):
    """Bogies, suspension elements and Maxwell branches; ``rows`` are the snapped carbody points in order."""
    b3, p3, s3 = spec.bogies3d, spec.primary3d, spec.secondary3d
    lb, lw = spec.bogies.centre_half_distance, spec.bogies.wheelbase_half
    bodies, elements, branches = [], [], []
    it = iter(rows)
    for i, xb in enumerate((lb, -lb)):
        name = f"bogie{i + 1}"
        bodies.append(Body(name, spec.bogies.mass, np.diag([b3.roll_inertia, spec.bogies.pitch_inertia, b3.yaw_inertia]),
                           RIGID_DOFS))

        def on_bogie(p_shell, h, name=name, xb=xb):  # bogie point under a carbody node, at height h above rail
            r = car.offset(p_shell)
            return PointRef(name, (r[0] - xb, r[1], h - spec.bogies3d.cg_height))  # global X: from the carbody cg

        for s in (0, 1):
            p = next(it)
            elements.append(SpringDamper(f"airspring{i + 1}{'lr'[s]}", PointRef("carbody", car.offset(p)),
                                         on_bogie(p, s3.height),
                                         (s3.longitudinal_stiffness, s3.lateral_stiffness, spec.secondary.stiffness / 2),
                                         (s3.longitudinal_damping, s3.lateral_damping, spec.secondary.damping / 2),
                                         group="secondary"))
        for kind, direction in (("yaw_dampers", (1.0, 0.0, 0.0)), ("lateral_dampers", (0.0, 1.0, 0.0))):
            d = getattr(spec, kind)
            if d is None:
                continue
            for s in range(2 if kind == "yaw_dampers" else 1):
                p = next(it)
                a, b = PointRef("carbody", car.offset(p)), on_bogie(p, d.height)
                label = f"{kind[:-1]}{i + 1}{'lr'[s] if kind == 'yaw_dampers' else ''}"
                if d.series_stiffness is None:
                    elements.append(SpringDamper(label, a, b, (0, 0, 0), np.diag(np.outer(direction, direction)) * d.damping,
                                                 group=kind))
                else:
                    branches.append(MaxwellBranch(label, a, b, d.series_stiffness, d.damping, direction, group=kind))
        if spec.traction_rods is not None:
            p = next(it)
            tr = spec.traction_rods
            elements.append(SpringDamper(f"traction_rod{i + 1}", PointRef("carbody", car.offset(p)),
                                         on_bogie(p, tr.height), (tr.stiffness, 0, 0), (tr.damping, 0, 0),
                                         group="traction_rods"))
        for j, xw in enumerate((lw, -lw)):
            axle = 2 * i + j + 1
            for s in (1, -1):
                at = PointRef(name, (xw, s * p3.lateral_half_spacing, spec.wheelsets.rolling_radius - b3.cg_height))
                tag = f"primary{axle}{'lr'[s < 0]}"
                elements.append(SpringDamper(f"{tag}.z", at, None, (p3.longitudinal_stiffness, 0, spec.primary.stiffness / 2),
                                             (p3.longitudinal_damping, 0, spec.primary.damping / 2),
                                             input=f"wheelset:{axle}", group="primary"))
                elements.append(SpringDamper(f"{tag}.y", at, None, (0, p3.lateral_stiffness, 0), (0, p3.lateral_damping, 0),
                                             input=f"alignment:{axle}", group="primary"))
    return bodies, elements, branches


@dataclass(frozen=True, eq=False)
class Section4Vehicle:
    """The model, its carbody and the equipment names of the section-4 vehicle."""

    model: Model
    carbody: ReducedCarbody
    unit: str
    wheelset_x: tuple[float, float, float, float]  # global X (forward of the carbody cg) of each axle


def section4_vehicle(spec, *, layout: EquipmentLayout | None = None, carbody: ReducedCarbody | None = None,
                     **reduction) -> Section4Vehicle:
    """The section-4 vehicle of a 3D spec with a two-stage unit (``reduction``: :func:`reduced_carbody` options)."""
    lay = EquipmentLayout() if layout is None else layout
    eq_pts = equipment_points(spec, lay)
    if carbody is None:
        guess_cg_x = spec.carbody.length / 2
        carbody = reduced_carbody(suspension_points(spec, guess_cg_x) + eq_pts, **reduction)
    car = carbody
    sus = list(car.points[: len(car.points) - len(eq_pts)])
    body = Body("carbody", car.mass, car.inertia, RIGID_DOFS, car.basis)
    bogies, elements, branches = _running_gear(spec, car, sus)
    n = len(car.points)
    parts = unit_parts(spec, car, slice(n - 5, n - 1), lay)
    floor = PointRef("carbody", car.offset(car.points[-1]))
    points = {"carbody": PointRef("carbody", (0.0, 0.0, 0.0)), "floor": floor, **parts.points}
    inputs = tuple(DisplacementInput(f"wheelset:{a}", (0.0, 0.0, 1.0)) for a in range(1, 5)) + tuple(
        DisplacementInput(f"alignment:{a}", (0.0, 1.0, 0.0)) for a in range(1, 5))
    model = Model((body, *bogies, *parts.bodies), tuple(elements) + parts.elements, parts.forces, inputs, points,
                  branches=tuple(branches) + parts.branches)
    lb, lw = spec.bogies.centre_half_distance, spec.bogies.wheelbase_half
    wx = (lb + lw, lb - lw, -lb + lw, -lb - lw)
    return Section4Vehicle(model, car, spec.equipment[0].name, wx)
