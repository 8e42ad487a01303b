"""Excitations written as text, as the CLI and study files take them.

``unbalance:UNIT:U=0.02,f=25``, ``unbalance:UNIT:U=0.02,f0=0.1,f1=100,duration=60[,law=log]``,
``impact:UNIT:amplitude=10e3,duration=0.1,period=1.5[,start=0]``, ``sine:airspring:amplitude=0.001,f=5``,
``sine:wheelset:2:amplitude=..,f=..``, ``csv:UNIT:PATH`` (a force on the unit) or ``csv:airspring:PATH``.
"""

from __future__ import annotations

from railvib.errors import SpecError
from railvib.excitation.signals import (
    Excitation,
    HalfSinePulses,
    RunUpUnbalance,
    Sine,
    Unbalance,
    read_series_csv,
)

KINDS = ("unbalance", "impact", "sine", "csv")
BASES = ("airspring",)


def _target_input(target: str) -> str:
    if target in BASES or target.startswith("wheelset:"):
        return target
    return f"force:{target}"


def _params(text: str, allowed: tuple[str, ...], spec: str) -> dict[str, float | str]:
    out: dict[str, float | str] = {}
    for item in filter(None, text.split(",")):
        if "=" not in item:
            raise SpecError(f"excitation {spec!r}: {item!r} is not NAME=VALUE")
        k, v = (s.strip() for s in item.split("=", 1))
        if k not in allowed:
            raise SpecError(f"excitation {spec!r}: parameter {k!r} unknown; expected {', '.join(allowed)}")
        if k == "law":
            out[k] = v
            continue
        try:
            out[k] = float(v)
        except ValueError:
            raise SpecError(f"excitation {spec!r}: {k}={v!r} is not a number") from None
    return out


def parse_excitation(spec: str) -> Excitation:
    """An :class:`Excitation` from its text form (see the module doc)."""
    kind, _, rest = spec.partition(":")
    if kind not in KINDS:
        raise SpecError(f"excitation {spec!r}: kind {kind!r} unknown; expected one of {', '.join(KINDS)}")
    if kind == "csv":
        target, _, path = rest.partition(":")
        if not target or not path:
            raise SpecError(f"excitation {spec!r}: expected csv:TARGET:PATH")
        return read_series_csv(path, _target_input(target))
    target, _, params = rest.rpartition(":")
    if not target:
        raise SpecError(f"excitation {spec!r}: expected {kind}:TARGET:NAME=VALUE,...")
    inp = _target_input(target)
    try:
        if kind == "unbalance":
            p = _params(params, ("U", "f", "f0", "f1", "duration", "law", "phase"), spec)
            if "f" in p:
                return Unbalance(inp, float(p["U"]), float(p["f"]), float(p.get("phase", 0.0)))
            return RunUpUnbalance(inp, float(p["U"]), float(p["f0"]), float(p["f1"]), float(p["duration"]),
                                  str(p.get("law", "linear")))
        if kind == "impact":
            p = _params(params, ("amplitude", "duration", "period", "start"), spec)
            return HalfSinePulses(inp, float(p["amplitude"]), float(p["duration"]), float(p["period"]),
                                  float(p.get("start", 0.0)))
        p = _params(params, ("amplitude", "f"), spec)
        return Sine(inp, float(p["amplitude"]), float(p["f"]))
    except KeyError as exc:
        raise SpecError(f"excitation {spec!r}: parameter {exc.args[0]!r} is required") from None
    except SpecError as exc:
        raise SpecError(f"excitation {spec!r}: {exc.message}") from None
