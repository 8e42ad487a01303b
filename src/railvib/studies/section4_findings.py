"""Findings of ``railvib study section4``, computed from its datasets against the paper's numbers."""

from __future__ import annotations

import numpy as np
import xarray as xr

from railvib.studies.common import Finding, band_rms


def _at(ds: xr.Dataset, var: str, k: float) -> float:
    """``var`` at stiffness ``k``, interpolated in log k over its finite values (exact at the swept values)."""
    v = ds[var].values
    ok = np.isfinite(v)
    return float(np.interp(np.log(k), np.log(ds["k1"].values[ok]), v[ok])) if ok.any() else float("nan")


def _first(ds: xr.Dataset, family: str) -> float:
    for f, lab in zip(ds.attrs["carbody_modes_hz"], ds.attrs["carbody_mode_labels"]):
        if family in lab:
            return float(f)
    return float("nan")


def _kn(k: float) -> str:
    return f"{k / 1e3:.0f} kN/m"


def _frequency(ds, paper, k_key: str, k: float) -> Finding:
    f_paper = paper[k_key]
    fr = _at(ds, "frequency_bounce_rigid_base", k)
    fv = _at(ds, "frequency_bounce", k)
    err = (fv - f_paper) / f_paper
    return Finding(f"The unit's vertical suspension frequency is {f_paper:g} Hz at k1 = {_kn(k)} (within 5 %)",
                   bool(abs(err) <= 0.05),
                   f"railvib: {fv:.2f} Hz in the vehicle ({err:+.1%}), {fr:.2f} Hz on a rigid base (four mounts per "
                   f"stage, dynamic stiffness 1.45 x static, frame in series); lateral {_at(ds, 'frequency_lateral', k):.2f} Hz, "
                   f"longitudinal {_at(ds, 'frequency_longitudinal', k):.2f} Hz")


def _coincidence(ds, paper) -> Finding:
    ks = ds["k1"].values
    f_b = ds["frequency_bounce_rigid_base"].values  # the suspension frequency itself, before it mixes with the carbody
    modes = [(f, lab) for f, lab in zip(ds.attrs["carbody_modes_hz"], ds.attrs["carbody_mode_labels"])
             if "vertical bending" in lab]
    crossings = [(float(np.exp(np.interp(f, f_b, np.log(ks)))), f, lab) for f, lab in modes if f_b[0] <= f <= f_b[-1]]
    k_star = crossings[0][0] if crossings else float("nan")
    txt = "; ".join(f"{lab} at {f:.2f} Hz is met at {_kn(k)}" for k, f, lab in crossings) or "no vertical bending mode is met"
    return Finding(f"The unit's vertical suspension frequency meets the first carbody bending mode near k1 = "
                   f"{_kn(paper['resonance_k'])} (100-200 kN/m)", bool(100e3 <= k_star <= 200e3),
                   f"unit bounce on a rigid base {f_b[0]:.2f}-{f_b[-1]:.2f} Hz over {_kn(ks[0])}-{_kn(ks[-1])}; {txt} "
                   f"(the paper: 12 Hz at 150 kN/m against its bending mode at 12.15 Hz)")


def _resonance_25(ds, paper) -> Finding:
    ks = ds["k1"].values
    parts, ok = [], True
    for q in ("frame", "floor"):
        a = ds[f"acceleration_{q}_y"].values
        i = int(np.argmax(a))
        ok &= 100e3 <= ks[i] <= 200e3
        parts.append(f"{q} lateral: max {a[i]:.3g} m/s^2 at {_kn(ks[i])} ({a[0]:.3g} at {_kn(ks[0])}, "
                     f"{a[-1]:.3g} at {_kn(ks[-1])})")
    i = int(np.argmax(ds["acceleration_floor_y"].values))
    motions = ("bounce", "lateral", "longitudinal", "roll", "pitch", "yaw")
    near = min(motions, key=lambda m: abs(ds[f"frequency_{m}_rigid_base"].values[i] - ds.attrs["unbalance_hz"]))
    parts.append(f"at {_kn(ks[i])} the unit's {near} mode (rigid base) is at "
                 f"{ds[f'frequency_{near}_rigid_base'].values[i]:.1f} Hz, the closest to the {ds.attrs['unbalance_hz']:g} Hz "
                 "line: railvib's amplification is the unit's rocking resonance, not a carbody mode")
    return Finding("The 25 Hz unbalance response of frame and carbody is amplified sharply near k1 = 150 kN/m",
                   bool(ok), "; ".join(parts))


def _small_k(ds) -> Finding:
    u, fr, fl = (ds[f"acceleration_{q}_y"].values for q in ("unit", "frame", "floor"))
    ok = bool(np.argmin(fr) == 0 and np.argmin(fl) == 0 and np.argmin(u) != 0)
    return Finding("At the smallest k1 the unit's lateral vibration is not the smallest, but what reaches the frame "
                   "and the carbody is", ok,
                   f"lateral at {_kn(ds['k1'].values[0])}: unit {u[0]:.3g} (min {u.min():.3g}), frame {fr[0]:.3g} "
                   f"(min {fr.min():.3g}), floor {fl[0]:.3g} (min {fl.min():.3g}) m/s^2")


