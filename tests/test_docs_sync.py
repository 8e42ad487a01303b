"""The key table of docs/vehicle-file.md is the schema's (every key documented, none stale)."""

from pathlib import Path

from railvib.spec.schema import describe_keys
from railvib.spec.vehicle import VehicleSpec

DOC = Path(__file__).resolve().parents[1] / "docs" / "vehicle-file.md"


def test_vehicle_file_key_table_matches_the_schema():
    rows = [line for line in DOC.read_text(encoding="utf-8").splitlines() if line.startswith("| `")]
    expected = [f"| `{k}` | {t} | {u} | {d} |" for k, t, u, d in describe_keys(VehicleSpec)]
    assert rows == expected, "regenerate the table of docs/vehicle-file.md from railvib.spec.schema.describe_keys"
