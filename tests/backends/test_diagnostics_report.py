"""The wall report (``python -m skillspec.backends.diagnostics TASK``) measures the contact simulation: it
runs under the task's realism with the reflex off, so a measurement that presses hard is not cut short."""

from __future__ import annotations

from pathlib import Path

import pytest

from skillspec.backends.diagnostics import report

pytestmark = pytest.mark.sim
ROOT = Path(__file__).resolve().parents[2]


def test_object_c_report_runs_to_the_end(capsys: pytest.CaptureFixture[str]) -> None:
    # object C's slide to the bottom reads 103 N of estimated force, above the franka reflex's 100 N: with
    # the reflex on, the report stopped there with a cartesian_reflex
    report([str(ROOT / "skills" / "tasks" / "object_c.yaml")])
    out = capsys.readouterr().out
    assert "reflex off" in out.splitlines()[0]
    assert "object_c: clearance/2 12.50 um" in out and "slide to bottom at 4.931 N" in out
    assert [line.split(":")[0].strip() for line in out.splitlines() if line.startswith("  seed")] == \
        ["seed 0", "seed 1", "seed 2"]
