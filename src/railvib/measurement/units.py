"""Units of measured channels and their conversion to SI.

Field data arrive in whatever unit the acquisition system was set to: ``g`` and ``mm/s^2`` for
accelerometers, ``mm/s`` for velocity pickups, ``kN`` for load cells. Records inside railvib hold SI
values only; :func:`to_si` gives the factor and the SI unit for a unit label and says whether it knew
the label. Spellings are normalised first: ``m/s²``, ``m/s2``, ``m s^-2``, ``m/s/s`` are all ``m/s^2``.
"""

from __future__ import annotations

import re

STANDARD_GRAVITY = 9.80665  # m/s^2, by definition (CGPM 1901)

# label -> (factor to SI, SI unit)
_TABLE: dict[str, tuple[float, str]] = {
    # acceleration
    "m/s^2": (1.0, "m/s^2"),
    "g": (STANDARD_GRAVITY, "m/s^2"),
    "mg": (1e-3 * STANDARD_GRAVITY, "m/s^2"),
    "mm/s^2": (1e-3, "m/s^2"),
    "cm/s^2": (1e-2, "m/s^2"),
    "gal": (1e-2, "m/s^2"),
    # velocity
    "m/s": (1.0, "m/s"),
    "mm/s": (1e-3, "m/s"),
    "cm/s": (1e-2, "m/s"),
    # displacement
    "m": (1.0, "m"),
    "mm": (1e-3, "m"),
    "um": (1e-6, "m"),
    # force
    "n": (1.0, "N"),
    "kn": (1e3, "N"),
    # time
    "s": (1.0, "s"),
    "ms": (1e-3, "s"),
    # dimensionless
    "1": (1.0, "1"),
    "-": (1.0, "1"),
}


def normalise_unit(label: str) -> str:
    """Return a canonical spelling of a unit label (``"m/s²"`` → ``"m/s^2"``, ``"G"`` → ``"g"``)."""
    s = label.strip().replace("²", "^2").replace("µ", "u").replace("μ", "u").replace("·", " ")
    s = re.sub(r"\s+", " ", s)
    s = re.sub(r"^(\w+)/s/s$", r"\1/s^2", s)
    s = re.sub(r"^(\w+)/s2$", r"\1/s^2", s)
    s = re.sub(r"^(\w+) ?s\^?-2$", r"\1/s^2", s)
    s = re.sub(r"^(\w+) ?s\^?-1$", r"\1/s", s)
    s = s.replace(" ", "")
    if s in ("G", "g0", "gn"):
        return "g"
    if s.lower() in ("n", "kn"):
        return s.lower()
    return s


def to_si(label: str) -> tuple[float, str, bool]:
    """Factor and SI unit for a unit label.

    Parameters
    ----------
    label
        A unit as written in a file header (``"g"``, ``"mm/s^2"``, ``"m/s²"``...).

    Returns
    -------
    factor, si_unit, known
        Multiply values by ``factor`` to get ``si_unit``. For an unknown label the factor is 1, the
        label is returned unchanged and ``known`` is False (the caller decides whether to warn).
    """
    key = normalise_unit(label)
    if key in _TABLE:
        factor, si = _TABLE[key]
        return factor, si, True
    return 1.0, label.strip(), False


def known_units() -> tuple[str, ...]:
    """The unit labels :func:`to_si` converts (in canonical spelling)."""
    return tuple(_TABLE)
