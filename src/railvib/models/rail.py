"""The wheelsets on the rails: the rail constraint and the linearised wheel–rail contact (3D model).

A wheelset runs at constant speed (no longitudinal or spin DOF); its vertical motion and roll follow the
rails (rigid vertical contact) and its rolling-radius difference::

    z_w = z_v − (λ/2) g,     φ_w = (λ/l0)(y_w − y_a) + c/(2 l0)

(``z_v`` vertical profile ``wheelset:N``, ``y_a`` alignment ``alignment:N``, ``c`` cross level
``crosslevel:N`` as a height difference left minus right, ``g`` gauge ``gauge:N``; reference §1.9). The
constraint ``q_full = T q + P w`` (:class:`railvib.core.constraint.Constraint`) eliminates them; the
wheelsets' roll inertia against a prescribed roll acceleration (``I_xx c''/(2 l0)``, a few kg-equivalent) is
neglected. Cross level also tilts the normal forces: a lateral force ``−W c/(2 l0)`` on the wheelset.

Contact (:mod:`railvib.contact`): Hertz ellipse at each wheel's static load, Kalker's coefficients,
``C(V) = C_susp + C_creep/V + V G`` and the non-symmetric ``K``; alignment acts through ``y − y_a``.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from railvib.core.assembly import Model
from railvib.core.body import RIGID_DOFS, Body
from railvib.core.constraint import Constraint

if TYPE_CHECKING:
    from railvib.contact import WheelsetContact

TRACK_CHANNELS = ("wheelset", "alignment", "crosslevel", "gauge")
WHEELSET_DOFS = ("y", "rz")


def wheelset_bodies(spec) -> list[Body]:
    """The four wheelsets (y, z, rx, rz; z and rx constrained to the rails)."""
    ws = spec.wheelsets
    return [Body(f"wheelset{w + 1}", ws.mass, np.diag([ws.roll_inertia, ws.spin_inertia, ws.yaw_inertia]),
                 ("y", "z", "rx", "rz")) for w in range(4)]


def track_inputs(plane: str) -> list[str]:
    """The track's inputs: the vertical profile under each wheelset, and in 3D alignment, cross level, gauge."""
    chans = TRACK_CHANNELS if plane == "3d" else TRACK_CHANNELS[:1]
    return [f"{ch}:{w + 1}" for ch in chans for w in range(4)]


def contacts(spec) -> tuple[WheelsetContact, ...]:
    """The linearised contact of each wheelset at its static axle load."""
    # imported here: a vertical model has no contact, and the contact package brings scipy.optimize
    from railvib.contact import WheelsetContact, creep_coefficients, hertz_contact, tread_curvatures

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


def _kept(body: Body, dof: str) -> bool:
    if body.name.startswith("wheelset"):
        return dof in WHEELSET_DOFS
    return True


def rail_constraint(spec, model: Model) -> tuple[Constraint, list[tuple[Body, str]]]:
    """``q_full = T q + P w`` of the wheelsets on the rails (see the module notes), and the kept DOFs.

    Every body keeps its DOFs but the wheelsets their ``y`` and ``rz``; the Maxwell branches' strokes stay last.
    """
    offs = model.offsets
    kept = [(b, d) for b in model.bodies for d in b.dof_names if _kept(b, d)]
    track = track_inputs("3d")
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
    for w in range(4):
        b = model.body(f"wheelset{w + 1}")
        iz, irx = offs[b.name] + b.dof_names.index("z"), offs[b.name] + b.dof_names.index("rx")
        p[iz, track.index(f"wheelset:{w + 1}")] = 1.0
        p[iz, track.index(f"gauge:{w + 1}")] = -lam / 2
        t[irx, col[f"{b.name}.y"]] = lam / l0
        p[irx, track.index(f"alignment:{w + 1}")] = -lam / l0
        p[irx, track.index(f"crosslevel:{w + 1}")] = 1 / (2 * l0)
    return Constraint(t, p, tuple(track)), kept


__all__ = ["RIGID_DOFS", "TRACK_CHANNELS", "WHEELSET_DOFS", "contacts", "rail_constraint", "track_inputs",
           "wheelset_bodies"]
