"""The seed paper's vertical model (its Section 3, Eq. 1–7) on the multibody core.

Bodies: the carbody (bounce ``z``, pitch ``ry`` and ``flexible_modes`` free–free bending modes), two
bogies (``z``, ``ry``), each equipment unit (``z``, ``ry``) and, in two-stage isolation, its frame.
The four wheelsets follow prescribed vertical inputs ``wheelset:1`` … ``wheelset:4`` (front first;
rigid rail: zero). With ``support="airspring"`` the bogies are removed and both air springs stand on
one prescribed base input ``airspring``, as the paper does for its amplitude–frequency curves.

Positions in the spec are distances from the carbody's front end; in the core they become offsets
``r_x = L/2 − x`` forward of the carbody centre, so pitch follows the paper's Eq. 4:
``z(x) = z_c + (x − L/2) θ_c + Σ φ_n(x) q_n``.

Inputs: ``force:UNIT`` (vertical force on the unit's centre of gravity, N), ``wheelset:N`` or
``airspring`` (m). Outputs: see :meth:`railvib.core.assembly.Model.resolve`; element groups are
``UNIT.mounts`` (the mounts that load the carbody: the frame's in two-stage isolation),
``UNIT.stage1`` (unit on frame, two-stage only), ``secondary``, ``primary``.
"""

from __future__ import annotations

from functools import partial

import numpy as np

from railvib.carbody import beam
from railvib.core.assembly import DisplacementInput, Model
from railvib.core.body import Body, ModalBasis
from railvib.core.elements import PointForce, PointRef, SpringDamper
from railvib.core.system import LinearSystem
from railvib.errors import ModelError
from railvib.spec.vehicle import EquipmentSpec, VehicleSpec

SUPPORTS = ("bogies", "airspring")


def _pitch_inertia(value: float) -> np.ndarray:
    return np.diag([0.0, value, 0.0])


def _beam_shape(r: np.ndarray, length: float, n_modes: int) -> np.ndarray:
    x = length / 2 - r[0]
    out = np.zeros((3, n_modes))
    out[2] = beam.mode_shapes(np.array([x]), length, n_modes)[0]
    return out


def carbody_modes(spec: VehicleSpec) -> ModalBasis | None:
    """The carbody's free–free modes, or None when ``flexible_modes = 0``.

    ``carbody.modes = "analytic"`` (the default): the uniform beam's bending modes. Any other source (an FE
    beam, a shell carbody, a modal file) goes through :func:`railvib.fe.vehicle_modes.vertical_modal_basis`:
    the vertical translation of its modes along the floor centreline.
    """
    cb = spec.carbody
    n = cb.flexible_modes
    if n == 0:
        return None
    if cb.modes != "analytic":
        from railvib.fe.vehicle_modes import vertical_modal_basis

        return vertical_modal_basis(cb)
    freq = beam.natural_frequencies(cb.mass, cb.length, cb.bending_stiffness, n)
    if cb.structural_damping is not None:
        zeta = beam.kelvin_voigt_damping_ratios(cb.mass, cb.length, cb.bending_stiffness, cb.structural_damping, n)
    else:
        zeta = np.full(n, cb.damping_ratio)
    return ModalBasis(
        frequencies_hz=freq, modal_mass=np.full(n, cb.mass), damping_ratio=zeta,
        labels=tuple(f"bending {i + 1}" for i in range(n)),
        shape=partial(_beam_shape, length=cb.length, n_modes=n),
    )


def wheelset_positions(spec: VehicleSpec) -> np.ndarray:
    """x of the four wheelsets from the carbody's front end, front first."""
    L, lb, lw = spec.carbody.length, spec.bogies.centre_half_distance, spec.bogies.wheelbase_half
    return np.array([L / 2 - lb - lw, L / 2 - lb + lw, L / 2 + lb - lw, L / 2 + lb + lw])


def _mount(name: str, group: str, a: PointRef, b: PointRef, k: float, c: float, ratio: float) -> SpringDamper:
    return SpringDamper(name, a, b, stiffness=(0.0, 0.0, k), damping=(0.0, 0.0, c), dynamic_ratio=ratio, group=group)


