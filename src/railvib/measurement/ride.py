"""Ride indices from measured floor accelerations, by the ride comfort package.

Each channel is assigned a direction (``x`` longitudinal, ``y`` lateral, ``z`` vertical) and gets:

- ISO 2631-1 frequency-weighted r.m.s. ``a_w`` (Wk for z, Wd for x and y) with its comfort reaction,
  and the vibration dose value VDV (same weighting);
- the Sperling ride index Wz (vertical for z, lateral for y; none for x, which Sperling does not
  define), per consecutive 5 s window, the largest reported (GB/T 5599);
- EN 12299 continuous comfort C_C (5 s moving r.m.s.: Wb for z, Wd for x and y), its maximum, and
  for z the lower bound ``6 a_ZP95^Wb`` of the mean comfort index N_MV.

With one channel in each of the three directions EN 12299's mean comfort index N_MV (simplified
method) is computed; with only a vertical channel its lower bound ``6 a_ZP95^Wb`` and what is
missing (:func:`railvib.comfort.vertical_only_assessment`).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

from railvib.comfort import (
    continuous_comfort,
    mean_comfort,
    sperling_index,
    vdv,
    vertical_only_assessment,
    weighted_rms,
)
from railvib.errors import AnalysisError
from railvib.measurement.records import Record

DIRECTIONS = ("x", "y", "z")
ISO_WEIGHTING = {"x": "Wd", "y": "Wd", "z": "Wk"}
SPERLING_DIRECTION = {"y": "lateral", "z": "vertical"}
#: Shortest record for the indices: one 5 s window (EN 12299, Sperling).
MIN_DURATION_S = 5.0


@dataclass(frozen=True)
class RideIndices:
    """Ride indices per channel and, where the directions allow, EN 12299 N_MV.

    ``comfort_series`` holds each channel's EN 12299 continuous comfort C_C(t): ``(time s, m/s²)``.
    """

    channels: dict[str, dict]
    en12299: dict = field(default_factory=dict)
    comfort_series: dict[str, tuple] = field(default_factory=dict, repr=False)

    def plot(self, **kwargs):
        """C_C(t) of every channel; see :func:`railvib.plotting.measurement.plot_continuous_comfort`."""
        from railvib.plotting.measurement import plot_continuous_comfort

        return plot_continuous_comfort(self, **kwargs)

    def to_dict(self) -> dict:
        return {"channels": self.channels, "en12299": self.en12299}


def _channel_indices(record: Record, name: str, direction: str, series: dict) -> dict:
    acc, fs = record.values(name), record.sample_rate
    w = ISO_WEIGHTING[direction]
    aw = weighted_rms(acc, fs, w)
    dose = vdv(acc, fs, w)
    cc = continuous_comfort(acc, fs, direction)
    series[name] = (cc.time, cc.values)
    out = {
        "direction": direction,
        "rms": float(((acc - acc.mean()) ** 2).mean() ** 0.5),
        "iso2631": {"weighting": w, "a_w": aw.value, "rating": aw.rating, "vdv": dose.value,
                    "vdv_preferred": dose.vdv_preferred},
        "en12299": {"C_C_max": cc.value, "rating": cc.rating, "weighting": "Wb" if direction == "z" else "Wd"},
    }
    if direction == "z":
        out["en12299"]["N_MV_lower_bound"] = vertical_only_assessment(acc, fs).computed["N_MV_lower_bound"]
    if direction in SPERLING_DIRECTION:
        wz = sperling_index(acc, fs, SPERLING_DIRECTION[direction])
        out["sperling"] = {"Wz": wz.value, "mean": wz.mean, "rating": wz.rating, "grade": wz.grade,
                           "window_s": wz.window_s}
    return out


def ride_indices(record: Record, directions: Mapping[str, str]) -> RideIndices:
    """Ride indices of the channels in ``directions`` (channel name → ``"x"``, ``"y"`` or ``"z"``).

    Raises SpecError for a channel not in the record, AnalysisError for an unknown direction, a
    direction given twice or a record shorter than 5 s.
    """
    if not directions:
        raise AnalysisError("ride indices: no channels given; expected at least one channel with a direction")
    record.require_channels(list(directions))
    bad = {c: d for c, d in directions.items() if d not in DIRECTIONS}
    if bad:
        raise AnalysisError(f"ride indices: directions={bad}; expected each of {DIRECTIONS}")
    if record.duration < MIN_DURATION_S:
        raise AnalysisError(f"ride indices: record of {record.duration:g} s; expected at least "
                            f"{MIN_DURATION_S:g} s (one 5 s comfort window)")
    per_dir: dict[str, list[str]] = {d: [c for c, dd in directions.items() if dd == d] for d in DIRECTIONS}
    series: dict[str, tuple] = {}
    channels = {c: _channel_indices(record, c, d, series) for c, d in directions.items()}
    en: dict = {}
    if all(len(per_dir[d]) == 1 for d in DIRECTIONS):
        x, y, z = (record.values(per_dir[d][0]) for d in DIRECTIONS)
        nmv = mean_comfort(x, y, z, record.sample_rate)
        en = {"N_MV": nmv.value, "rating": nmv.rating, "a_p95": nmv.a_p95, "note": nmv.note,
              "channels": {d: per_dir[d][0] for d in DIRECTIONS}}
    elif len(per_dir["z"]) == 1:
        part = vertical_only_assessment(record.values(per_dir["z"][0]), record.sample_rate)
        en = {"N_MV_lower_bound": part.computed["N_MV_lower_bound"], "a_ZP95_Wb": part.computed["a_ZP95_Wb"],
              "rating": part.ratings["N_MV_lower_bound"], "missing": part.missing,
              "channels": {"z": per_dir["z"][0]}}
    else:
        en = {"note": "N_MV needs one channel per direction x, y, z; each vertical channel has its lower bound"}
    return RideIndices(channels, en, series)
