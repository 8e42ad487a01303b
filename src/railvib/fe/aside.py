"""Work computed aside: in a forked process on another core while the caller computes on, where that pays.

Independent parts of a computation run on the second core while the caller goes on: a Craig–Bampton
reduction's fixed-interface modes beside its constraint modes (:func:`railvib.fe.reduction.craig_bampton`),
a study's full shell modes and cross-check vehicles beside the reduction and the sweep
(:mod:`railvib.studies.section4`); :meth:`Aside.result` waits for the answer (pickled back through a
pipe). Without a second core or a ``fork`` start method, with other threads running in the process (a
fork copies their locks), in a daemonic process (a pool or cluster worker, which may have no children),
or when the forked process fails in any way, the work runs in the caller when its result is asked for:
the same functions, the same numbers.

The forked process reports no progress and leaves the caller's progress bar alone; Ctrl-C ends it
with the caller (its default signal handlers), and :meth:`Aside.close` ends one whose result was never
asked for.
"""

from __future__ import annotations

import os
import signal
import time
from collections.abc import Callable

from railvib.forking import can_fork, cores, fork_context


class Aside:
    """``works`` started in a forked process now (where possible), one after the other; the value of
    the k-th by :meth:`result` ``(k)``, as soon as that one is done.

    Parameters
    ----------
    works
        Zero-argument callables returning picklable values; they must not change state the caller relies
        on (they run in a copy of the process, or later in the caller itself).
    """

    def __init__(self, *works: Callable[[], object]) -> None:
        self._works = works
        self.forked = False  # whether the works run in a forked process
        self._proc = None
        self._conn = None
        self._values: dict[int, object] = {}
        self._received = 0
        #: CPU seconds: the caller's when it forked, and per answer k the forked process's when it was sent
        #: and the caller's when it asked (what a benchmark needs to tell the critical path of a quiet machine)
        self.fork_cpu = time.process_time()
        self.answer_cpu: dict[int, float] = {}
        self.asked_cpu: dict[int, float] = {}
        ctx = fork_context()
        if cores() < 2 or not can_fork():
            return
        import sys

        sys.stdout.flush()
        sys.stderr.flush()
        recv, send = ctx.Pipe(duplex=False)
        try:
            proc = ctx.Process(target=_child, args=(works, send), daemon=True)
            proc.start()
        except (OSError, AssertionError):  # no process to be had: the caller computes them
            recv.close()
            send.close()
            return
        send.close()
        self._proc, self._conn = proc, recv
        self.forked = True

    def result(self, k: int = 0):
        """The value of ``works[k]()``: the forked process's, or computed now where it gave none."""
        self.asked_cpu.setdefault(k, time.process_time())
        while k not in self._values and self._conn is not None and self._received < len(self._works):
            try:
                ok, value, cpu = self._conn.recv()
            except (EOFError, OSError):  # the process died without (all) its answers
                self.close()
                break
            if ok:
                self._values[self._received] = value
                self.answer_cpu[self._received] = cpu
            self._received += 1
        if self._received >= len(self._works):
            self.close()
        if k not in self._values:
            self._values[k] = self._works[k]()
        return self._values[k]

    def close(self) -> None:
        """Wait for (or end) the forked process and free the pipe."""
        if self._conn is not None:
            self._conn.close()
            self._conn = None
        if self._proc is not None:
            self._proc.join(timeout=0.5)
            if self._proc.is_alive():
                self._proc.terminate()
                self._proc.join()
            self._proc = None


def _child(works, send) -> None:  # in the forked process
    signal.signal(signal.SIGINT, signal.SIG_DFL)  # Ctrl-C reaches the process group: end without a word
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    os.environ["RAILVIB_QUIET"] = "1"
    from railvib import progress

    progress._ACTIVE.set(None)  # the caller's bar is the caller's
    try:
        for work in works:
            try:
                answer = (True, work())
            except BaseException:  # noqa: BLE001 - the caller computes it itself and raises what it raises
                answer = (False, None)
            try:
                send.send((*answer, time.process_time()))
            except Exception:  # noqa: BLE001 - an answer that cannot be pickled: the caller computes it
                send.send((False, None, time.process_time()))
    finally:
        send.close()
