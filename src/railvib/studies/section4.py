"""The seed paper's Section 4.2–4.3 (Fig. 13–16, Table 2) in 3D: a two-stage unit under an FE carbody at 250 km/h.

Vehicle: preset ``paper-3d`` on railvib's 3D vehicle (:func:`railvib.models.build.model`: wheel–rail
contact at the design speed, six-DOF bogies, 3D suspensions with Maxwell yaw and lateral dampers) with
the built-in shell carbody reduced by Guyan (as the paper; Craig–Bampton with ``method``) to interface
nodes with their rotations (``carbody3d.flexibility = "shell"``, :mod:`railvib.models.carbody_shell3d`);
the 120 kg unit on a 20 kg frame, six DOFs each on four 3D mounts per stage, built by the vehicle from
the preset's equipment keys (:mod:`railvib.studies.section4_model`). The unit's static vertical stiffness per mount k1 is swept; the
frame's stays 500 kN/m, both with the ratio 1.45.

* Fig. 13–14 (no track irregularity): steady response to a 25 Hz unbalance rotating in the horizontal
  plane (``F_x = U ω² cos ωt``, ``F_y = U ω² sin ωt``, U from the preset): acceleration amplitudes of
  unit, frame and the floor above the unit, suspension force amplitudes, and the unit's suspension
  frequencies (modes of the whole vehicle, and on a rigid base).
* Fig. 15–16: time response (exact FOH) to the Chinese high-speed track spectrum (vertical profile and
  alignment, each axle delayed by its position) plus the same unbalance: floor accelerations above the
  unit, and the Welch spectrum of the lateral one.
* Table 2: the shell carbody's free–free modes against the reduced (substructure) model's.
* Cross-check (``cross_check``): the same vehicle and unit with the analytic 3D beam carbody of the preset.
"""

from __future__ import annotations

from functools import partial

import numpy as np
import xarray as xr

from railvib.analysis.frequency_response import frequency_response
from railvib.analysis.modes import modal_analysis
from railvib.analysis.static import static_deflections
from railvib.analysis.time_response import check_time_step, time_response
from railvib.errors import SpecError
from railvib.fe.aside import Aside
from railvib.models.carbody_shell3d import reduced_shell, shell_mesh
from railvib.models.unit_layout import rigid_base_model
from railvib.progress import stage
from railvib.spec import load_vehicle, with_values
from railvib.studies.common import Finding, StudyResult, welch_psd
from railvib.studies.section4_model import (
    REDUCTIONS,
    floor_output,
    original_modes,
    section4_system,
    table2,
    unit_layout,
    wheelset_x,
)
from railvib.track.spectra import spectrum
from railvib.track.synthesis import synthesize_profile

K1 = (60e3, 100e3, 150e3, 200e3, 300e3, 500e3, 700e3, 1000e3)  # N/m per mount, static vertical
TIME_K1 = (60e3, 150e3, 300e3, 500e3, 1000e3)
UNBALANCE_HZ = 25.0
TRACK = "china-hsr"
PAPER = {"f_60": 8.0, "f_150": 12.0, "resonance_k": 150e3, "recommended": (300e3, 500e3),
         "table2_original": (9.67, 11.50, 12.15, 13.46, 14.54, 15.75),
         "table2_substructure": (9.69, 11.56, 12.18, 13.54, 14.69, 15.81), "fig16_hz": (10.0, 14.5)}
PLACES = ("unit", "frame", "floor")


def _targets(unit: str, floor: str) -> dict[str, str]:
    return {"unit": unit, "frame": f"{unit}.frame", "floor": floor}


MOTIONS = ("bounce", "lateral", "longitudinal", "roll", "pitch", "yaw")


def _unit_frequencies(modes, unit: str) -> dict[str, float]:
    out = {}
    for motion in MOTIONS:
        label = f"{unit} {motion}"
        out[motion] = float(modes.frequency_hz[modes.find(label)]) if label in modes.labels else float("nan")
    return out


