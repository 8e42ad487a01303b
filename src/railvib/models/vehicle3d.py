"""The linear 3D vehicle: carbody, two bogie frames, four wheelsets, 3D suspensions, wheel–rail contact.

Bodies: ``carbody`` (six rigid DOFs and flexible modes: the analytic 3D beam or FE modes, see
:mod:`railvib.models.carbody3d`), ``bogie1`` (front) and ``bogie2`` (six DOFs each), ``wheelset1`` …
``wheelset4`` (front first) with lateral ``y`` and yaw ``rz``; equipment units (and their frames) with
six DOFs each on four 3D rubber mounts per stage under the floor (:mod:`railvib.models.unit_layout`;
inputs ``force:UNIT``, ``force.x:UNIT``, ``force.y:UNIT`` at the unit's centre of gravity). A wheelset runs at constant speed (no longitudinal or spin DOF); its
vertical motion and roll follow the rails (rigid vertical contact) and its rolling-radius difference::

    z_w = z_v − (λ/2) g,     φ_w = (λ/l0)(y_w − y_a) + c/(2 l0)

(``z_v`` vertical profile ``wheelset:N``, ``y_a`` alignment ``alignment:N``, ``c`` cross level
``crosslevel:N`` as a height difference left minus right, ``g`` gauge ``gauge:N``; reference §1.9).
These constraints are eliminated, ``q_full = T q + P w``: ``M = TᵀMT`` etc. and the prescribed motion
enters as ``B0 = −TᵀK P``, ``B1 = −TᵀC P``; the wheelsets' roll inertia against a prescribed roll
acceleration (``I_xx c''/(2 l0)``, a few kg-equivalent) is neglected. Cross level also tilts the normal
forces: a lateral force ``−W c/(2 l0)`` on the wheelset.

Contact (:mod:`railvib.contact`): Hertz ellipse at each wheel's static load, Kalker's coefficients,
``C(V) = C_susp + C_creep/V + V G`` and the non-symmetric ``K``; alignment acts through ``y − y_a``.

Elements, all at their positions and heights above the rail: primary per axle box (x, y, z; the
vertical values of ``primary`` halved), air springs per side (``secondary`` halved), traction rods (x),
lateral and bump stops (linear about the running position: a gap means zero stiffness), anti-roll
bars (roll of carbody against bogie, an added stiffness), lateral dampers (y) and yaw dampers (x) as
Maxwell branches of the core (:class:`~railvib.core.elements.MaxwellBranch`: one internal state, the
damper stroke, no mass); a damper without series stiffness is a plain parallel damper. The static
preload of the air springs and axle boxes adds its gravity stiffness to the bodies' roll and pitch
(:mod:`railvib.models.preload`; ``gravity_stiffness = false`` leaves it out).

``plane="vertical"`` restrains the out-of-plane and longitudinal DOFs and the wheelsets (the yaw and
lateral dampers then do nothing and are left out): what is left is the vertical model's DOFs (bounce,
pitch, vertical bending). A unit keeps its bounce and pitch; its four mounts give it twice the vertical
model's mount stiffness (whose two mount points have one mount's stiffness each), and their
longitudinal stiffness, acting at the floor away from the unit's centre of gravity, adds pitch
stiffness the vertical model lacks (as the air springs' does).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import partial

import numpy as np

from railvib.contact import WheelsetContact, creep_coefficients, hertz_contact, tread_curvatures
from railvib.core.assembly import Model
from railvib.core.body import RIGID_DOFS, Body
from railvib.core.elements import DIRECTIONS, MaxwellBranch, PointRef, SpringDamper
from railvib.core.system import Input, LinearSystem, Output
from railvib.errors import AnalysisError, ModelError
from railvib.models.carbody3d import carbody_basis
from railvib.models.preload import geometric_stiffness, static_preloads
from railvib.models.unit_layout import units_for_vehicle
from railvib.models.vertical import locate_on_carbody
from railvib.spec.vehicle3d import Vehicle3DSpec

PLANES = ("3d", "vertical")
TRACK_CHANNELS = ("wheelset", "alignment", "crosslevel", "gauge")
WHEELSET_DOFS = ("y", "rz")


@dataclass(frozen=True, eq=False)
class Vehicle3D:
    """The assembled 3D vehicle, ready for any speed.

    ``C(V) = c0 + c_creep / V + V g_gyro``; ``m``, ``k``, ``b0``, ``b1`` do not depend on V. The last
    ``n_internal`` DOFs are the strokes of the Maxwell branches (first-order internal states).
    """

    spec: Vehicle3DSpec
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
    t: np.ndarray = field(repr=False)
    p: np.ndarray = field(repr=False)
    kh: np.ndarray | None = field(default=None, repr=False)
    b0h: np.ndarray | None = field(default=None, repr=False)

    @property
    def n(self) -> int:
        return len(self.dofs)

    def damping(self, speed: float) -> np.ndarray:
        """C(V) at ``speed`` (m/s)."""
        if not (np.isfinite(speed) and speed > 0):
            raise AnalysisError(f"speed={speed!r} m/s: must be a finite number > 0")
        return self.c0 + self.c_creep / speed + speed * self.g_gyro

    def system(self, speed: float) -> LinearSystem:
        """The linear system at ``speed`` (m/s)."""
        return LinearSystem(dofs=self.dofs, dof_body=self.dof_body, dof_motion=self.dof_motion, m=self.m,
                            c=self.damping(speed), k=self.k, inputs=self.inputs, b0=self.b0, b1=self.b1,
                            resolver=self._resolver, bodies=self.bodies, n_internal=self.n_internal,
                            kh=self.kh, b0h=self.b0h)

    def _resolver(self, system: LinearSystem, name: str) -> Output:
        return self.resolve(name)

    def resolve(self, name: str) -> Output:
        """An output by name: the core grammar (:meth:`railvib.core.assembly.Model.resolve`) plus
        ``QUANTITY[.DIR]:carbody@X,Y,H`` (X from the front end, Y left, H above the rail)."""
        quantity, _, target = name.partition(":")
        if target.startswith("carbody@") and "," in target:
            out = self._carbody_point(name, quantity, target)
        else:
            out = self.model.resolve(name)
        nf = len(self.model.inputs)
        sa_in = out.sa @ self.p
        if np.any(np.abs(sa_in) > 0):
            raise ModelError(f"output {name!r}: the acceleration of a rail-driven DOF needs w''; ask for a body "
                             "point or the displacement")
        td = np.concatenate([out.td[:nf], out.sd @ self.p])
        tv = np.concatenate([out.tv[:nf], out.sv @ self.p])
        sh = th = None
        if out.sh is not None:  # the loss part of hysteretic mounts' forces (frequency domain)
            sh = out.sh @ self.t
            th = np.concatenate([out.th[:nf] if out.th is not None else np.zeros(nf), out.sh @ self.p])
        return Output(out.name, out.quantity, out.sd @ self.t, out.sv @ self.t, out.sa @ self.t, td, tv, sh, th)

    def _carbody_point(self, name: str, quantity: str, target: str) -> Output:
        parts = target.removeprefix("carbody@").split(",")
        try:
            x, y, h = (float(v) for v in parts)
        except ValueError:
            raise ModelError(f"output {name!r}: expected carbody@X,Y,H (m; from the front end, left, above rail)") from None
        L = self.spec.carbody.length
        if not 0 <= x <= L:
            raise ModelError(f"output {name!r}: x={x:g} must lie on the carbody, 0 to {L:g} m from its front end")
        q, _, d = quantity.partition(".")
        d = d or "z"
        if d not in DIRECTIONS:
            raise ModelError(f"output {name!r}: direction {d!r} unknown; expected x, y or z")
        row = self.model.point_map(PointRef("carbody", (L / 2 - x, y, h - self.spec.carbody3d.cg_height)))[DIRECTIONS[d]]
        zn, zm = np.zeros(self.model.n), np.zeros(len(self.model.inputs))
        rows = {"displacement": (row, zn, zn), "velocity": (zn, row, zn), "acceleration": (zn, zn, row)}
        if q not in rows:
            raise ModelError(f"output {name!r}: quantity {q!r}; expected displacement, velocity or acceleration")
        return Output(name, q, *rows[q], zm, zm)


# --- geometry -----------------------------------------------------------------------------------------
@dataclass(frozen=True)
class _Geometry:
    spec: Vehicle3DSpec

    def centre(self, body: str) -> tuple[float, float]:
        """(X forward of the carbody centre, height above rail) of a body's centre of gravity."""
        s = self.spec
        if body == "carbody":
            return 0.0, s.carbody3d.cg_height
        if body.startswith("bogie"):
            return self.bogie_x(int(body[5:]) - 1), s.bogies3d.cg_height
        if body.startswith("wheelset"):
            w = int(body[8:]) - 1
            return self.wheelset_x(w), s.wheelsets.rolling_radius
        raise ModelError(f"body {body!r} unknown")

    def bogie_x(self, i: int) -> float:
        return (1.0, -1.0)[i] * self.spec.bogies.centre_half_distance

    def wheelset_x(self, w: int) -> float:
        return self.bogie_x(w // 2) + (1.0, -1.0)[w % 2] * self.spec.bogies.wheelbase_half

    def point(self, body: str, x: float, y: float, h: float) -> PointRef:
        """The point of ``body`` at (X forward of the carbody centre, y, height above rail)."""
        xc, hc = self.centre(body)
        r = (x - xc, y, h - hc)
        self.check(body, r)
        return PointRef(body, r)

    def check(self, body: str, r) -> None:
        s = self.spec
        if body == "carbody":
            lx, ly = s.carbody.length / 2, s.carbody3d.width / 2
        elif body.startswith("bogie"):
            lx, ly = s.bogies3d.half_length, s.bogies3d.half_width
        else:
            return
        if abs(r[0]) > lx + 1e-9 or abs(r[1]) > ly + 1e-9:
            raise ModelError(f"element point {body} at offset x={r[0]:g}, y={r[1]:g} m lies outside the body "
                             f"(|x| <= {lx:g}, |y| <= {ly:g} m)")


def _sd(name, group, a, b, k, c=(0.0, 0.0, 0.0)) -> SpringDamper:
    return SpringDamper(name, a, b, stiffness=k, damping=c, group=group)


def _elements(spec: Vehicle3DSpec, geo: _Geometry, plane: str):
    """Parallel elements, Maxwell branches, anti-roll bars (bogie index, stiffness)."""
    p3, s3 = spec.primary3d, spec.secondary3d
    kp, cp = spec.primary.stiffness / 2, spec.primary.damping / 2
    ks, cs = spec.secondary.stiffness / 2, spec.secondary.damping / 2
    h1 = p3.height if p3.height is not None else spec.wheelsets.rolling_radius
    els, series, bars = [], [], []
    sides = (("l", 1.0), ("r", -1.0))
    for i in range(2):
        bg, xb = f"bogie{i + 1}", geo.bogie_x(i)
        for j in range(2):
            w = 2 * i + j + 1
            xw = geo.wheelset_x(w - 1)
            for tag, sg in sides:
                y = sg * p3.lateral_half_spacing
                els.append(_sd(f"primary{w}{tag}", "primary", geo.point(bg, xw, y, h1), geo.point(f"wheelset{w}", xw, y, h1),
                               (p3.longitudinal_stiffness, p3.lateral_stiffness, kp),
                               (p3.longitudinal_damping, p3.lateral_damping, cp)))
        for tag, sg in sides:
            y = sg * s3.lateral_half_spacing
            els.append(_sd(f"secondary{i + 1}{tag}", "secondary", geo.point("carbody", xb, y, s3.height),
                           geo.point(bg, xb, y, s3.height), (s3.longitudinal_stiffness, s3.lateral_stiffness, ks),
                           (s3.longitudinal_damping, s3.lateral_damping, cs)))
        if spec.traction_rods is not None:
            tr = spec.traction_rods
            els.append(_sd(f"traction_rod{i + 1}", "traction_rods", geo.point("carbody", xb, 0.0, tr.height),
                           geo.point(bg, xb, 0.0, tr.height), (tr.stiffness, 0, 0), (tr.damping, 0, 0)))
        if spec.lateral_stops is not None and spec.lateral_stops.linear_stiffness > 0:
            st = spec.lateral_stops
            els.append(_sd(f"lateral_stop{i + 1}", "lateral_stops", geo.point("carbody", xb, 0.0, st.height),
                           geo.point(bg, xb, 0.0, st.height), (0, st.linear_stiffness, 0)))
        if spec.bump_stops is not None and spec.bump_stops.linear_stiffness > 0:
            st = spec.bump_stops
            for tag, sg in sides:
                y = sg * st.lateral_half_spacing
                els.append(_sd(f"bump_stop{i + 1}{tag}", "bump_stops", geo.point("carbody", xb, y, st.height),
                               geo.point(bg, xb, y, st.height), (0, 0, st.linear_stiffness)))
        if spec.anti_roll_bar is not None:
            bars.append((i, spec.anti_roll_bar.stiffness))
        for kind, axis, pair in (("yaw_damper", 0, True), ("lateral_damper", 1, False)):
            d = getattr(spec, f"{kind}s")
            if d is None or plane == "vertical":
                continue
            count = d.count or (2 if pair else 1)
            ys = ([d.lateral_half_spacing, -d.lateral_half_spacing] * count)[:count] if pair else [0.0] * count
            for n_d, y in enumerate(ys):
                a = geo.point("carbody", xb + d.offset, y, d.height)
                b = geo.point(bg, xb + d.offset, y, d.height)
                name = f"{kind}{i + 1}.{n_d + 1}"
                if d.series_stiffness is None:
                    c = [0.0, 0.0, 0.0]
                    c[axis] = d.damping
                    els.append(_sd(name, f"{kind}s", a, b, (0, 0, 0), tuple(c)))
                else:
                    direction = tuple(float(j == axis) for j in range(3))
                    series.append(MaxwellBranch(name, a, b, d.series_stiffness, d.damping, direction, group=f"{kind}s"))
    return els, series, bars


def _contacts(spec: Vehicle3DSpec) -> tuple[WheelsetContact, ...]:
    ws = spec.wheelsets
    ca, cb = tread_curvatures(ws.rolling_radius, ws.rail_crown_radius, ws.wheel_profile_radius)
    out = []
    for load in spec.axle_loads():
        hz = hertz_contact(load / 2, ca, cb, ws.young_modulus, ws.poisson_ratio)
        cr = creep_coefficients(hz, ws.young_modulus, ws.poisson_ratio, ws.creep_reduction)
        out.append(WheelsetContact(cr, ws.conicity, ws.rolling_radius, ws.contact_half_gauge, axle_load=load,
                                   contact_angle=ws.contact_angle, contact_angle_parameter=ws.contact_angle_parameter,
                                   spin_inertia=ws.spin_inertia, spin=ws.spin, gyroscopic=ws.gyroscopic))
    return tuple(out)


def _core_model(spec: Vehicle3DSpec, geo: _Geometry, plane: str, base_dir=None) -> tuple[Model, list]:
    cb, c3, b3, ws = spec.carbody, spec.carbody3d, spec.bogies3d, spec.wheelsets
    bodies = [Body("carbody", cb.mass, np.diag([c3.roll_inertia, cb.pitch_inertia, c3.yaw_inertia]), RIGID_DOFS,
                   carbody_basis(spec, base_dir))]
    points = {"carbody": PointRef("carbody", (0.0, 0.0, 0.0))}
    for i in range(2):
        bodies.append(Body(f"bogie{i + 1}", spec.bogies.mass,
                           np.diag([b3.roll_inertia, spec.bogies.pitch_inertia, b3.yaw_inertia]), RIGID_DOFS))
    for w in range(4):
        bodies.append(Body(f"wheelset{w + 1}", ws.mass, np.diag([ws.roll_inertia, ws.spin_inertia, ws.yaw_inertia]),
                           ("y", "z", "rx", "rz")))
    for b in bodies[1:]:
        points[b.name] = PointRef(b.name, (0.0, 0.0, 0.0))
    elements, branches, bars = _elements(spec, geo, plane)
    # equipment: six-DOF units (and frames) on four 3D mounts per stage under the floor
    units = units_for_vehicle(spec, partial(geo.point, "carbody"), floor_height=c3.floor_height)
    bodies += units.bodies
    elements += units.elements
    branches += units.branches
    points.update(units.points)
    model = Model(tuple(bodies), tuple(elements), units.forces, (), points,
                  locate=partial(locate_on_carbody, length=cb.length), branches=tuple(branches))
    return model, bars


def _kept(body: Body, dof: str, plane: str) -> bool:
    if body.name.startswith("wheelset"):
        return plane == "3d" and dof in WHEELSET_DOFS
    if plane == "3d":
        return True
    if dof in RIGID_DOFS:
        return dof in ("z", "ry")
    motion = body.dof_motions[body.dof_names.index(dof)]
    return body.name != "carbody" or motion.startswith("vertical bending")


def _track_inputs(plane: str) -> list[str]:
    chans = TRACK_CHANNELS if plane == "3d" else TRACK_CHANNELS[:1]
    return [f"{ch}:{w + 1}" for ch in chans for w in range(4)]


def vehicle3d(spec: Vehicle3DSpec, plane: str = "3d", base_dir=None) -> Vehicle3D:
    """The 3D vehicle of ``spec`` (see the module notes); ``plane="vertical"`` restrains it to the
    vertical plane. ``base_dir``: where a relative ``carbody3d.modal_file`` is found."""
    if not isinstance(spec, Vehicle3DSpec):
        raise ModelError(f"vehicle {spec.name!r} is a vertical vehicle (no 3D sections: carbody3d, bogies3d, wheelsets, "
                         "primary3d, secondary3d)")
    if plane not in PLANES:
        raise ModelError(f"plane={plane!r}: expected one of {', '.join(PLANES)}")
    geo = _Geometry(spec)
    model, bars = _core_model(spec, geo, plane, base_dir)
    full = model.assemble()
    offs = model.offsets
    # constraint q_full = T q + P w
    kept = [(b, d) for b in model.bodies for d in b.dof_names if _kept(b, d, plane)]
    track = _track_inputs(plane)
    nb, nf, nt = len(model.branches), model.n, len(track)
    nr = len(kept) + nb
    t, p = np.zeros((nf, nr)), np.zeros((nf, nt))
    col = {f"{b.name}.{d}": j for j, (b, d) in enumerate(kept)}
    for b in model.bodies:
        for k, d in enumerate(b.dof_names):
            key = f"{b.name}.{d}"
            if key in col:
                t[offs[b.name] + k, col[key]] = 1.0
    t[model.n_body_dofs:, len(kept):] = np.eye(nb)  # the branches' strokes, last (internal states)
    ws = spec.wheelsets
    lam, l0 = ws.conicity, ws.contact_half_gauge
    contacts = _contacts(spec) if plane == "3d" else ()
    for w in range(4):
        b = model.body(f"wheelset{w + 1}")
        iz, irx = offs[b.name] + b.dof_names.index("z"), offs[b.name] + b.dof_names.index("rx")
        p[iz, track.index(f"wheelset:{w + 1}")] = 1.0
        if plane == "3d":
            p[iz, track.index(f"gauge:{w + 1}")] = -lam / 2
            t[irx, col[f"{b.name}.y"]] = lam / l0
            p[irx, track.index(f"alignment:{w + 1}")] = -lam / l0
            p[irx, track.index(f"crosslevel:{w + 1}")] = 1 / (2 * l0)
    m = t.T @ full.m @ t
    c0 = t.T @ full.c @ t
    nfor = len(full.inputs)
    k_full = full.k
    if spec.gravity_stiffness:
        k_full = k_full + geometric_stiffness(model, static_preloads(spec))
    k = t.T @ k_full @ t
    b0 = np.hstack([t.T @ full.b0, -t.T @ k_full @ p])
    b1 = np.hstack([t.T @ full.b1, -t.T @ full.c @ p])
    # anti-roll bars: roll of the carbody section over the bogie against the bogie's roll
    for i, kphi in bars:
        xb = geo.bogie_x(i)
        h = spec.carbody3d.cg_height
        roll = [(model.point_map(geo.point(body, xb, 1.0, h))[2] - model.point_map(geo.point(body, xb, -1.0, h))[2]) / 2
                for body in ("carbody", f"bogie{i + 1}")]  # rotation about x of the section: Δu_z / Δy
        row, rowp = (roll[0] - roll[1]) @ t, (roll[0] - roll[1]) @ p
        k += kphi * np.outer(row, row)
        b0[:, nfor:] -= kphi * np.outer(row, rowp)
    c_creep, g_gyro = np.zeros((nr, nr)), np.zeros((nr, nr))
    inputs = tuple(full.inputs) + tuple(Input(n, "displacement") for n in track)
    for w, con in enumerate(contacts):
        e = np.zeros((2, nr))
        e[0, col[f"wheelset{w + 1}.y"]] = 1.0
        e[1, col[f"wheelset{w + 1}.rz"]] = 1.0
        kc = con.stiffness()
        k += e.T @ kc @ e
        c_creep += e.T @ con.creep_damping() @ e
        g_gyro += e.T @ con.gyroscopic_matrix() @ e
        b0[:, nfor + track.index(f"alignment:{w + 1}")] += e.T @ kc[:, 0]
        b0[:, nfor + track.index(f"crosslevel:{w + 1}")] += -con.axle_load / (2 * l0) * e[0]
    dofs = tuple(f"{b.name}.{d}" for b, d in kept) + full.dofs[model.n_body_dofs:]
    dof_body = tuple(b.name for b, _ in kept) + full.dof_body[model.n_body_dofs:]
    dof_motion = tuple(b.dof_motions[b.dof_names.index(d)] for b, d in kept) + full.dof_motion[model.n_body_dofs:]
    bodies = tuple(dict.fromkeys(b.name for b, _ in kept))
    kh = b0h = None
    hyst = model.hysteretic_matrices()
    if hyst is not None:  # hysteretic rubber: frequency-domain loss stiffness, through the same constraint
        kh_full, b0h_full = hyst
        kh = t.T @ kh_full @ t
        b0h = np.hstack([t.T @ b0h_full, -t.T @ kh_full @ p])
    return Vehicle3D(spec=spec, dofs=dofs, dof_body=dof_body, dof_motion=dof_motion, bodies=bodies, inputs=inputs,
                     m=m, c0=c0, k=k, c_creep=c_creep, g_gyro=g_gyro, b0=b0, b1=b1, n_internal=nb,
                     contacts=contacts, model=model, t=t, p=p, kh=kh, b0h=b0h)