def _vertical_trends(ds) -> Finding:
    u, fr, fl = (ds[f"acceleration_{q}_z"].values for q in ("unit", "frame", "floor"))
    dec_u = bool(np.all(np.diff(u) <= 1e-12 * u.max()))
    inc_f = bool(np.all(np.diff(fr) >= -1e-12 * fr.max()))
    i = int(np.argmax(fl))
    hump = 0 < i < fl.size - 1
    return Finding("Vertical 25 Hz response: the unit's falls with k1, the frame's rises, the carbody's rises then falls",
                   dec_u and inc_f and hump,
                   f"unit {u[0]:.3g} -> {u[-1]:.3g} ({'falling' if dec_u else 'not monotonic'}), frame {fr[0]:.3g} -> "
                   f"{fr[-1]:.3g} ({'rising' if inc_f else 'not monotonic'}), floor max {fl[i]:.3g} at "
                   f"{_kn(ds['k1'].values[i])} (ends {fl[0]:.3g}, {fl[-1]:.3g}) m/s^2; vertical motion comes from the "
                   "unit's offset and the mounts below its centre of gravity")


def _recommended(ds, paper) -> Finding:
    lo, hi = paper["recommended"]
    fb1 = _first(ds, "vertical bending")
    f_lo, f_hi = _at(ds, "frequency_bounce_rigid_base", lo), _at(ds, "frequency_bounce_rigid_base", hi)
    d_lo, d_hi = _at(ds, "static_deflection_stage1", lo), _at(ds, "static_deflection_stage1", hi)
    d_soft = float(ds["static_deflection_stage1"].values[0])
    fl = ds["acceleration_floor_y"].values
    ok = fb1 < f_lo <= f_hi <= 1.6 * fb1
    return Finding(f"The recommended {_kn(lo)}-{_kn(hi)} puts the unit's suspension frequency a bit above the first "
                   "carbody bending mode", bool(ok),
                   f"bounce (rigid base) {f_lo:.2f}-{f_hi:.2f} Hz against vertical bending 1 at {fb1:.2f} Hz (x{f_lo / fb1:.2f}-"
                   f"{f_hi / fb1:.2f}); static deflection of the unit mounts {d_lo * 1e3:.2f}-{d_hi * 1e3:.2f} mm "
                   f"({d_soft * 1e3:.2f} mm at {_kn(ds['k1'].values[0])}); floor lateral 25 Hz amplitude "
                   f"{_at(ds, 'acceleration_floor_y', lo):.3g}-{_at(ds, 'acceleration_floor_y', hi):.3g} m/s^2 "
                   f"(range over the sweep {fl.min():.3g}-{fl.max():.3g})")


def _table2(tab, paper) -> Finding:
    n = min(6, tab.sizes["mode"])
    err = tab["error_percent"].values[:n]
    orig, red = tab["original_hz"].values[:n], tab["reduced_hz"].values[:n]
    ok = bool(np.all(red >= orig * (1 - 1e-9)) and np.max(np.abs(err)) <= 2.0)
    rows = ", ".join(f"{o:.2f}/{r:.2f} ({e:+.2f} %)" for o, r, e in zip(orig, red, err))
    po = ", ".join(f"{v:.2f}" for v in paper["table2_original"])
    return Finding("Table 2: the substructure's first six modes lie within 2 % above the original's (paper: "
                   "-0.14 to -1.05 %)", ok,
                   f"{tab.attrs['method']} ({tab.attrs['interface_nodes']} interface nodes of {tab.attrs['fe_dofs']} "
                   f"DOFs): original/reduced {rows}; labels {', '.join(str(s) for s in tab['label'].values[:n])}; "
                   f"the paper's carbody: {po} Hz (a different structure)" + _other_method(tab, n))


def _other_method(tab, n: int) -> str:
    m = tab.attrs.get("other_method")
    if not m:
        return ""
    tag = m.replace("-", "_")
    e = tab[f"error_percent_{tag}"].values
    k = min(n, e.size)
    return (f"; {m} on the same interface: first {k} within {np.abs(e[:k]).max():.2f} %, all {e.size} within "
            f"{np.abs(e).max():.2f} % ({tab.attrs['method']}: {np.abs(tab['error_percent'].values).max():.2f} %)")


def _fig15(ts, paper) -> Finding:
    ks = ts["k1"].values
    keep = ts["time"].values >= 1.0
    rms = np.sqrt(np.mean(ts["floor_acceleration_z"].values[:, keep] ** 2, axis=1))
    i = int(np.argmax(rms))
    rise = float(rms[i] / max(rms[0], rms[-1]))
    ok = bool(100e3 <= ks[i] <= 200e3 and i < ks.size - 1 and rise >= 1.05)
    return Finding("Fig. 15: the floor's vertical acceleration above the unit peaks at k1 = 150 kN/m (at least 5 % "
                   "above both ends of the sweep), then settles", ok,
                   f"maximum at {_kn(ks[i])}, x{rise:.3f} over the larger end; r.m.s. after 1 s: " + ", ".join(f"{_kn(k)} {r:.4f}" for k, r in zip(ks, rms)) + " m/s^2")


