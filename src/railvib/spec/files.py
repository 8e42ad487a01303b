"""Loading vehicle files and presets."""

from __future__ import annotations

import tomllib
from importlib import resources
from pathlib import Path

from railvib.errors import SpecError, nearest
from railvib.spec.schema import from_mapping
from railvib.spec.vehicle import VehicleSpec

PRESET_PACKAGE = "railvib.spec.presets"


def preset_names() -> list[str]:
    """Names of the built-in vehicles."""
    files = resources.files(PRESET_PACKAGE)
    return sorted(p.name[: -len(".toml")] for p in files.iterdir() if p.name.endswith(".toml"))


def parse_vehicle(text: str, source: str = "<string>") -> VehicleSpec:
    """A vehicle spec from TOML text."""
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise SpecError(f"{source}: not valid TOML ({exc})") from None
    from railvib.spec.vehicle3d import Vehicle3DSpec, is_3d  # a file with the 3D sections is a 3D vehicle

    try:
        return from_mapping(Vehicle3DSpec if is_3d(data) else VehicleSpec, data)
    except SpecError as exc:
        raise SpecError(f"{source}: {exc.message}") from None


def load_vehicle(name_or_path: str | Path) -> VehicleSpec:
    """A vehicle from a TOML file path or a preset name (see :func:`preset_names`)."""
    path = Path(name_or_path)
    if path.suffix == ".toml" or path.exists():
        if not path.is_file():
            raise SpecError(f"vehicle file {str(path)!r} does not exist")
        spec = parse_vehicle(path.read_text(encoding="utf-8"), source=str(path))
        return _paths_from(spec, path.resolve().parent)
    names = preset_names()
    if str(name_or_path) not in names:
        raise SpecError(f"vehicle {str(name_or_path)!r} is neither a file nor a preset; {nearest(str(name_or_path), names)}")
    text = resources.files(PRESET_PACKAGE).joinpath(f"{name_or_path}.toml").read_text(encoding="utf-8")
    return parse_vehicle(text, source=f"preset {name_or_path}")


def _paths_from(spec: VehicleSpec, folder: Path) -> VehicleSpec:
    """The spec with the relative file paths it names taken from ``folder`` (the vehicle file's), so a
    vehicle file and its modal data travel together whatever the working directory."""
    from railvib.spec.paths import with_values

    changes = {}
    modes = spec.carbody.modes
    for prefix in ("file:", "carbody:"):
        if modes.startswith(prefix) and not Path(modes[len(prefix):]).is_absolute():
            changes["carbody.modes"] = prefix + str(folder / modes[len(prefix):])
    c3 = getattr(spec, "carbody3d", None)
    if c3 is not None and c3.modal_file and not Path(c3.modal_file).is_absolute():
        changes["carbody3d.modal_file"] = str(folder / c3.modal_file)
    return with_values(spec, changes) if changes else spec
