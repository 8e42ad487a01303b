"""Sweeps on a real local Dask cluster (worker processes on loopback): equal results, lost workers."""

import os
import signal
import time

import numpy as np
import pytest

from railvib.errors import AnalysisError
from railvib.sweep import parse_study, run_sweep

distributed = pytest.importorskip("distributed")

STUDY = '''vehicle = "emu-trailer"
batch_size = 8
[vary]
"equipment.transformer.mount_stiffness" = { logspace = [5.0, 7.5, 26] }
"equipment.transformer.mass" = [500.0, 4000.0]
[[metric]]
name = "carbody_peak"
kind = "frf_peak"
input = "force:transformer"
output = "acceleration:carbody@12.5"
band = [0.5, 100.0]
[[metric]]
name = "first_bending_hz"
kind = "mode_frequency"
mode = "carbody bending 1"
[[metric]]
name = "defl"
kind = "static_deflection"
unit = "transformer"
'''


@pytest.fixture(scope="module")
def client():
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                                       dashboard_address=None)
    cl = distributed.Client(cluster)
    yield cl
    cl.close()
    cluster.close()


@pytest.fixture(scope="module")
def serial():
    return run_sweep(parse_study(STUDY), chunk_size=4)


def _equal(a, b):
    for name in ("carbody_peak", "first_bending_hz", "defl", "valid"):
        np.testing.assert_array_equal(a[name].values, b[name].values)


def test_cluster_gives_the_in_process_result(client, serial, tmp_path):
    ds = run_sweep(parse_study(STUDY), tmp_path / "d.nc", client=client, chunk_size=4)
    _equal(ds, serial)


def test_connects_to_a_running_scheduler(client, serial, tmp_path):
    ds = run_sweep(parse_study(STUDY), tmp_path / "s.zarr", scheduler=client.scheduler.address, chunk_size=4)
    _equal(ds, serial)
    assert client.status == "running"  # the sweep closed its own client, not the cluster


def test_sweep_survives_a_killed_worker(client, serial):
    study = parse_study(STUDY)
    pids = sorted(client.run(os.getpid).values())
    assert len(pids) == 2
    killed, after = [], []

    def kill_one(res):
        if killed:
            after.append(res["start"])
        else:  # after the first chunk: the other chunks are queued or running on both workers
            os.kill(pids[0], signal.SIGKILL)
            killed.append(pids[0])

    ds = run_sweep(study, client=client, chunk_size=2, on_chunk=kill_one)
    assert killed and len(after) == study.size // 2 - 1  # every other chunk still arrived
    _equal(ds, serial)
    deadline = time.time() + 30  # the nanny restarts the worker: the cluster is whole again
    while time.time() < deadline and len(client.scheduler_info()["workers"]) < 2:
        time.sleep(0.2)
    assert pids[0] not in client.run(os.getpid).values()


def test_unreachable_scheduler_is_a_clear_error_within_seconds():
    t0 = time.perf_counter()
    with pytest.raises(AnalysisError, match="cannot reach the scheduler") as err:
        run_sweep(parse_study(STUDY), scheduler="tcp://127.0.0.1:9")
    assert time.perf_counter() - t0 < 10
    assert "\n" not in err.value.message