def _modes_near(ds, f: float, width: float = 1.5) -> str:
    near = [(fm, lab) for fm, lab in zip(ds.attrs["carbody_modes_hz"], ds.attrs["carbody_mode_labels"])
            if abs(fm - f) <= width]
    return ", ".join(f"{lab} {fm:.2f} Hz" for fm, lab in near) or f"no carbody mode within {width:g} Hz"


def _fig16(ts, paper, ds=None) -> list[Finding]:
    f = ts["frequency"].values
    p = ts["psd_y"].values
    mean = p.mean(axis=0)
    sel = np.flatnonzero((f >= 8.0) & (f <= 17.0))
    loc = [j for j in sel[1:-1] if mean[j] >= mean[j - 1] and mean[j] >= mean[j + 1]]
    peaks = sorted(sorted(loc, key=lambda j: -mean[j])[:2])
    found = [float(f[j]) for j in peaks]
    near = len(found) == 2 and all(min(abs(x - y) for x in found) <= 1.5 for y in paper["fig16_hz"])
    band = band_rms(np.sqrt(p), f, (8.0, 17.0))
    spread = float(band.max() / band.min())
    j25 = int(np.argmin(np.abs(f - 25.0)))
    line = p[:, j25]
    i = int(np.argmax(line))
    hump = 0 < i < line.size - 1
    ks = ts["k1"].values
    return [
        Finding("Fig. 16: the lateral floor spectrum has carbody-mode peaks near 10 and 14.5 Hz that k1 hardly changes",
                bool(near and spread < 1.3),
                f"two largest peaks of the mean spectrum in 8-17 Hz: {', '.join(f'{x:.2f}' for x in found)} Hz "
                f"(resolution {f[1] - f[0]:.2f} Hz; PSD {', '.join(f'{mean[j]:.3g}' for j in peaks)} (m/s^2)^2/Hz; "
                "carbody modes in the vehicle within 1.5 Hz: "
                + ("; ".join(f"{x:.2f} Hz: {_modes_near(ds, x)}" for x in found) if ds is not None else "n/a") + "); "
                f"8-17 Hz r.m.s. spread over k1 x{spread:.2f}"),
        Finding("Fig. 16: the 25 Hz line first grows with k1, then drops and levels off", bool(hump),
                "PSD at 25 Hz: " + ", ".join(f"{_kn(k)} {v:.3g}" for k, v in zip(ks, line)) + " (m/s^2)^2/Hz"),
    ]


def _cross_check(ds, paper) -> Finding | None:
    if "frequency_bounce_beam" not in ds:
        return None
    f60, f150 = _at(ds, "frequency_bounce_beam", 60e3), _at(ds, "frequency_bounce_beam", 150e3)
    s60, s150 = _at(ds, "frequency_bounce", 60e3), _at(ds, "frequency_bounce", 150e3)
    ok = abs(f60 / s60 - 1) <= 0.05 and abs(f150 / s150 - 1) <= 0.05
    ks = ds["k1"].values
    fl, flb = ds["acceleration_floor_y"].values, ds["acceleration_floor_y_beam"].values
    return Finding("Cross-check with the preset's analytic 3D beam carbody in the same vehicle: the unit's vertical "
                   "suspension frequency at 60 and 150 kN/m agrees with the shell vehicle's within 5 % (the paper's tolerance)",
                   bool(ok),
                   f"beam: {f60:.2f} Hz and {f150:.2f} Hz (shell: {s60:.2f}, {s150:.2f} Hz: {f60 / s60 - 1:+.1%}, "
                   f"{f150 / s150 - 1:+.1%}; at 150 kN/m the bounce mixes with the carbody's first bending, which the "
                   "two carbodies place differently); 25 Hz floor lateral "
                   "amplitude, beam vs shell: " + ", ".join(f"{_kn(k)} {a:.3g}/{b:.3g}" for k, a, b in zip(ks, flb, fl))
                   + " m/s^2 (the beam has no local floor flexibility)")


def all_findings(data: dict[str, xr.Dataset], paper: dict) -> tuple[Finding, ...]:
    ds, ts, tab = data["fig13_14_unbalance"], data["fig15_16_track"], data["table2_carbody_modes"]
    out = [_frequency(ds, paper, "f_60", 60e3), _frequency(ds, paper, "f_150", 150e3), _coincidence(ds, paper),
           _resonance_25(ds, paper), _small_k(ds), _vertical_trends(ds), _recommended(ds, paper), _table2(tab, paper)]
    cross = _cross_check(ds, paper)
    if cross is not None:
        out.append(cross)
    if ts.sizes["k1"] >= 3:
        out += [_fig15(ts, paper), *_fig16(ts, paper, ds)]
    return tuple(out)
