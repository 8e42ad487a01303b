"""The explorer's checks in a process of their own, beside the server.

The checks (:func:`railvib.app.compute.checks`: the report's warnings, static deflection, ride) take 2-3
times as long as the responses that answer a slider, and they run while the slider rests, which is
when the next move of a drag comes. On the server's own thread they held Python's lock and delayed the
next move's responses and their sending by 20-60 ms. Here they run in a spawned process at a lower
scheduling priority: the server's responses and the browser's drawing go first, and the checks of a
design already left stop between their parts (a shared counter says which design is the newest) and are
not shown.

The process builds its own model of the design and its modes (the same functions on the same file, so
the same numbers as the server's). Where no process can be started, :class:`CheckProcess` says so with
``None`` and the page computes the checks on its own thread as before.
"""

from __future__ import annotations

import logging
import multiprocessing as mp
import os
import threading

from railvib.app.compute import Checks

__all__ = ["CheckProcess", "start"]

NICE = 5
"""How much lower the checks' process runs than the server (a drag's responses and drawing first)."""

_log = logging.getLogger(__name__)


def _serve(conn, newest) -> None:
    """The process's loop: ``(generation, spec, track, speed, unit)`` in, ``("ok", Checks | None)`` or
    ``("error", exception)`` out, until the server closes its end."""
    try:
        os.nice(NICE)
    except OSError:  # not allowed here: the checks still run, at the server's priority
        pass
    from railvib.analysis.modes import modal_analysis
    from railvib.app.compute import _system, checks

    while True:
        try:
            generation, spec, track, speed, unit = conn.recv()
        except (EOFError, OSError):  # the server has gone
            return
        try:
            stop = (lambda g=generation: newest.value > g)  # a newer design was asked for
            result = ("ok", None if stop() else checks(spec, modal_analysis(_system(spec)), track, speed, unit,
                                                       stop=stop))
        except Exception as exc:  # noqa: BLE001 (sent back: the page shows its one line)
            result = ("error", exc)
        try:
            conn.send(result)
        except (BrokenPipeError, OSError):
            return


class CheckProcess:
    """One explorer page's checks process; :meth:`run` from one thread at a time (the page's checks worker)."""

    def __init__(self) -> None:
        ctx = mp.get_context("spawn")  # never fork a server with threads
        self._newest = ctx.Value("q", 0, lock=False)
        self._conn, child = ctx.Pipe()
        self._proc = ctx.Process(target=_serve, args=(child, self._newest), name="railvib-explore-checks",
                                 daemon=True)
        self._proc.start()
        child.close()
        self._lock = threading.Lock()

    def newest(self, generation: int) -> None:
        """The page asked for design ``generation``: checks of older ones stop between their parts."""
        self._newest.value = generation

    def run(self, generation: int, spec, track: str, speed_kmh: float, unit: str | None) -> Checks | None:
        """The checks of ``spec`` (None: given up for a newer design); an error of the checks is raised."""
        with self._lock:
            self._conn.send((generation, spec, track, speed_kmh, unit))
            kind, value = self._conn.recv()
        if kind == "error":
            raise value
        return value

    def close(self) -> None:
        """End the process (its page has gone)."""
        try:
            self._conn.close()
        finally:
            self._proc.join(2)
            if self._proc.is_alive():
                self._proc.terminate()


def start() -> CheckProcess | None:
    """A checks process for a served page, or None where none can be started (the page's thread computes)."""
    try:
        return CheckProcess()
    except (OSError, RuntimeError, ImportError) as exc:
        _log.warning("railvib explore: checks on the server's thread (%s)", exc)
        return None
