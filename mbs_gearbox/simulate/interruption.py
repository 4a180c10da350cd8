"""SIGINT and SIGTERM as a clean stop: raised as :class:`Interrupted` where nothing is half written, and as a
request to stop after the current time step while a run records.

:func:`interrupt_on_signals` (the command line, around a whole command) turns both signals into
:class:`Interrupted`, a ``KeyboardInterrupt``, so a housing reduction or a model build stops at the next
Python instruction with one clear line instead of a traceback (the reduced-body cache writes atomically, so
nothing half built stays). While a run records, raising in the middle of writing a message could leave the
MCAP writer half way; :func:`stop_after_step` then only sets :attr:`StopRequest.signal`, which the
integrator's step hook reads (one attribute read per step), stops Exudyn after the step, and the run closes
its recording with the status ``interrupted at t = ...``. A second signal raises at once.

Signal handlers can only be installed from the main thread; elsewhere (a Dask worker thread) both context
managers do nothing and the process's own handling applies.
"""

from __future__ import annotations

import signal
import sys
import threading
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Iterator

SIGNALS = (signal.SIGINT, signal.SIGTERM)


class Interrupted(KeyboardInterrupt):
    """The process received SIGINT or SIGTERM (``signum``); what was running stopped cleanly."""

    def __init__(self, signum: int, message: str = ""):
        self.signum = int(signum)
        super().__init__(message or f"interrupted by {signal.Signals(self.signum).name}")

    @property
    def exit_code(self) -> int:
        """Shell convention: 128 + the signal number (130 for SIGINT, 143 for SIGTERM)."""
        return 128 + self.signum


@dataclass
class StopRequest:
    """Set by the handler of :func:`stop_after_step`: the signal that asked to stop, or None."""

    signal: int | None = None


def _main_thread() -> bool:
    return threading.current_thread() is threading.main_thread()


def _raise(signum: int, frame: object) -> None:
    raise Interrupted(signum)


@contextmanager
def interrupt_on_signals() -> Iterator[None]:
    """Inside: SIGINT and SIGTERM raise :class:`Interrupted` (the previous handlers come back on exit).

    Examples
    --------
    >>> import os, signal
    >>> try:
    ...     with interrupt_on_signals():
    ...         os.kill(os.getpid(), signal.SIGTERM)
    ... except Interrupted as exc:
    ...     print(exc, exc.exit_code)
    interrupted by SIGTERM 143
    """
    if not _main_thread():
        yield
        return
    old = {s: signal.signal(s, _raise) for s in SIGNALS}
    try:
        yield
    finally:
        for s, h in old.items():
            signal.signal(s, h)


@contextmanager
def stop_after_step(request: StopRequest) -> Iterator[StopRequest]:
    """Inside: the first SIGINT or SIGTERM sets ``request.signal`` (the run stops after the current step and
    closes its recording), a second one raises :class:`Interrupted` at once.

    Examples
    --------
    >>> import os, signal
    >>> with stop_after_step(StopRequest()) as request:
    ...     os.kill(os.getpid(), signal.SIGINT)   # the handler says on stderr that the run will stop
    >>> request.signal == signal.SIGINT
    True
    """
    if not _main_thread():
        yield request
        return

    def handler(signum: int, frame: object) -> None:
        if request.signal is not None:
            raise Interrupted(signum)
        request.signal = signum
        print(
            "stopping after the current time step (the recording is closed; a second Ctrl+C stops at once)",
            file=sys.stderr,
        )

    old = {s: signal.signal(s, handler) for s in SIGNALS}
    try:
        yield request
    finally:
        for s, h in old.items():
            signal.signal(s, h)