def _equipment(eq: EquipmentSpec, L: float) -> tuple[list[Body], list[SpringDamper], dict[str, PointRef]]:
    """Bodies, mounts and named points of one unit (single or two stage)."""
    rc = L / 2 - eq.position  # the unit's centre, forward of the carbody centre
    unit = Body(eq.name, eq.mass, _pitch_inertia(eq.pitch_inertia), ("z", "ry"))
    points = {eq.name: PointRef(eq.name, (0.0, 0.0, 0.0))}
    half = eq.mount_spacing / 2
    if eq.frame is None:
        mounts = [
            _mount(f"{eq.name}.mount{i + 1}", f"{eq.name}.mounts", PointRef(eq.name, (s * half, 0, 0)),
                   PointRef("carbody", (rc + s * half, 0, 0)), eq.mount_stiffness, eq.mount_damping,
                   eq.dynamic_stiffness_ratio)
            for i, s in enumerate((1.0, -1.0))
        ]
        return [unit], mounts, points
    fr = eq.frame
    fname = f"{eq.name}.frame"
    frame = Body(fname, fr.mass, _pitch_inertia(fr.pitch_inertia), ("z", "ry"))
    points[fname] = PointRef(fname, (0.0, 0.0, 0.0))
    fhalf = eq.frame_spacing / 2
    mounts = [
        _mount(f"{eq.name}.mount{i + 1}", f"{eq.name}.stage1", PointRef(eq.name, (s * half, 0, 0)),
               PointRef(fname, (s * half, 0, 0)), eq.mount_stiffness, eq.mount_damping, eq.dynamic_stiffness_ratio)
        for i, s in enumerate((1.0, -1.0))
    ] + [
        _mount(f"{fname}.mount{i + 1}", f"{eq.name}.mounts", PointRef(fname, (s * fhalf, 0, 0)),
               PointRef("carbody", (rc + s * fhalf, 0, 0)), fr.mount_stiffness, fr.mount_damping,
               fr.dynamic_stiffness_ratio)
        for i, s in enumerate((1.0, -1.0))
    ]
    return [unit, frame], mounts, points


def vertical_model(spec: VehicleSpec, support: str = "bogies") -> Model:
    """The multibody model of a vertical vehicle spec.

    Parameters
    ----------
    spec
        The vehicle.
    support
        ``"bogies"`` (the full vehicle on four prescribed wheelsets) or ``"airspring"`` (bogies
        removed, air springs on one prescribed base).
    """
    if support not in SUPPORTS:
        raise ModelError(f"support={support!r}: expected one of {', '.join(SUPPORTS)}")
    cb, bg = spec.carbody, spec.bogies
    L, lb, lw = cb.length, bg.centre_half_distance, bg.wheelbase_half
    bodies = [Body("carbody", cb.mass, _pitch_inertia(cb.pitch_inertia), ("z", "ry"), carbody_modes(spec))]
    elements: list[SpringDamper] = []
    points = {"carbody": PointRef("carbody", (0.0, 0.0, 0.0))}
    inputs: list[DisplacementInput] = []
    ks, cs = spec.secondary.stiffness, spec.secondary.damping
    kp, cp = spec.primary.stiffness, spec.primary.damping
    if support == "bogies":
        for i, s in enumerate((1.0, -1.0)):
            name = f"bogie{i + 1}"
            bodies.append(Body(name, bg.mass, _pitch_inertia(bg.pitch_inertia), ("z", "ry")))
            points[name] = PointRef(name, (0.0, 0.0, 0.0))
            elements.append(SpringDamper(f"secondary{i + 1}", PointRef("carbody", (s * lb, 0, 0)),
                                         PointRef(name, (0.0, 0.0, 0.0)), (0, 0, ks), (0, 0, cs), group="secondary"))
            for j, t in enumerate((1.0, -1.0)):
                w = 2 * i + j + 1
                inputs.append(DisplacementInput(f"wheelset:{w}"))
                elements.append(SpringDamper(f"primary{w}", PointRef(name, (t * lw, 0, 0)), None, (0, 0, kp),
                                             (0, 0, cp), input=f"wheelset:{w}", group="primary"))
    else:
        inputs.append(DisplacementInput("airspring"))
        for i, s in enumerate((1.0, -1.0)):
            elements.append(SpringDamper(f"secondary{i + 1}", PointRef("carbody", (s * lb, 0, 0)), None,
                                         (0, 0, ks), (0, 0, cs), input="airspring", group="secondary"))
    forces = []
    for eq in spec.equipment:
        b, e, p = _equipment(eq, L)
        bodies += b
        elements += e
        points.update(p)
        forces.append(PointForce(f"force:{eq.name}", PointRef(eq.name, (0.0, 0.0, 0.0))))
    return Model(tuple(bodies), tuple(elements), tuple(forces), tuple(inputs), points,
                 locate=partial(locate_on_carbody, length=L))


def locate_on_carbody(body: str, x: float, length: float) -> PointRef:
    """``carbody@X``: the point X m from the front end (offset ``L/2 − X`` from the centre of gravity)."""
    if body != "carbody":
        raise ModelError(f"position {body}@{x:g}: only the carbody has along-body positions (use {body!r} itself)")
    if not 0.0 <= x <= length:
        raise ModelError(f"position carbody@{x:g}: x must lie on the carbody, 0 to {length:g} m from its front end")
    return PointRef("carbody", (length / 2 - x, 0.0, 0.0))


def vertical_system(spec: VehicleSpec, support: str = "bogies") -> LinearSystem:
    """The assembled linear system of :func:`vertical_model`."""
    return vertical_model(spec, support).assemble()
