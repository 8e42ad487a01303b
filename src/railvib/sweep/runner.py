"""Running a sweep: in this process, on a local Dask cluster, or on an existing Dask scheduler.

The work is split into chunks of consecutive design points (:func:`railvib.sweep.store.chunk_ranges`);
each chunk is one call of :func:`railvib.sweep.plan.evaluate_chunk`, a pure function, so a chunk gives
the same numbers wherever it runs. On Dask each chunk is one task; a task whose worker dies is run
again by the scheduler (and ``retries`` covers exceptions), and results come back to this process,
which writes the store. Dask is imported only when a cluster is asked for. In this process the chunks run
on a pool of threads, one per core by default: the stacked LAPACK calls and the numpy loops of a chunk run
without Python's lock, so two cores evaluate two chunks at once.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np
import xarray as xr

from railvib.errors import AnalysisError
from railvib.progress import Progress
from railvib.sweep.plan import Plan, evaluate_chunk, make_plan
from railvib.sweep.store import ChunkStore, chunk_ranges, result_dataset
from railvib.sweep.study import Study

#: Seconds to wait for a scheduler before giving up.
CONNECT_TIMEOUT_S = 3.0
#: Tries of a chunk task that raised (a lost worker is handled by the scheduler itself).
TASK_RETRIES = 3


#: Points per Dask task at least: a task costs the scheduler and the worker a few milliseconds, and a
#: worker's first task builds its affine model (a few assemblies); below this a second worker gains little.
MIN_TASK_POINTS = 1024


def default_chunk_size(study: Study, workers: int | None = None) -> int:
    """Points per chunk (and per Dask task).

    In process: several batches, but at least 8 chunks when that allows (progress, ``--resume``). On
    ``workers`` Dask workers: four tasks per worker (the last tasks of a run overlap less when they are
    small), none smaller than :data:`MIN_TASK_POINTS` or one batch.
    """
    if workers:
        per = -(-study.size // (4 * workers))
        return int(max(study.batch_size, min(MIN_TASK_POINTS, study.size), per))
    per = -(-study.size // 8)
    return int(max(study.batch_size, min(8 * study.batch_size, per)))


def _dask_client(workers: int | None, scheduler: str | None):
    try:
        from distributed import Client, LocalCluster
    except ImportError:
        raise AnalysisError("--workers and --scheduler need Dask: pip install 'railvib[dask]'") from None
    if scheduler is not None:
        if "://" not in scheduler:
            raise AnalysisError(f"--scheduler {scheduler!r}: expected an address like tcp://HOST:PORT")
        try:
            return Client(scheduler, timeout=CONNECT_TIMEOUT_S), None
        except (OSError, TimeoutError) as exc:
            raise AnalysisError(f"--scheduler {scheduler!r}: cannot reach the scheduler within "
                                f"{CONNECT_TIMEOUT_S:g} s ({type(exc).__name__})") from None
    if workers is None or workers < 1:
        raise AnalysisError(f"--workers {workers!r}: expected an integer >= 1")
    with local_worker_config():
        cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, host="127.0.0.1",
                               dashboard_address=None)
    return Client(cluster), cluster


def local_worker_config():
    """Dask settings for the local workers railvib starts: without the nanny's ``MALLOC_TRIM_THRESHOLD_``
    (65 536 by default), whose trimming returns every large numpy temporary to the system, so a worker ran a
    chunk at half the speed of this process."""
    import dask

    return dask.config.set({"distributed.nanny.pre-spawn-environ.MALLOC_TRIM_THRESHOLD_": None})


def _worker_count(client) -> int:
    try:
        return max(1, len(client.scheduler_info().get("workers", {})))
    except Exception:  # noqa: BLE001  (a client that cannot say: size for two)
        return 2


#: Threads of an in-process sweep at most (beyond the cores the chunks only wait for each other).
MAX_THREADS = 16


def default_threads() -> int:
    """Threads of an in-process sweep: the cores this process may run on, at most :data:`MAX_THREADS`."""
    from railvib.forking import cores

    return max(1, min(cores(), MAX_THREADS))


def _in_process(plan: Plan, todo: list[tuple[int, int]], threads: int):
    if threads <= 1 or len(todo) <= 1:
        for start, stop in todo:
            yield evaluate_chunk(plan, start, stop)
        return
    from concurrent.futures import FIRST_COMPLETED, ThreadPoolExecutor, wait

    pool = ThreadPoolExecutor(threads, thread_name_prefix="railvib-sweep")
    queue = iter(todo)
    pending: set = set()
    try:
        while True:
            # two chunks per thread in flight: the threads never wait for this one, memory stays bounded,
            # and an interrupted run loses at most those
            for start, stop in queue:
                pending.add(pool.submit(evaluate_chunk, plan, start, stop))
                if len(pending) >= 2 * threads:
                    break
            if not pending:
                return
            done, pending = wait(pending, return_when=FIRST_COMPLETED)
            for fut in done:
                yield fut.result()
    finally:
        pool.shutdown(wait=True, cancel_futures=True)  # no thread outlives the sweep (forks come after)


def _on_dask(client, plan: Plan, todo: list[tuple[int, int]]):
    from distributed import as_completed

    shared = client.scatter(plan, broadcast=True, hash=False)  # sent to each worker once, not with every task
    futures = [client.submit(evaluate_chunk, shared, start, stop, key=f"railvib-sweep-{plan.digest}-{start}-{stop}",
                             retries=TASK_RETRIES, pure=False) for start, stop in todo]
    for fut, result in as_completed(futures, with_results=True):
        fut.release()
        yield result


def run_sweep(study: Study, out: str | Path | None = None, *, workers: int | None = None,
              scheduler: str | None = None, client=None, resume: bool = False, chunk_size: int | None = None,
              threads: int | None = None, progress: bool | None = None,
              on_chunk: Callable[[dict], None] | None = None) -> xr.Dataset:
    """Evaluate every design point of ``study``.

    Parameters
    ----------
    study
        The study (see :func:`railvib.sweep.load_study`).
    out
        The result file (``.nc`` NetCDF, ``.zarr`` Zarr), written whole at the end; chunks go to
        ``OUT.partial`` while it runs. ``None``: keep the result in memory only.
    workers, scheduler, client
        Run on a local cluster of ``workers`` processes, on the Dask scheduler at ``scheduler``
        (``tcp://HOST:PORT``), or on an existing ``distributed.Client``; none of them: in this process.
    resume
        Finish the interrupted sweep stored at ``OUT.partial`` (only the missing chunks are computed).
    chunk_size
        Points per chunk (default :func:`default_chunk_size`).
    threads
        In this process: chunks evaluated at once (default :func:`default_threads`, one per core; 1: one
        after the other). Results do not depend on it.
    progress
        Progress on stderr (:mod:`railvib.progress`): None (default) a bar on a terminal and a line every few
        seconds otherwise, True the bar, False nothing.
    on_chunk
        Called with each chunk result as it arrives (tests use it to interrupt a run).

    Returns
    -------
    xarray.Dataset
        One variable per metric, dims one per key (product) or ``point`` (zip); ``valid``, ``reason``.
    """
    if sum(x is not None for x in (workers, scheduler, client)) > 1:
        raise AnalysisError("give one of workers, scheduler or client")
    if resume and out is None:
        raise AnalysisError("resume needs the output file of the interrupted sweep")
    stored = ChunkStore.stored_chunk_size(out) if resume and chunk_size is None else None
    if chunk_size is not None:
        chunk = int(chunk_size)
    elif stored is not None:
        chunk = stored
    elif client is not None or scheduler is not None:
        chunk = default_chunk_size(study, _worker_count(client) if client is not None else 2)
    else:
        chunk = default_chunk_size(study, workers)
    if chunk < 1:
        raise AnalysisError(f"chunk_size={chunk_size!r}: expected an integer >= 1")
    if threads is None:
        threads = default_threads()
    elif isinstance(threads, bool) or not isinstance(threads, (int, np.integer)) or threads < 1:
        raise AnalysisError(f"threads={threads!r}: expected an integer >= 1")
    plan = make_plan(study)
    ranges = chunk_ranges(study.size, chunk)
    store = ChunkStore(out, plan, chunk) if out is not None else None
    done = store.open(resume) if store is not None else set()
    todo = [r for r in ranges if r not in done]
    memory: dict[tuple[int, int], dict] = {}
    bar = Progress(study.size, enabled=progress)
    bar.update(sum(b - a for a, b in done))
    own_client = own_cluster = None
    try:
        if workers is not None or scheduler is not None:
            own_client, own_cluster = _dask_client(workers, scheduler)
            client = own_client
        results = _in_process(plan, todo, int(threads)) if client is None else _on_dask(client, plan, todo)
        for res in results:
            if store is not None:
                store.write(res)
            else:
                memory[(res["start"], res["stop"])] = res
            bar.update(res["stop"] - res["start"])
            if on_chunk is not None:
                on_chunk(res)
    finally:
        bar.close()
        if own_client is not None:
            own_client.close()
        if own_cluster is not None:
            own_cluster.close()
    from railvib.sweep.follow import apply_following

    if store is None:
        return apply_following(plan, _from_memory(plan, memory, ranges))
    ds = apply_following(plan, store.assemble())
    store.finish(ds)
    return ds


def _from_memory(plan: Plan, memory: dict, ranges: list[tuple[int, int]]) -> xr.Dataset:
    res = [memory[r] for r in ranges]
    values = np.concatenate([r["values"] for r in res], axis=1)
    valid = np.concatenate([r["valid"] for r in res])
    reason = np.concatenate([r["reason"].astype(object) for r in res])
    return result_dataset(plan, values, valid, reason, sum(r["fallbacks"] for r in res))


def sweep(study: Study, **kwargs) -> xr.Dataset:
    """Shortcut for :func:`run_sweep` in memory (no output file)."""
    return run_sweep(study, None, **kwargs)


__all__ = ["CONNECT_TIMEOUT_S", "default_chunk_size", "default_threads", "make_plan", "run_sweep", "sweep"]
