"""The body of every ``python -m skillspec.<module>`` entry point outside the CLI (the diagnostics, the
franky-sim launcher, the estimator benchmark), with the CLI's contract for bad input.

The ``skillspec`` command maps each error meant for the user to one line and exit 1 (cli/__init__.py). An
entry point that calls its ``main`` directly printed a traceback instead, e.g. for a task file that does not
exist. :func:`run_module_main` gives every such entry point the same contract: the installed plugins are
loaded first (a task may use a plugin's peg kind), every :class:`~skillspec.errors.SkillspecError` is
one line ``PROG: message`` and exit 1, Ctrl-C exits 130 (SIGTERM as ``Terminated``: 143), and argparse's usage errors keep their exit 2.
"""

from __future__ import annotations

import sys
from collections.abc import Callable, Sequence
from typing import NoReturn

from skillspec.errors import SkillspecError
from skillspec.interrupts import interrupt_status
from skillspec.plugins.loader import load_plugins


def module_status(main: Callable[[list[str]], int | None], argv: Sequence[str], prog: str) -> int:
    """Run ``main(argv)`` after loading the plugins; its exit status (``None`` counts as 0).

    Returns 1, after printing ``PROG: message`` on stderr, for an error meant for the user, and 130 on
    Ctrl-C (143 for a SIGTERM raised as :class:`~skillspec.interrupts.Terminated`). Any other exception
    propagates: it is a bug, and its traceback is what a developer needs.
    """
    try:
        load_plugins()
        return main(list(argv)) or 0
    except SkillspecError as exc:
        print(f"{prog}: {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt as exc:
        print(f"{prog}: interrupted", file=sys.stderr)
        return interrupt_status(exc)


def run_module_main(main: Callable[[list[str]], int | None], prog: str) -> NoReturn:
    """``sys.exit`` with :func:`module_status` of ``main`` on the command line's arguments."""
    sys.exit(module_status(main, sys.argv[1:], prog))