def _track_inputs(wheelset_x, t: np.ndarray, speed: float, seed: int) -> dict[str, np.ndarray]:
    xw = np.asarray(wheelset_x)
    span = float(xw.max() - xw.min())
    length = speed * (t[-1] - t[0]) + span + 10.0
    out = {}
    for channel, prefix, s in (("vertical", "wheelset", seed), ("alignment", "alignment", seed + 1)):
        sp = spectrum(TRACK, channel)
        prof = synthesize_profile(sp, max(length, 1.05 / sp.band[0]), 0.1, seed=s)
        for a, x in enumerate(xw, start=1):  # axle a meets a track point at (x_max - x_a) / V later
            out[f"{prefix}:{a}"] = prof.at(speed * t + (x - xw.min()) + 5.0)
    return out


def run(preset: str = "paper-3d", *, element_size: float | None = None, stations: int | None = None,
        n_modes: int | None = None, method: str | None = None, stiffnesses=K1, time_stiffnesses=TIME_K1,
        duration: float = 6.0, dt: float = 1e-3, seed: int = 4,
        cross_check: bool = True, compare_methods: bool = True, cache: bool = True) -> StudyResult:
    """Run the study. ``element_size``, ``stations``, ``n_modes``, ``method`` override the preset's
    ``carbody3d.shell_*`` keys (small values make it fast for tests); ``compare_methods`` adds the other
    reduction (Craig–Bampton for Guyan and back) to Table 2; ``cache=False`` neither reads nor writes the
    FE disk cache (:mod:`railvib.fe.cache`: the shell's modes and reductions); the other keywords are
    the study's."""
    from railvib.fe.cache import caching
    from railvib.progress import job

    with caching(cache), job("section4", 1 + len(stiffnesses)):
        return _run(preset, element_size, stations, n_modes, method, stiffnesses, time_stiffnesses, duration,
                    dt, seed, cross_check, compare_methods)


def _run(preset, element_size, stations, n_modes, method, stiffnesses, time_stiffnesses, duration, dt, seed,
         cross_check, compare_methods) -> StudyResult:
    spec = load_vehicle(preset)
    if not hasattr(spec, "secondary3d") or not spec.equipment or spec.equipment[0].frame is None:
        raise SpecError(f"vehicle {preset!r}: section4 needs a 3D vehicle whose first unit is two-stage (a frame)")
    if spec.carbody3d.flexibility != "shell":
        raise SpecError(f"vehicle {preset!r}: carbody3d.flexibility={spec.carbody3d.flexibility!r}, section4 "
                        "expects 'shell' (the FE carbody in the vehicle)")
    over = {"shell_element_size": element_size, "shell_stations": stations, "shell_modes": n_modes,
            "shell_reduction": method}
    spec = with_values(spec, {f"carbody3d.{k}": v for k, v in over.items() if v is not None})
    c3 = spec.carbody3d
    lay = unit_layout(spec)
    unit = spec.equipment[0].name
    key = f"equipment.{unit}.mount_stiffness"
    other_method = next(m for m in REDUCTIONS if m != c3.shell_reduction)
    floor = floor_output(spec)
    targets = _targets(unit, floor)
    speed = spec.design_speed / 3.6
    u = spec.equipment[0].unbalance or 0.02
    w_u = 2 * np.pi * UNBALANCE_HZ
    ks = [float(k) for k in stiffnesses]
    import railvib.models.build  # noqa: F401 - the vehicle builder (and wheel-rail contact) imported once, before the forks

    shell_mesh(spec)  # meshed before the fork, for both processes
    # on the second core meanwhile: the full shell's modes (Table 2) and the beam-carbody vehicles
    side = Aside(lambda: original_modes(spec),
                 (lambda: _cross_check(spec, key, ks, floor, u, w_u)) if cross_check else (lambda: None))
    try:
        return _sweep(spec, c3, lay, unit, key, other_method, floor, targets, speed, u, w_u, ks, time_stiffnesses,
                      duration, dt, seed, compare_methods, side)
    finally:
        side.close()


