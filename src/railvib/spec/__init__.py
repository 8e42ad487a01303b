"""Vehicle specs: TOML files and presets read into frozen, validated dataclasses."""

from railvib.spec.files import load_vehicle, parse_vehicle, preset_names
from railvib.spec.paths import get_value, with_value, with_values
from railvib.spec.vehicle import (
    BogieSpec,
    CarbodySpec,
    EquipmentSpec,
    FrameSpec,
    SuspensionSpec,
    VehicleSpec,
)

__all__ = [
    "BogieSpec", "CarbodySpec", "EquipmentSpec", "FrameSpec", "SuspensionSpec", "VehicleSpec",
    "get_value", "load_vehicle", "parse_vehicle", "preset_names", "with_value", "with_values",
]
