"""``python -m skillspec.<module>`` entry points keep the CLI's contract for bad input: one line naming the
file, exit 1, never a traceback (plugins/module_main.py)."""

from __future__ import annotations

import importlib.util
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

from skillspec.errors import SkillspecError
from skillspec.interrupts import Terminated
from skillspec.io.errors import SpecError, SpecErrors
from skillspec.plugins.module_main import module_status

ROOT = Path(__file__).resolve().parents[2]
MISSING = "no_such_task.yaml"

#: every module of the package with a ``__main__`` block -> the arguments that hand it a missing task file
#: (None: it reads no file; its bad input is argparse's, exit 2)
ENTRY_POINTS: dict[str, list[str] | None] = {
    "skillspec.backends.diagnostics": [MISSING],
    "skillspec.backends.franka.sim_server": ["--task", MISSING],
    "skillspec.episode.estimator_noise": [MISSING],
    "skillspec.estimation._bench": None,
}


def _run(module: str, *args: str) -> subprocess.CompletedProcess[str]:
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    return subprocess.run([sys.executable, "-m", module, *args], capture_output=True, text=True, timeout=120,
                          cwd=ROOT, env=env)


def test_every_module_entry_point_is_listed() -> None:
    found = {
        ".".join(path.relative_to(ROOT).with_suffix("").parts)
        for path in (ROOT / "skillspec").rglob("*.py")
        if re.search(r'^if __name__ == "__main__":', path.read_text(encoding="utf-8"), re.MULTILINE)
    }
    assert found == set(ENTRY_POINTS), "a new `python -m` entry point: add it here and run it via run_module_main"


@pytest.mark.parametrize("module, args", [
    ("skillspec.backends.diagnostics", [MISSING]),
    ("skillspec.backends.diagnostics", ["sweep", MISSING]),
    ("skillspec.backends.diagnostics", ["grasp", MISSING]),
    ("skillspec.backends.franka.sim_server", ["--task", MISSING]),
    ("skillspec.episode.estimator_noise", [MISSING]),
])
def test_a_missing_task_file_is_one_located_line(module: str, args: list[str]) -> None:
    if module.endswith("sim_server") and importlib.util.find_spec("franky_sim") is None:
        pytest.skip("franky-sim is not installed (pip install 'skillspec[franka]')")
    done = _run(module, *args)
    assert done.returncode == 1, done.stderr
    assert "Traceback" not in done.stderr
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and f"{MISSING}:0:0: cannot read file" in lines[0], done.stderr


@pytest.mark.parametrize("module", sorted(ENTRY_POINTS))
def test_help_and_a_bad_option(module: str) -> None:
    if module.endswith("sim_server") and importlib.util.find_spec("franky_sim") is None:
        pytest.skip("franky-sim is not installed")
    assert _run(module, "--help").returncode == 0
    bad = _run(module, "--no-such-option")
    assert bad.returncode == 2 and "Traceback" not in bad.stderr, bad.stderr


@pytest.mark.parametrize("option", [["--substeps", "0"], ["--substeps", "x"], ["--solref", "nan"],
                                    ["--solref", "-0.5"], ["--seeds", "0"]])
def test_sweep_numbers_are_checked_before_anything_runs(option: list[str]) -> None:
    done = _run("skillspec.backends.diagnostics", "sweep", "skills/tasks/object_a.yaml", *option)
    assert done.returncode == 2 and "Traceback" not in done.stderr, done.stderr
    assert f"argument {option[0]}" in done.stderr


def test_module_status_maps_user_errors_interrupts_and_success(capsys: pytest.CaptureFixture[str]) -> None:
    def located(argv: list[str]) -> int:
        raise SpecErrors([SpecError("task.yaml", 3, 5, "hole.depth", "must be > 0")])

    assert module_status(located, [], "prog") == 1
    assert capsys.readouterr().err == "prog: task.yaml:3:5: hole.depth: must be > 0\n"

    def user_error(argv: list[str]) -> int:
        raise SkillspecError("the kernels are not built")

    assert module_status(user_error, [], "prog") == 1
    assert capsys.readouterr().err == "prog: the kernels are not built\n"

    def interrupted(argv: list[str]) -> int:
        raise KeyboardInterrupt

    assert module_status(interrupted, [], "prog") == 130

    def terminated(argv: list[str]) -> int:
        raise Terminated

    assert module_status(terminated, [], "prog") == 143
    assert module_status(lambda argv: None, ["x"], "prog") == 0
    assert module_status(lambda argv: 3 if argv == ["x"] else 0, ["x"], "prog") == 3


def test_a_bug_keeps_its_traceback() -> None:
    def bug(argv: list[str]) -> int:
        raise ZeroDivisionError

    with pytest.raises(ZeroDivisionError):
        module_status(bug, [], "prog")
