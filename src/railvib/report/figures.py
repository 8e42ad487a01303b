"""The report's figures drawn to PNG: in forked worker processes beside the numerics where that pays.

A section's figures are zero-argument callables (closures over its results). A process forked after
they exist inherits them, so nothing is pickled: a worker takes the next job from a counter in shared
memory (from the front of the queue: it knows only the jobs queued before it was forked), draws it and
writes ``N.png`` into a private folder; the report moves the files into its staged
folder afterwards (:func:`railvib.report.build.write_report`), so the report is still written whole or
not at all.

Policy (:class:`FigureDrawer`): ``start()`` forks one worker while the parent goes on with the numerics
(the report calls it before its optional sections: ride, design advisor, 3D section); ``finish()`` lets
the parent draw the jobs left from the back of the queue (those queued after the worker was forked,
which only it can draw, first), beside a worker, forking one more only where at least
:data:`MIN_POOL_JOBS` jobs are left and none is running. Drawn in the parent alone, without forking: fewer
than :data:`MIN_POOL_JOBS` figures, one core, no ``fork`` start method, other threads running in the
process (a fork copies their locks; the explorer exports reports from a worker thread), or in a daemonic
process (a pool's worker).

A failure in a worker is an :class:`~railvib.errors.AnalysisError` naming the figure, the exception and
where it was raised (or the worker's exit code where it died); the report then writes nothing.

Work other than figures runs beside the caller too: :meth:`FigureDrawer.aside` (the data files) and
:meth:`FigureDrawer.compute`, which returns a value (pickled back): the report computes the design
advisor's section that way from its start, while the parent computes the other sections.
"""

from __future__ import annotations

import os
import shutil
import signal
import sys
import tempfile
import traceback
from collections.abc import Callable
from pathlib import Path
from typing import Self

from railvib.errors import AnalysisError
from railvib.forking import can_fork as _forkable
from railvib.forking import cores
from railvib.forking import fork_context as _fork_context

MIN_POOL_JOBS = 3
"""A worker is forked only for at least this many figures: forking and importing matplotlib in the
worker (about 0.5 s) costs more than drawing one or two figures in the parent."""
DPI = 100
PNG_LEVEL = 3
"""zlib level of the PNGs: the same pixels as the default 6, in 6 % more bytes and a fifth of the
encoding time (about 50 ms a figure)."""


def draw(build: Callable[[], object], path: Path) -> None:
    """Draw one figure and write it as PNG to ``path`` whole (a partial file, then renamed)."""
    fig = build()
    part = path.with_suffix(".part")
    fig.savefig(part, dpi=DPI, format="png", pil_kwargs={"compress_level": PNG_LEVEL})
    os.replace(part, path)


