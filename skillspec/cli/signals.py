"""SIGTERM behaves like Ctrl-C: the same clean stop (finished episodes kept), exit status 128 + signal.

Python turns SIGINT into ``KeyboardInterrupt`` but lets SIGTERM kill the process at once, skipping every
``finally`` and leaving results half-written and worker processes orphaned. :func:`install` makes
SIGTERM raise :class:`~skillspec.interrupts.Terminated`, a ``KeyboardInterrupt``, so every command's Ctrl-C path handles both;
:func:`~skillspec.interrupts.interrupt_status` gives the shell's convention: 130 after SIGINT, 143 after SIGTERM.
"""

from __future__ import annotations

import signal
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from types import FrameType

import typer

from skillspec.cli.output import console
from skillspec.interrupts import install_redelivery, interrupt_behind, interrupt_status, received

__all__ = ["install", "stops_cleanly", "interrupt_status", "converted_interrupt"]


def _raise_received(signum: int, frame: FrameType | None) -> None:
    raise received(signum)


def install() -> bool:
    """Make SIGTERM raise :class:`Terminated`, and SIGINT its ``KeyboardInterrupt`` as before, both recorded
    (:func:`skillspec.interrupts.interrupt_behind`), and one that Python would drop ("Exception ignored" in a
    ``__del__`` or an at-fork hook) sent again (:func:`skillspec.interrupts.redeliver_swallowed`). Main
    thread only; returns whether it was installed. A SIGINT that is ignored (a background job) stays ignored."""
    if threading.current_thread() is not threading.main_thread():
        return False
    install_redelivery()
    signal.signal(signal.SIGTERM, _raise_received)
    if signal.getsignal(signal.SIGINT) is signal.default_int_handler:
        signal.signal(signal.SIGINT, _raise_received)
    return True


@contextmanager
def stops_cleanly(message: str) -> Iterator[None]:
    """Within the block, Ctrl-C or SIGTERM prints ``message`` and exits 130 / 143 (``typer.Exit``), also when
    a library turned the interrupt into an error of its own (:func:`~skillspec.interrupts.interrupt_behind`)."""
    try:
        yield
    except typer.Exit:
        raise
    except (Exception, KeyboardInterrupt) as exc:
        interrupt = interrupt_behind(exc)
        if interrupt is None:
            raise
        console.print(message, markup=False)
        raise typer.Exit(interrupt_status(interrupt)) from None


def converted_interrupt(exc: SystemExit) -> KeyboardInterrupt | None:
    """The interrupt behind a ``SystemExit`` that typer made of it (``raise Exit(130) from interrupt``).

    Commands without their own Ctrl-C handling end this way; the CLI then prints "interrupted" and
    uses :func:`interrupt_status` (143 for SIGTERM instead of typer's 130). A command that handles the
    interrupt itself raises its own ``Exit`` ``from None`` and is left alone.
    """
    inner = exc.__context__
    cause = getattr(inner, "__cause__", None)
    return cause if isinstance(cause, KeyboardInterrupt) else None
