"""Stopping a run from outside: Ctrl-C, SIGTERM or a wall-clock bound, turned into one exception.

The runner's loop is not written to be cancelled; raising ``Stopped`` from a signal handler
unwinds it wherever it is, and whoever holds the run's record so far writes its report.
``Stopped`` derives from BaseException so that no ``except Exception`` on the way swallows it.
"""

from __future__ import annotations

import signal
import threading
from collections.abc import Iterator
from contextlib import contextmanager

EXIT_STATUS = {signal.SIGINT: 130, signal.SIGTERM: 143}  # 128 + the signal's number, as shells report it
_worker = False  # this process runs trials for a parent, which acts on the interrupts (as_worker)


class Stopped(BaseException):
    """The run was stopped by a signal or by its wall-clock bound (``signum`` SIGALRM)."""

    def __init__(self, signum: int, reason: str) -> None:
        super().__init__(reason)
        self.signum, self.reason = signum, reason

    @property
    def exit_status(self) -> int:
        return EXIT_STATUS.get(self.signum, 1)  # out of time is a failed run


@contextmanager
def stoppable(max_wall: float | None = None) -> Iterator[None]:
    """Within the block, SIGINT and SIGTERM and, after ``max_wall`` seconds, SIGALRM raise ``Stopped``.

    A trial worker (:func:`as_worker`) keeps both interrupts as they are and is bounded only in
    time: its parent acts on them.  A run whose shell started it with SIGINT ignored (a
    background job) keeps it ignored, and still reports on SIGTERM.  Signals reach the main
    thread only; elsewhere (a Ray task on a thread) the block runs unguarded.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def stop(signum: int, _frame) -> None:
        reason = f"--max-wall {max_wall:g} s reached" if signum == signal.SIGALRM else signal.Signals(signum).name
        raise Stopped(signum, reason)

    ignored = signal.getsignal(signal.SIGINT) == signal.SIG_IGN  # a background job's Ctrl-C: kept ignored
    interrupts = (signal.SIGTERM,) if ignored else (signal.SIGINT, signal.SIGTERM)
    handled = (signal.SIGALRM,) if _worker else (*interrupts, signal.SIGALRM)
    before = {s: signal.signal(s, stop) for s in handled}
    if max_wall:
        signal.setitimer(signal.ITIMER_REAL, max_wall)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0.0)
        for s, handler in before.items():
            signal.signal(s, handler)


def as_worker() -> None:
    """Mark this process a trial worker: from now on :func:`stoppable` only bounds its time."""
    global _worker
    _worker = True


def ignore_interrupts() -> None:
    """For worker processes: Ctrl-C reaches the whole process group, and only the parent should act on it;
    SIGTERM (the parent ending a worker) ends it quietly, whatever handler the fork copied."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
