"""Interrupts as exceptions, and a block in which they wait: :class:`Terminated` (SIGTERM as a
``KeyboardInterrupt``, raised by the handler ``skillspec.cli.signals.install`` sets), :class:`Deferred`,
and the process's record of the signals it received (:func:`interrupt_behind`).

Here, below every package, because both the CLI (``skillspec run``'s episode gate) and the worker pool
(``experiments/executors.py``: forking a worker) need to hold a signal back until a safe point.
"""

from __future__ import annotations

import os
import signal
import sys
import threading
from types import FrameType
from typing import Any


class Terminated(KeyboardInterrupt):
    """Raised in the main thread when the process receives SIGTERM."""

    reason = "SIGTERM"
    """what a result's message names (a plain KeyboardInterrupt is Ctrl-C)"""


SIGINT_STATUS = 128 + signal.SIGINT  # 130
SIGTERM_STATUS = 128 + signal.SIGTERM  # 143


def interrupt_status(exc: BaseException) -> int:
    """Exit status of an interrupted command: 143 for SIGTERM, 130 for Ctrl-C (SIGINT)."""
    return SIGTERM_STATUS if isinstance(exc, Terminated) else SIGINT_STATUS


_RECEIVED: list[KeyboardInterrupt] = []
"""every interrupt the handlers below (and ``cli.signals``') were called for, oldest first"""


def received(signum: int) -> KeyboardInterrupt:
    """The interrupt for ``signum`` (SIGTERM: :class:`Terminated`, SIGINT: ``KeyboardInterrupt``), recorded
    as received by this process; a signal handler calls this and raises (or keeps) what it returns."""
    exc = Terminated() if signum == signal.SIGTERM else KeyboardInterrupt()
    _RECEIVED.append(exc)
    return exc


def forget_received() -> None:
    """Clear the record (``cli.main`` does, so one in-process command does not inherit an earlier one's)."""
    _RECEIVED.clear()


def interrupt_behind(exc: BaseException) -> KeyboardInterrupt | None:
    """The interrupt that ``exc`` stands for, or None if it is an ordinary error.

    ``exc`` itself when it is a ``KeyboardInterrupt``; otherwise the last SIGINT/SIGTERM this process
    received (recorded by the handlers of ``cli.signals.install`` and :class:`Deferred`), if any. The
    handler raises the interrupt wherever the main thread happens to be, and a library may turn it into an
    error of its own: pydantic-core reports an interrupt raised inside a model serializer as
    ``PydanticSerializationError: Error calling function ...: Terminated`` (seen in CI as "internal
    error", exit 1 instead of 143). So an error after a signal is reported as the interruption. The record,
    not the ``__cause__`` chain, decides: a ``KeyboardInterrupt`` that code raised itself (a plugin at
    import, reported as a ``PluginError`` from it) is no signal.
    """
    if isinstance(exc, KeyboardInterrupt):
        return exc
    return _RECEIVED[-1] if _RECEIVED else None


REDELIVERY_DELAY_S = 0.01
"""s after an interrupt was swallowed until it is sent again: long enough for the main thread to have left
the hook that swallowed it (microseconds), short against a user's patience"""


def redeliver_swallowed(unraisable: Any) -> None:
    """``sys.unraisablehook``: an interrupt raised where Python can only print "Exception ignored ...
    Traceback" and drop it (a ``__del__``, an at-fork hook, a weakref or gc callback) is sent again, from
    a timer thread, so the main thread receives it in ordinary code; any other unraisable error goes to
    the hook that was there before. Sending it from within the hook would raise inside the hook, where it
    is dropped again (measured). Installed by ``cli.signals.install`` with the signal handlers."""
    exc = unraisable.exc_value
    if any(exc is got for got in _RECEIVED):  # a signal's, not a KeyboardInterrupt some code raised itself
        signum = signal.SIGTERM if isinstance(exc, Terminated) else signal.SIGINT
        timer = threading.Timer(REDELIVERY_DELAY_S, os.kill, (os.getpid(), signum))
        timer.daemon = True
        timer.start()
        return
    _HOOK_BEFORE[0](unraisable)


_HOOK_BEFORE: list[Any] = [sys.__unraisablehook__]


def install_redelivery() -> None:
    """Make :func:`redeliver_swallowed` the process's ``sys.unraisablehook`` (once; the previous hook is kept
    for every other error)."""
    if sys.unraisablehook is not redeliver_swallowed:
        _HOOK_BEFORE[0] = sys.unraisablehook
        sys.unraisablehook = redeliver_swallowed


class Deferred:
    """Within the block, SIGINT and SIGTERM are *recorded* instead of raised; ``pending[0]`` holds the
    interrupt (``KeyboardInterrupt`` or :class:`Terminated`) once one arrived.

    For ``skillspec run``: the episode loop checks ``pending`` between ticks
    (``run_episode(stop=...)``), so a signal at any moment (while the episode is set up, mid-tick, or
    while result.json and trace.npz are written) ends the episode cleanly and both files are written;
    the block then re-raises the interrupt on exit, so the exit status is still 130 / 143. A second
    signal while one is pending raises at once (a hung set-up can still be stopped). Main thread only;
    elsewhere the block changes nothing.
    """

    def __init__(self) -> None:
        self.pending: list[KeyboardInterrupt | None] = [None]
        self._previous: dict[int, object] = {}

    def _record(self, signum: int, frame: FrameType | None) -> None:
        exc = received(signum)
        if self.pending[0] is not None:
            raise exc
        self.pending[0] = exc

    def __enter__(self) -> Deferred:
        if threading.current_thread() is threading.main_thread():
            for signum in (signal.SIGINT, signal.SIGTERM):
                previous = signal.getsignal(signum)
                if signum == signal.SIGINT and previous == signal.SIG_IGN:
                    continue  # a background job keeps ignoring Ctrl-C, as without the block
                self._previous[signum] = previous
                signal.signal(signum, self._record)
        return self

    def __exit__(self, exc_type: object, exc: object, tb: object) -> None:
        for signum, previous in self._previous.items():
            signal.signal(signum, previous)  # type: ignore[arg-type]
        self._previous = {}
        if exc_type is None and self.pending[0] is not None:
            raise self.pending[0]