def _sweep(spec, c3, lay, unit, key, other_method, floor, targets, speed, u, w_u, ks, time_stiffnesses, duration,
           dt, seed, compare_methods, side) -> StudyResult:
    stage(f"FE carbody, {c3.shell_reduction}{f' and {other_method}' if compare_methods else ''} (Table 2)")
    other_spec = with_values(spec, {"carbody3d.shell_reduction": other_method}) if compare_methods else None
    if other_spec is not None and other_method == "craig-bampton":
        # Craig-Bampton first: the Guyan reduction of the same interface then reuses its condensation
        reduced_shell(other_spec)
    reduced_shell(spec)
    original = side.result(0)
    other = None if other_spec is None else table2(other_spec, original=original)
    shell = table2(spec, original=original)
    nk = len(ks)
    amp = {f"{q}_{d}": np.zeros(nk) for q in PLACES for d in "xyz"}
    force = {f"{g}_{d}": np.zeros(nk) for g in ("stage1", "mounts") for d in "yz"}
    freq_vehicle = {m: np.zeros(nk) for m in MOTIONS}
    freq_rigid = {m: np.zeros(nk) for m in MOTIONS}
    deflection = np.zeros((nk, 2))
    t = np.arange(0.0, duration, dt)
    tk = [float(k) for k in time_stiffnesses]
    hist = np.zeros((len(tk), t.size, 2))

    def point(k: float) -> dict:
        return _point(with_values(spec, {key: k}), unit, targets, floor, u, w_u, t, speed, seed, dt, k in tk)

    # the last stiffnesses on the second core (the shell is reduced: the fork inherits it); one more here,
    # since the forked process's first vehicle costs several (it writes to memory pages shared with this one)
    half = (nk + 2) // 2
    rest = Aside(*(partial(point, k) for k in ks[half:]))
    carbody_modes = None
    try:
        for i, k in enumerate(ks):
            stage(f"k1 {k / 1e3:g} kN/m" + (", time run" if k in tk else ""))
            r = point(k) if i < half else rest.result(i - half)
            if carbody_modes is None:
                carbody_modes = r["carbody_modes"]
            for m in MOTIONS:
                freq_vehicle[m][i], freq_rigid[m][i] = r["vehicle"][m], r["rigid"][m]
            deflection[i] = r["deflection"]
            for j, q in enumerate(list(amp)):
                amp[q][i] = r["response"][j]
            for j, g in enumerate(list(force)):
                force[g][i] = r["response"][len(amp) + j]
            if r["history"] is not None:
                hist[tk.index(k)] = r["history"]
    finally:
        rest.close()
    data = _datasets(ks, tk, t, hist, amp, force, freq_vehicle, freq_rigid, deflection, shell, carbody_modes, dt,
                     side.result(1),
                     {"unbalance_kgm": u, "speed_kmh": spec.design_speed, "track": TRACK, "method": c3.shell_reduction,
                      "element_size": c3.shell_element_size, "fe_dofs": shell.n_dof,
                      "interface_nodes": shell.n_interface, "rotations": int(c3.shell_rotations)},
                     other=other)
    notes = (
        ("vehicle: railvib's 3D vehicle (models/vehicle.py) with wheel-rail contact at the design speed and the "
         f"built-in shell carbody ({shell.n_dof} DOFs, element {c3.shell_element_size:g} m, FE mass "
         f"{shell.mass / 1e3:.1f} t) reduced by {c3.shell_reduction} to {shell.n_interface} interface nodes "
         f"({'with' if c3.shell_rotations else 'without'} their rotations), {c3.shell_modes} reduced modes; "
         "suspension brackets below the floor carried by the rigid offset u + theta x r of their floor node "
         "(models/carbody_shell3d.py); the unit and frame six-DOF bodies built by the vehicle (models/unit_layout.py)"),
        (f"unbalance U = {u:g} kg m rotating in the horizontal plane at {UNBALANCE_HZ:g} Hz; mounts isotropic "
         f"(kx = ky = kz x {lay.lateral_ratio:g}), unit {lay.y:g} m left of the centreline at x = "
         f"{spec.equipment[0].position:g} m, its cg {lay.unit_depth:g} m below the floor; rubber '{lay.rubber}'"),
        (f"track: {TRACK} vertical profile and alignment at {spec.design_speed:g} km/h, seed {seed}, "
         f"{duration:g} s at dt = {dt:g} s; spectra by Welch (2 s segments) after the first second"),
    )
    return StudyResult("section4", "two-stage unit under an FE carbody in 3D at 250 km/h (paper Fig. 13-16, Table 2)",
                       data, findings(data), figures=_figures(data), notes=notes)


