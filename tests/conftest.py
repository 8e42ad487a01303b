import os

import pytest

os.environ.setdefault("MPLBACKEND", "Agg")


@pytest.fixture
def emu():
    from railvib.spec import load_vehicle

    return load_vehicle("emu-trailer")
