"""``skillspec`` command line.

One typer app; every module ``skillspec/cli/cmd_*.py`` is discovered at start-up and must define
``register(app: typer.Typer) -> None`` that adds its commands. Adding a command group (run, plot,
compare, convert, tune, ...) is therefore a new file, with no edit to this one or another command's.
Command modules should import heavy dependencies (mujoco, matplotlib) inside the command functions, so
``skillspec validate`` stays fast.

Plugins: the app's callback loads the built-ins and every installed plugin (entry-point group
``skillspec.plugins``) before any command runs, so all commands see the same leaf types, costs, goals,
geometry, optimisers and backends; a plugin that fails to load is reported by name (exit 1).

Errors: :class:`~skillspec.io.errors.SpecErrors` escaping a command are printed as located errors with
exit code 1; every other :class:`~skillspec.errors.SkillspecError` (an error meant for the user, e.g.
:class:`~skillspec.install.InstallMismatch`, kernels built against another MuJoCo) as one line, its
message, exit 1; any other exception prints a one-line "internal error" with exit 1 (set SKILLSPEC_DEBUG=1
for the traceback). Usage errors exit 2 (click's convention). Ctrl-C exits 130 and SIGTERM, which is
handled the same way (cli/signals.py), 143. Every command's codes: docs/reliability.md.
"""

from __future__ import annotations

import importlib
import os
import pkgutil
import sys
import traceback
from typing import Annotated

import typer

from skillspec import interrupts
from skillspec.cli import signals
from skillspec.cli.output import console, err_console, print_errors
from skillspec.errors import SkillspecError
from skillspec.io.errors import SpecErrors
from skillspec.io.files import DISK_FULL
from skillspec.plugins.loader import load_plugins

app = typer.Typer(
    name="skillspec",
    help="Robot skills as validated YAML/XML specs, compiled to 1 kHz behavior trees or FSMs.",
    no_args_is_help=True,
    add_completion=True,  # --install-completion / --show-completion (bash, zsh, fish, PowerShell)
    pretty_exceptions_enable=False,
    rich_markup_mode=None,
    context_settings={"help_option_names": ["-h", "--help"]},
)

_registered = False


def version() -> str:
    """The installed skillspec version (the source tree's pyproject version when not installed)."""
    from importlib.metadata import PackageNotFoundError
    from importlib.metadata import version as dist_version

    try:
        return dist_version("skillspec")
    except PackageNotFoundError:  # a source checkout on PYTHONPATH
        import tomllib
        from pathlib import Path

        pyproject = Path(__file__).resolve().parents[2] / "pyproject.toml"
        return tomllib.loads(pyproject.read_text(encoding="utf-8"))["project"]["version"]


def _print_version(value: bool) -> None:
    if value:
        console.print(f"skillspec {version()}", markup=False)
        raise typer.Exit(0)


@app.callback()
def _root(
    show_version: Annotated[bool, typer.Option(
        "--version", "-V", callback=_print_version, is_eager=True, help="Print the version and exit.")] = False,
    allow_outside: Annotated[bool, typer.Option(
        "--allow-outside", help="Let extends: and XML <include> name files outside the skill root "
        "(the nearest directory above the skill with .git or pyproject.toml) or by absolute path.")] = False,
) -> None:
    """Robot skills as validated YAML/XML specs, compiled to 1 kHz behavior trees or FSMs."""
    if allow_outside:  # an environment variable, so batch/tune worker processes follow the same policy
        from skillspec.io.containment import ENV_ALLOW_OUTSIDE

        os.environ[ENV_ALLOW_OUTSIDE] = "1"
    # before every command (also when the app is invoked directly, e.g. by click's test runner)
    load_plugins()


def _polish_help() -> None:
    """Full one-line summaries and human metavariables for every registered command (see cli/help.py)."""
    from typer.core import TyperCommand

    from skillspec.cli.help import HumanCommand, summary

    for info in app.registered_commands:
        if info.short_help is None:
            info.short_help = summary(info.help or (info.callback.__doc__ if info.callback else None))
        if info.cls is None or info.cls is TyperCommand:  # typer fills in its default class
            info.cls = HumanCommand


def _register_commands() -> None:
    global _registered
    if _registered:
        return
    _registered = True
    for info in sorted(pkgutil.iter_modules(__path__), key=lambda m: m.name):
        if not info.name.startswith("cmd_"):
            continue
        try:
            module = importlib.import_module(f"{__name__}.{info.name}")
            module.register(app)
        except Exception as exc:  # a broken command module must not take the others down
            reason = environment_problem(exc) or str(exc)
            err_console.print(f"warning: command module {info.name} not loaded: {reason}", markup=False)
            if os.environ.get("SKILLSPEC_DEBUG"):
                traceback.print_exc()
    _polish_help()