def _point(spec_k, unit: str, targets: dict[str, str], floor: str, u: float, w_u: float, t: np.ndarray, speed: float,
           seed: int, dt: float, time_run: bool) -> dict:
    """One k1 of the sweep (``spec_k`` has it): the vehicle's modes and 25 Hz response, the unit on a rigid
    base, and with ``time_run`` the floor accelerations on the track."""
    system = section4_system(spec_k)
    modes = modal_analysis(system)
    out = {"carbody_modes": [(float(f), lab) for f, lab in zip(modes.frequency_hz, modes.labels)
                             if lab.startswith("carbody ") and "1st" in lab],
           "vehicle": _unit_frequencies(modes, unit)}
    ground = rigid_base_model(spec_k.equipment[0], spec_k.carbody.length, None, spec_k.carbody3d.floor_height)
    out["rigid"] = _unit_frequencies(modal_analysis(ground.assemble()), unit)
    defl = static_deflections(ground)
    out["deflection"] = [max(d.deflection for d in defl if d.group == g) for g in (f"{unit}.stage1", f"{unit}.mounts")]
    names = [f"acceleration.{d}:{targets[q]}" for q in PLACES for d in "xyz"]
    names += [f"force.{d}:{unit}.{g}" for g in ("stage1", "mounts") for d in "yz"]
    h = frequency_response(system, [f"force.x:{unit}", f"force.y:{unit}"], system.output_set(names),
                           [UNBALANCE_HZ], method="direct")["H"].values[:, :, 0]
    out["response"] = np.abs(u * w_u**2 * (h[:, 0] - 1j * h[:, 1]))
    out["history"] = None
    if time_run:
        check_time_step(system, dt, max_frequency=0.1 / dt)
        w = _track_inputs(wheelset_x(spec_k), t, speed, seed)
        w[f"force.x:{unit}"] = u * w_u**2 * np.cos(w_u * t)
        w[f"force.y:{unit}"] = u * w_u**2 * np.sin(w_u * t)
        ins = list(w)
        out["history"] = time_response(system, system.output_set([f"acceleration.z:{floor}", f"acceleration.y:{floor}"]),
                                       t, np.column_stack([w[n_] for n_ in ins]), inputs=ins)["y"].values
    return out


def _cross_check(spec, key: str, ks, floor: str, u: float, w_u: float) -> dict[str, list[float]]:
    """The same vehicle and unit with the preset's analytic 3D beam carbody instead of the shell, per k1:
    the unit's bounce and lateral frequencies and the 25 Hz accelerations of unit and floor."""
    unit = spec.equipment[0].name
    names = {"unit_y": f"acceleration.y:{unit}", "unit_z": f"acceleration.z:{unit}",
             "floor_y": f"acceleration.y:{floor}", "floor_z": f"acceleration.z:{floor}"}
    values: dict[str, list[float]] = {}
    for k in ks:
        system = section4_system(with_values(spec, {key: k, "carbody3d.flexibility": "beam"}))
        for m, f in _unit_frequencies(modal_analysis(system), unit).items():
            if m in ("bounce", "lateral"):
                values.setdefault(f"frequency_{m}", []).append(f)
        h = frequency_response(system, [f"force.x:{unit}", f"force.y:{unit}"], system.output_set(list(names.values())),
                               [UNBALANCE_HZ], method="direct")["H"].values[:, :, 0]
        for name, val in zip(names, np.abs(u * w_u**2 * (h[:, 0] - 1j * h[:, 1]))):
            values.setdefault(f"acceleration_{name}", []).append(float(val))
    return values


