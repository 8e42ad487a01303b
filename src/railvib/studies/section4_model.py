"""The vehicle of ``railvib study section4``: the 3D vehicle with contact and the reduced shell carbody, the unit in 3D.

Vehicle. :func:`railvib.models.vehicle3d.vehicle3d` of the spec (``paper-3d``: ``carbody3d.flexibility =
"shell"``, the built-in shell carbody reduced by Guyan or Craig–Bampton to interface nodes with their
rotations, suspension brackets below the floor carried by the rigid offset ``u + θ × r``, see
:mod:`railvib.models.carbody_shell3d`), six-DOF bogies, 3D suspensions with Maxwell yaw and lateral
dampers, four wheelsets with linearised wheel–rail contact at the design speed. It is built once without
the spec's equipment (:meth:`Section4Host.system`), and the two-stage unit on its 3D mounts is attached
for each k1 (:func:`railvib.core.coupling.attach`, :func:`railvib.models.unit_layout.units_for_vehicle`).

The unit's layout (:class:`EquipmentLayout`) is railvib's choice: 0.6 m left of the centreline, four
mounts per stage on 1.0 m x 0.8 m, cg 0.4 m below the floor; the floor above the unit and the frame's
mount points must be interface points of the shell (``carbody3d.shell_points``, checked by
:func:`check_shell_points`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from railvib.core.coupling import attach
from railvib.core.elements import PointRef
from railvib.core.system import LinearSystem
from railvib.errors import SpecError
from railvib.fe.reduction import ModeComparison, compare_modes, reduced_modes
from railvib.models.carbody_shell3d import reduced_shell, shell_mesh
from railvib.models.unit_layout import UnitLayout, unit_geometry, units_for_vehicle

REDUCTIONS = ("guyan", "craig-bampton")


@dataclass(frozen=True)
class EquipmentLayout(UnitLayout):
    """The section-4 unit's layout: 0.6 m left of the centreline, mounts 1.0 m x 0.8 m (railvib's choices)."""

    y: float = 0.6
    half_length: float | None = 0.5
    unit_inertia_xz: tuple[float, float] | None = (8.0, 14.0)
    frame_inertia_xz: tuple[float, float] | None = (1.5, 3.0)


def floor_output(spec, lay: EquipmentLayout) -> str:
    """The name of the floor point above the unit: ``carbody@X,Y,H`` (x from the front end, floor height)."""
    return f"carbody@{spec.equipment[0].position:g},{lay.y:g},{spec.carbody3d.floor_height:g}"


def check_shell_points(spec, lay: EquipmentLayout) -> None:
    """The floor above the unit and the frame's mounts must be ``carbody3d.shell_points`` (within 1 mm)."""
    geo = unit_geometry(spec.equipment[0], spec.carbody.length, lay, spec.carbody3d.floor_height)
    L = spec.carbody.length
    want = [(spec.equipment[0].position, lay.y)] + [(L / 2 - p[0], p[1]) for p in geo.floor_points]
    have = np.asarray(spec.carbody3d.shell_points, float).reshape(-1, 2)
    for x, y in want:
        if have.size == 0 or np.min(np.hypot(have[:, 0] - x, have[:, 1] - y)) > 1e-3:
            raise SpecError(f"carbody3d.shell_points={list(spec.carbody3d.shell_points)}: section4 needs the floor "
                            f"point x={x:g}, y={y:g} m (the unit's floor and frame mounts) among them")


@dataclass(frozen=True, eq=False)
class Section4Host:
    """The 3D vehicle without equipment at the design speed; units are attached per k1."""

    vehicle: object  # railvib.models.vehicle3d.Vehicle3D
    host: LinearSystem
    layout: EquipmentLayout

    @property
    def wheelset_x(self) -> tuple[float, ...]:
        """Global X (forward of the carbody centre) of each axle, front first."""
        s = self.vehicle.spec
        lb, lw = s.bogies.centre_half_distance, s.bogies.wheelbase_half
        return (lb + lw, lb - lw, -lb + lw, -lb - lw)

    def system(self, spec_k) -> LinearSystem:
        """The vehicle with the unit(s) of ``spec_k`` (same vehicle, other equipment values) attached in 3D."""
        veh = self.vehicle
        cg_h = veh.spec.carbody3d.cg_height
        parts = units_for_vehicle(spec_k, lambda x, y, h: PointRef("carbody", (x, y, h - cg_h)), self.layout,
                                  spec_k.carbody3d.floor_height)
        return attach(self.host, lambda p: veh.model.point_map(p) @ veh.t, parts.bodies, parts.elements,
                      parts.branches, parts.forces, parts.points)


def section4_host(spec, layout: EquipmentLayout | None = None) -> Section4Host:
    """Build the host vehicle of a 3D spec whose first unit is two-stage (see the module notes)."""
    from railvib.models.vehicle3d import vehicle3d

    lay = EquipmentLayout() if layout is None else layout
    if not spec.equipment or spec.equipment[0].frame is None:
        raise SpecError(f"vehicle {spec.name!r}: section4 needs a first unit with a frame (two-stage)")
    if spec.carbody3d.flexibility == "shell":
        check_shell_points(spec, lay)
    veh = vehicle3d(spec.replace(equipment=()))
    return Section4Host(veh, veh.system(spec.design_speed / 3.6), lay)


@dataclass(frozen=True)
class ShellSummary:
    """The reduced shell's size and its Table-2 comparison (original against reduced, by order)."""

    comparison: ModeComparison
    n_dof: int
    n_interface: int
    mass: float
    method: str


def table2(spec, n_modes: int | None = None) -> ShellSummary:
    """Table 2 for the spec's shell carbody: the full model's free–free modes against the reduced model's."""
    n = spec.carbody3d.shell_modes if n_modes is None else int(n_modes)
    sc = shell_mesh(spec)
    rs = reduced_shell(spec)
    original = sc.modal_data(sc.modes(n + 4))
    red = reduced_modes(rs.reduced, n + 4)
    return ShellSummary(compare_modes(original, red, n), rs.n_dof, rs.n_interface, sc.total_mass,
                        spec.carbody3d.shell_reduction)