def environment_problem(exc: BaseException) -> str | None:
    """A message for failures caused by the environment rather than by skillspec, else None.

    A file the user named that cannot be read or written (missing directory, permissions, a directory
    where a file is expected) is an ``OSError`` carrying that file name. MuJoCo loads the OpenGL backend
    named by ``MUJOCO_GL`` when it is imported, so a value naming a missing library breaks every command
    that simulates, not only rendering. The 1 kHz loop's C kernels are built by the install: a source
    tree that was never installed (or whose kernels were deleted) lacks them.
    """
    if isinstance(exc, OSError) and exc.errno in DISK_FULL:
        where = f"{exc.filename}: " if exc.filename is not None else ""
        return (f"{where}{exc.strerror or exc} (the disk or quota is full); free some space and run the same "
                "command again (finished episodes are kept)")
    if isinstance(exc, OSError) and exc.filename is not None:
        return f"{exc.filename}: {exc.strerror or exc}"
    if isinstance(exc, ImportError) and (exc.name or "").rsplit(".", 1)[-1].startswith("_") and \
            (exc.name or "").startswith("skillspec."):
        return (f"the C kernel {exc.name} is not built (a source checkout without installing?); "
                "run `make install` or `pip install -e .`, which compile it (needs a C compiler)")
    tb = exc.__traceback__
    while tb is not None:
        module = tb.tb_frame.f_globals.get("__name__", "")
        if module.startswith(("mujoco.rendering", "mujoco.egl", "mujoco.osmesa", "mujoco.glfw", "OpenGL")):
            gl = os.environ.get("MUJOCO_GL", "(unset)")
            return (f"MuJoCo could not load the OpenGL backend MUJOCO_GL={gl} ({type(exc).__name__}: {exc}); "
                    "unset MUJOCO_GL, or install the backend (Debian: libegl1 for egl, libosmesa6 for osmesa)")
        tb = tb.tb_next
    return None


def _user_message(exc: SkillspecError) -> str:
    """The one line printed for a user error: an ``OSError`` one (``NotARegularFile``, ``InUse``,
    ``ContentChanged``) as ``FILE: what is wrong``, any other as its message."""
    if isinstance(exc, OSError) and exc.filename is not None:
        return f"{exc.filename}: {exc.strerror or exc}"
    return str(exc)


def main(argv: list[str] | None = None) -> int:
    """Console-script entry point; returns (and exits with) the process exit code."""
    _register_commands()
    interrupts.forget_received()
    if argv is None:  # the console script, not a test calling main() in its own process
        signals.install()
    try:
        app(args=argv, prog_name="skillspec")
    except SystemExit as exc:
        code = exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 1)
        interrupt = signals.converted_interrupt(exc)
        if interrupt is not None:  # typer turned Ctrl-C / SIGTERM into a silent exit 130
            err_console.print("interrupted", markup=False)
            code = signals.interrupt_status(interrupt)
        if argv is not None:
            return code
        sys.exit(code)
    except SpecErrors as exc:
        print_errors(exc.errors)
        code = 1
    except SkillspecError as exc:  # every error meant for the user (skillspec/errors.py): one line, exit 1
        err_console.print(f"skillspec: {_user_message(exc)}", markup=False)
        code = 1
    except KeyboardInterrupt as exc:  # Ctrl-C, or SIGTERM (interrupts.Terminated)
        err_console.print("interrupted", markup=False)
        code = signals.interrupt_status(exc)
    except Exception as exc:
        if os.environ.get("SKILLSPEC_DEBUG"):
            traceback.print_exc()
        interrupt = interrupts.interrupt_behind(exc)
        problem = environment_problem(exc)
        if interrupt is not None:  # a signal that a library wrapped in an error of its own (interrupts.py)
            err_console.print("interrupted", markup=False)
            code = signals.interrupt_status(interrupt)
        elif problem is not None:
            err_console.print(f"skillspec: {problem}", markup=False)
            code = 1
        else:
            err_console.print(f"skillspec: internal error: {type(exc).__name__}: {exc}", markup=False)
            err_console.print("please report this at the project's issue tracker "
                              "(run with SKILLSPEC_DEBUG=1 for the traceback)", markup=False)
            code = 1
    if argv is None:
        sys.exit(code)
    return code


_register_commands()

__all__ = ["app", "console", "main"]