def _datasets(ks, tk, t, hist, amp, force, fv, fr, deflection, shell, carbody_modes, dt, cross, attrs, other=None):
    k_coord = {"k1": ("k1", ks, {"units": "N/m", "long_name": "unit mount stiffness per mount, static vertical"})}
    v = {}
    for q, a in amp.items():
        v[f"acceleration_{q}"] = ("k1", a, {"units": "m/s^2", "long_name": f"{UNBALANCE_HZ:g} Hz amplitude, {q}"})
    for g, a in force.items():
        v[f"force_{g}"] = ("k1", a, {"units": "N", "long_name": f"{UNBALANCE_HZ:g} Hz suspension force amplitude"})
    for m in fv:
        v[f"frequency_{m}"] = ("k1", fv[m], {"units": "Hz", "long_name": f"unit {m} mode in the vehicle"})
        v[f"frequency_{m}_rigid_base"] = ("k1", fr[m], {"units": "Hz", "long_name": f"unit {m} on a rigid base"})
    v["static_deflection_stage1"] = ("k1", deflection[:, 0], {"units": "m", "long_name": "largest unit mount"})
    v["static_deflection_stage2"] = ("k1", deflection[:, 1], {"units": "m", "long_name": "largest frame mount"})
    for name, vals in (cross or {}).items():
        unit = "Hz" if name.startswith("frequency") else "m/s^2"
        v[f"{name}_beam"] = ("k1", np.asarray(vals), {"units": unit, "long_name": "same 3D vehicle, analytic "
                                                                                    "3D beam carbody"})
    cb = [f for f, _ in carbody_modes]
    steady = xr.Dataset(v, coords=k_coord, attrs={**attrs, "study": "section4", "unbalance_hz": UNBALANCE_HZ,
                                                  "carbody_modes_hz": cb,
                                                  "carbody_mode_labels": [lab for _, lab in carbody_modes]})
    keep = t >= 1.0
    fs = 1.0 / dt
    f_w, p_w = welch_psd(hist[:, keep, :], fs, round(2.0 / dt), axis=1)
    time_ds = xr.Dataset(
        {"floor_acceleration_z": (("k1", "time"), hist[:, :, 0], {"units": "m/s^2"}),
         "floor_acceleration_y": (("k1", "time"), hist[:, :, 1], {"units": "m/s^2"}),
         "psd_z": (("k1", "frequency"), p_w[:, :, 0], {"units": "(m/s^2)^2/Hz"}),
         "psd_y": (("k1", "frequency"), p_w[:, :, 1], {"units": "(m/s^2)^2/Hz"})},
        coords={"k1": ("k1", tk, {"units": "N/m"}), "time": ("time", t, {"units": "s"}),
                "frequency": ("frequency", f_w, {"units": "Hz"})}, attrs={**attrs, "study": "section4"})
    c = shell.comparison
    table = xr.Dataset(
        {"original_hz": ("mode", c.original_hz, {"units": "Hz"}), "reduced_hz": ("mode", c.reduced_hz, {"units": "Hz"}),
         "error_percent": ("mode", c.error_percent, {"units": "%", "long_name": "(original - reduced)/original"}),
         "mac": ("mode", c.mac_diagonal, {"units": "1"}),
         "label": ("mode", np.array([str(s) for s in c.labels], dtype=object))},
        coords={"mode": np.arange(1, c.original_hz.size + 1)},
        attrs={**attrs, "paper_original_hz": list(PAPER["table2_original"]),
               "paper_substructure_hz": list(PAPER["table2_substructure"])})
    if other is not None:  # the other reduction of the same interface, for comparison
        tag = other.method.replace("-", "_")
        oc = other.comparison
        table[f"reduced_hz_{tag}"] = ("mode", oc.reduced_hz, {"units": "Hz", "long_name": f"{other.method} substructure"})
        table[f"error_percent_{tag}"] = ("mode", oc.error_percent, {"units": "%", "long_name": other.method})
        table[f"mac_{tag}"] = ("mode", oc.mac_diagonal, {"units": "1", "long_name": other.method})
        table.attrs["other_method"] = other.method
    return {"fig13_14_unbalance": steady, "fig15_16_track": time_ds, "table2_carbody_modes": table}


def findings(data: dict[str, xr.Dataset]) -> tuple[Finding, ...]:
    from railvib.studies.section4_findings import all_findings

    return all_findings(data, PAPER)


def _figures(data):
    from railvib.plotting import section4 as plots

    return {
        "fig13_acceleration": lambda: plots.accelerations(data["fig13_14_unbalance"]),
        "fig14_force_frequency": lambda: plots.force_frequency(data["fig13_14_unbalance"], PAPER),
        "fig15_floor_vertical": lambda: plots.histories(data["fig15_16_track"]),
        "fig16_floor_lateral_spectrum": lambda: plots.spectra(data["fig15_16_track"], UNBALANCE_HZ),
        "table2_carbody_modes": lambda: plots.table2(data["table2_carbody_modes"]),
    }
