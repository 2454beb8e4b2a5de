"""Console helpers shared by command modules (rich, but never interpreting user text as markup)."""

from __future__ import annotations

from collections.abc import Iterable

import typer
from rich.console import Console

from skillspec.io.errors import SpecError

console = Console(highlight=False, soft_wrap=True)
err_console = Console(stderr=True, highlight=False, soft_wrap=True)


def print_errors(errors: Iterable[SpecError]) -> None:
    """One ``file:line:col: path: message`` line per error, on stdout (like compilers and linters)."""
    for e in errors:
        console.print(str(e), markup=False, style="red")


class UsageError(typer.Exit):
    """Print ``message`` on stderr and exit 1 (bad input, not a bug)."""

    def __init__(self, message: str) -> None:
        err_console.print(f"skillspec: {message}", markup=False)
        super().__init__(1)
