"""Fixtures shared across test folders."""

from __future__ import annotations

from pathlib import Path

import pytest

OBJECT_A = Path(__file__).resolve().parents[1] / "skills" / "tasks" / "object_a.yaml"


@pytest.fixture(scope="module")
def backend():  # -> MujocoFrankaBackend (imported here, so tests without MuJoCo do not load it)
    """A MuJoCo Franka backend reset on task object_a, seed 0; one per test module."""
    from skillspec.backends.mujoco_franka import MujocoFrankaBackend
    from skillspec.spec.task import load_task

    be = MujocoFrankaBackend()
    be.reset(load_task(OBJECT_A), 0)
    return be