class FigureDrawer:
    """Figures queued by name, drawn to PNG in a private folder (see the module notes).

    Parameters
    ----------
    enabled
        False: nothing is drawn (``--no-figures``); :meth:`add` ignores the figures.
    workers
        Most worker processes at once (default: the cores less one, the parent's, at least one).
    """

    def __init__(self, enabled: bool = True, workers: int | None = None) -> None:
        self.enabled = enabled
        self.jobs: list[tuple[str, Callable[[], object]]] = []
        self.max_workers = max(1, cores() - 1) if workers is None else workers
        self._procs: list = []  # every forked process: figure workers and work aside
        self._workers: list = []
        self._folder: Path | None = None
        self._counter = None  # the front of the queue: the next job to claim (shared with the workers)
        self._back = None  # the back: jobs from here on are the parent's (under the counter's lock)
        self._ctx = None
        self._parallel = enabled and cores() > 1 and self.max_workers > 0

    # -- queueing ----------------------------------------------------------------------------------
    def add(self, figures: dict[str, Callable[[], object]]) -> None:
        """Queue ``figures`` (name → callable returning a Figure)."""
        if self.enabled:
            self.jobs.extend(figures.items())

    def path(self, index: int) -> Path:
        return self._workdir() / f"{index}.png"

    def scratch(self, name: str) -> Path:
        """A path in the drawer's private folder (removed by :meth:`close`)."""
        return self._workdir() / name

    def _workdir(self) -> Path:
        if self._folder is None:
            self._folder = Path(tempfile.mkdtemp(prefix="railvib-figures-"))
        return self._folder

    def preload(self) -> None:
        """Import matplotlib and load its font here, before a worker is forked (where figures are drawn
        in workers at all): every process forked after it, and this one, then draws without importing it
        again (about 0.5 s each)."""
        if not self._can_fork():
            return
        import io

        from railvib.plotting.modes import figure

        fig = figure(figsize=(1, 1))
        fig.add_subplot().set_title("preload")
        fig.savefig(io.BytesIO(), dpi=10, format="png")

    # -- workers -----------------------------------------------------------------------------------
    def _can_fork(self) -> bool:
        return self._parallel and _forkable()

    def _claim(self, limit: int) -> int | None:
        """The next job from the front, below ``limit`` and the back, nobody has taken (it is now taken),
        or None."""
        with self._counter.get_lock():
            i = self._counter.value
            if i >= limit or i >= self._back.value:
                return None
            self._counter.value = i + 1
        return i

    def _claim_back(self) -> int | None:
        """The last job nobody has taken (it is now the parent's), or None."""
        with self._counter.get_lock():
            j = min(self._back.value, len(self.jobs)) - 1
            if j < self._counter.value:
                return None
            self._back.value = j
        return j

    def _live(self) -> int:
        return sum(p.is_alive() for p in self._procs if p in self._workers)

    def _unclaimed(self) -> int:
        if self._counter is None:
            return len(self.jobs)
        return min(self._back.value, len(self.jobs)) - self._counter.value

    def start(self) -> None:
        """Fork a worker for the figures queued so far (where it pays), so they are drawn while the
        caller computes on."""
        if not self._can_fork() or self._unclaimed() < MIN_POOL_JOBS or self._live() >= self.max_workers:
            return
        if self._counter is None:
            self._ctx = _fork_context()
            self._counter = self._ctx.Value("i", 0)
            self._back = self._ctx.RawValue("i", 2**31 - 1)
        self._workdir()
        known = len(self.jobs)
        sys.stdout.flush()
        sys.stderr.flush()
        proc = self._ctx.Process(target=self._work, args=(known,), daemon=True)
        proc.start()
        self._procs.append(proc)
        self._workers.append(proc)

    def _work(self, known: int) -> None:  # in the worker
        signal.signal(signal.SIGINT, signal.SIG_DFL)  # Ctrl-C reaches the process group: end without a word
        signal.signal(signal.SIGTERM, signal.SIG_DFL)
        while (i := self._claim(known)) is not None:
            self._draw_or_record(i)

    def _draw_or_record(self, i: int) -> None:
        build = self.jobs[i][1]
        try:
            draw(build, self.path(i))
        except Exception as exc:  # noqa: BLE001 - reported to the parent as one line
            frame = traceback.extract_tb(exc.__traceback__)[-1]
            text = f"{type(exc).__name__}: {exc} (at {Path(frame.filename).name}:{frame.lineno})"
            self.path(i).with_suffix(".error").write_text(text, encoding="utf-8")

    # -- results -----------------------------------------------------------------------------------
    def finish(self, progress=None) -> list[Path]:
        """Draw every job left (the parent beside the workers), wait for the workers and return the PNG
        paths in job order; raises :class:`AnalysisError` for a figure that failed."""
        if not self.jobs:
            return []
        self.start()
        if self._counter is None:  # in the parent alone
            for i, (name, build) in enumerate(self.jobs):
                try:
                    draw(build, self.path(i))
                except Exception as exc:
                    raise AnalysisError(f"figure {name!r}: {type(exc).__name__}: {exc}") from exc
                if progress is not None:
                    progress.update()
        else:
            # from the back: the jobs queued after a worker was forked first (no worker can draw them),
            # so the parent and the workers end together
            while (i := self._claim_back()) is not None:
                self._draw_or_record(i)
                if progress is not None:
                    progress.update()
            for p in self._workers:
                p.join()
            if progress is not None:
                progress.update(len(self.jobs) - progress.done)  # the workers' figures
        return [self._result(i, name) for i, (name, _) in enumerate(self.jobs)]

    def _result(self, i: int, name: str) -> Path:
        png, err = self.path(i), self.path(i).with_suffix(".error")
        if err.exists():
            raise AnalysisError(f"figure {name!r}: {err.read_text(encoding='utf-8')}")
        if not png.exists():
            codes = ", ".join(str(p.exitcode) for p in self._workers if p.exitcode)
            raise AnalysisError(f"figure {name!r}: not drawn; a figure worker ended with exit code {codes or '?'}")
        return png

    def _fork(self, body: Callable[[], None]):
        """Start ``body()`` in a forked process with the default Ctrl-C and SIGTERM handlers (it ends with
        the caller); the process is joined by :meth:`close`."""
        def run():
            signal.signal(signal.SIGINT, signal.SIG_DFL)
            signal.signal(signal.SIGTERM, signal.SIG_DFL)
            body()

        sys.stdout.flush()
        sys.stderr.flush()
        proc = _fork_context().Process(target=run, daemon=True)
        proc.start()
        self._procs.append(proc)
        return proc

    def aside(self, work: Callable[[], object], what: str):
        """Run ``work()`` in a forked process beside the caller (where forking is possible and the drawer
        draws in workers at all; else now, in this process). Returns a callable that waits for it and
        raises :class:`AnalysisError` naming ``what`` if it failed."""
        if not self._can_fork():
            work()
            return lambda: None
        err = self._workdir() / f"aside-{len(self._procs)}.error"

        def run():
            try:
                work()
            except BaseException as exc:  # noqa: BLE001 - reported to the parent as one line
                err.write_text(f"{type(exc).__name__}: {exc}", encoding="utf-8")
                os._exit(1)

        proc = self._fork(run)

        def wait() -> None:
            proc.join()
            if err.exists():
                raise AnalysisError(f"{what}: {err.read_text(encoding='utf-8')}")
            if proc.exitcode:
                raise AnalysisError(f"{what}: the process writing it ended with exit code {proc.exitcode}")

        return wait

    def compute(self, work: Callable[[], object], what: str) -> Callable[[], object]:
        """Run ``work()`` in a forked process beside the caller, figures or not (where a process can be
        forked: more than one core, no other thread, the ``fork`` start method; else now, in this
        process). Returns a callable that waits for it and returns its value (pickled back through the
        private folder), or raises the exception it raised (:class:`AnalysisError` naming ``what`` if the
        process died)."""
        if not (cores() > 1 and _forkable()):
            try:
                value = work()
            except Exception as exc:  # noqa: BLE001 - raised when the value is asked for, as when forked
                failure = exc
            else:
                return lambda: value

            def fail():
                raise failure

            return fail
        import pickle

        out = self._workdir() / f"compute-{len(self._procs)}.pickle"

        def run():
            try:
                data = pickle.dumps((True, work()), protocol=pickle.HIGHEST_PROTOCOL)
            except Exception as exc:  # noqa: BLE001 - raised again in the parent
                try:
                    data = pickle.dumps((False, exc))
                except Exception:  # noqa: BLE001 - an exception that does not pickle: its text
                    data = pickle.dumps((False, AnalysisError(f"{what}: {type(exc).__name__}: {exc}")))
            part = out.with_suffix(".part")
            part.write_bytes(data)
            os.replace(part, out)

        proc = self._fork(run)

        def wait():
            proc.join()
            if not out.exists():
                raise AnalysisError(f"{what}: the process computing it ended with exit code {proc.exitcode}")
            ok, value = pickle.loads(out.read_bytes())
            if not ok:
                raise value
            return value

        return wait

    def close(self) -> None:
        """End any worker still running and remove the private folder."""
        for p in self._procs:
            if p.is_alive():
                p.terminate()
            p.join()
        self._procs, self._workers = [], []
        if self._folder is not None:
            shutil.rmtree(self._folder, ignore_errors=True)
            self._folder = None

    def __enter__(self) -> Self:
        return self

    def __exit__(self, *exc) -> None:
        self.close()
