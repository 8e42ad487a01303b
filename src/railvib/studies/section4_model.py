"""The vehicle of ``railvib study section4``: the 3D vehicle with contact, the reduced shell carbody and the unit in 3D.

Vehicle. :func:`railvib.models.build.model` of the spec at its design speed (``paper-3d``:
``carbody3d.flexibility = "shell"``, the built-in shell carbody reduced by Guyan or Craig–Bampton to
interface nodes with their rotations, the suspension brackets below the floor carried by the rigid
offset ``u + θ × r``, see :mod:`railvib.models.carbody_shell3d`), six-DOF bogies, 3D suspensions with
Maxwell yaw and lateral dampers, four wheelsets with linearised wheel–rail contact. The vehicle builds
the two-stage unit itself: six DOFs for unit and frame on four 3D mounts per stage
(:mod:`railvib.models.unit_layout`); the preset's unit layout keys (``lateral_offset = 0.6`` m,
``mount_width``, ``cg_below_floor``, inertias) are railvib's choices, the paper gives none. The shell's
reduction is cached, so a vehicle per k1 costs milliseconds.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

from railvib.core.system import LinearSystem
from railvib.errors import SpecError
from railvib.fe.reduction import ModeComparison, compare_modes, reduced_modes
from railvib.models.carbody_shell3d import reduced_shell, shell_mesh
from railvib.models.unit_layout import unit_geometry

REDUCTIONS = ("guyan", "craig-bampton")


def floor_output(spec) -> str:
    """The floor point above the first unit: ``carbody@X,Y,H`` (x from the front end, the floor's height)."""
    eq = spec.equipment[0]
    return f"carbody@{eq.position:g},{eq.lateral_offset or 0.0:g},{spec.carbody3d.floor_height:g}"


def wheelset_x(spec) -> tuple[float, float, float, float]:
    """Global X (forward of the carbody centre) of each axle, front first."""
    lb, lw = spec.bogies.centre_half_distance, spec.bogies.wheelbase_half
    return (lb + lw, lb - lw, -lb + lw, -lb - lw)


def section4_system(spec) -> LinearSystem:
    """The 3D vehicle of a spec whose first unit is two-stage, at its design speed."""
    from railvib.models.build import model as build_model

    if not spec.equipment or spec.equipment[0].frame is None:
        raise SpecError(f"vehicle {spec.name!r}: section4 needs a first unit with a frame (two-stage)")
    return build_model(spec, plane="3d").system(spec.design_speed / 3.6)


def unit_layout(spec):
    """The first unit's 3D layout as the vehicle builds it (:func:`railvib.models.unit_layout.unit_geometry`)."""
    return unit_geometry(spec.equipment[0], spec.carbody.length, None, spec.carbody3d.floor_height).layout


@dataclass(frozen=True)
class ShellSummary:
    """The reduced shell's size and its Table-2 comparison (original against reduced, by order)."""

    comparison: ModeComparison
    n_dof: int
    n_interface: int
    mass: float
    method: str


def table2(spec, n_modes: int | None = None, original=None) -> ShellSummary:
    """Table 2 for the spec's shell carbody: the full model's free–free modes against the reduced model's.

    ``original``: the full model's modes (:func:`original_modes` of the spec) where already computed.
    """
    n = spec.carbody3d.shell_modes if n_modes is None else int(n_modes)
    sc = shell_mesh(spec)
    rs = reduced_shell(spec)
    if original is None:
        original = _original_modes(sc, n + 4)
    red = reduced_modes(rs.reduced, n + 4)
    return ShellSummary(compare_modes(original, red, n), rs.n_dof, rs.n_interface, sc.total_mass,
                        spec.carbody3d.shell_reduction)


def original_modes(spec, n_modes: int | None = None):
    """The full shell's lowest ``n_modes + 4`` free–free modes at every node, labelled, as Table 2 takes them."""
    n = spec.carbody3d.shell_modes if n_modes is None else int(n_modes)
    return _original_modes(shell_mesh(spec), n + 4)


@lru_cache(maxsize=1)
def _original_modes(sc, n: int):
    """The full shell's modes at every node with their family labels, shared by the Table 2 of each
    reduction (labelling them is a fit per cross-section, as costly as a reduced eigenproblem)."""
    return sc.modal_data(sc.modes(n))
