"""Whether railvib may use the process's other cores now: the cores it may run on, and whether it may fork.

One rule for every piece of work done beside the caller (the report's figure worker and advisor process,
:mod:`railvib.fe.aside`, the sweep's threads): a fork needs the ``fork`` start method, no other thread
running (a fork copies their locks) and a process that is not daemonic (a pool's or cluster's worker may
have no children).
"""

from __future__ import annotations

import os
import threading


def cores() -> int:
    """CPU cores this process may run on."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not Linux
        return os.cpu_count() or 1


def fork_context():
    """multiprocessing's ``fork`` context, or None where the platform has none."""
    import multiprocessing as mp

    try:
        return mp.get_context("fork")
    except ValueError:  # no fork on this platform
        return None


def can_fork() -> bool:
    """A process may be forked here: no other thread runs, the platform forks, and this process is not a
    daemonic one."""
    import multiprocessing as mp

    return threading.active_count() == 1 and not mp.current_process().daemon and fork_context() is not None
