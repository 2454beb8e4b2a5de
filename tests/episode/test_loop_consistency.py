"""The optimised 1 kHz loop computes exactly what the plain expressions compute.

The contact episodes amplify last-bit differences (a 2e-16 relative change of the torques moves the
traces by more than 1e-9 relative within a few seconds), so the hot path's in-place rewrites must be
bit-identical to the readable formulas, and neither tracing nor the instrument hook may change an episode.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from skillspec.backends.base import RobotState
from skillspec.control.command import ImpedanceCommand
from skillspec.control.impedance import CartesianImpedanceController
from skillspec.episode.runner import SECTIONS, run_episode
from skillspec.estimation import ContactStateEstimator
from skillspec.primitives.context import SkillContext
from skillspec.primitives.wiggle import lissajous_wrench
from skillspec.spec.task import load_task

ROOT = Path(__file__).resolve().parents[2]
BT = ROOT / "skills" / "insertion_bt.yaml"
TASK_A = ROOT / "skills" / "tasks" / "object_a.yaml"


def _random_rotation(rng: np.random.Generator) -> np.ndarray:
    q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    return q * np.sign(np.linalg.det(q))


def test_trace_and_instrument_do_not_change_the_episode() -> None:
    calls: dict[str, int] = {}

    def counting(section, fn):  # the benchmark's hook, minus the clock
        def wrapped(*args):
            calls[section] = calls.get(section, 0) + 1
            return fn(*args)
        return wrapped

    # 2 s: approach, contact (~1.2 s) and the first wiggle, estimator running
    plain = run_episode(BT, TASK_A, seed=0, t_max=2.0)
    untraced = run_episode(BT, TASK_A, seed=0, t_max=2.0, record=False)
    hooked = run_episode(BT, TASK_A, seed=0, t_max=2.0, instrument=counting)
    for other in (untraced, hooked):
        assert other.summary() == plain.summary()
    assert plain.trace is not None and hooked.trace is not None
    for name, column in plain.trace.columns.items():
        np.testing.assert_array_equal(hooked.trace[name], column, err_msg=name)
    assert set(calls) == set(SECTIONS)
    assert plain.outcome == "timeout"  # 2 s is too short to insert: every tick also stepped
    assert calls["backend"] == calls["trace"] == plain.ticks


def test_context_observe_equals_the_plain_formulas() -> None:
    rng = np.random.default_rng(3)
    frame = np.eye(4)
    frame[:3, :3], frame[:3, 3] = _random_rotation(rng), rng.normal(size=3)
    ctx = SkillContext(frame, ContactStateEstimator())
    rt = frame[:3, :3].T.copy()
    filtered = np.zeros(6)
    for _ in range(50):
        s = RobotState(time=0.1, ee_position=rng.normal(size=3), ee_rotation=_random_rotation(rng),
                       ee_twist=rng.normal(size=6), wrench_ext_hat=rng.normal(size=6) * 10)
        w_tcp = rng.normal(size=6) * 10
        ctx.observe(s, w_tcp)
        ext = np.concatenate([rt @ s.wrench_ext_hat[:3], rt @ s.wrench_ext_hat[3:]])
        filtered = filtered + ctx._force_alpha * (ext - filtered)
        tcp_to_task = rt @ s.ee_rotation
        np.testing.assert_array_equal(ctx.x_task, rt @ (s.ee_position - frame[:3, 3]))
        np.testing.assert_array_equal(ctx.v_task, rt @ s.ee_twist[:3])
        np.testing.assert_array_equal(ctx.wrench_ext_task, ext)
        np.testing.assert_array_equal(ctx.wrench_ext_task_filtered, filtered)
        np.testing.assert_array_equal(ctx.wrench_robot_task[:3], tcp_to_task @ w_tcp[:3])
        np.testing.assert_array_equal(ctx.wrench_robot_task[3:], tcp_to_task @ w_tcp[3:])
        assert ctx.contact_force_norm == float(np.linalg.norm(filtered[:3]))
        p, ff = rng.normal(size=3), rng.normal(size=6)
        ctx.command_task(p, 500.0, 20.0, ff)
        np.testing.assert_array_equal(ctx.command.position_d, frame[:3, 3] + frame[:3, :3] @ p)
        np.testing.assert_array_equal(ctx.command.wrench_ff[3:], frame[:3, :3] @ ff[3:])


def test_lissajous_in_place_equals_the_formula() -> None:
    rng = np.random.default_rng(4)
    a, f, ph = rng.uniform(0.1, 5, 5), rng.uniform(0.1, 2, 5), rng.uniform(0, 6, 5)
    for t in rng.uniform(0, 30, 20):
        s = a * np.sin(2.0 * np.pi * f * t + ph)
        np.testing.assert_array_equal(lissajous_wrench(t, a, f, ph, 4.9), [s[0], s[1], 4.9, *s[2:]])


@pytest.fixture(scope="module")
def controller_and_states():
    from skillspec.backends.mujoco_franka import MujocoFrankaBackend

    backend = MujocoFrankaBackend()
    s0 = backend.reset(load_task(TASK_A), 0)
    s1 = backend.step(s0.tau_cmd + 0.3)
    return CartesianImpedanceController(backend.pin_model), s0, s1


def test_controller_returns_fresh_arrays(controller_and_states) -> None:
    ctl, s0, s1 = controller_and_states
    cmd = ImpedanceCommand(position_d=s0.ee_position + 0.01, rotation_d=s0.ee_rotation, q_nullspace=s0.q)
    w0, tau0 = ctl.robot_wrench(s0), ctl.torque(s0, cmd)
    w0_copy, tau0_copy = w0.copy(), tau0.copy()
    ctl.robot_wrench(s1)
    ctl.torque(s1, cmd)
    np.testing.assert_array_equal(w0, w0_copy)  # scratch buffers are never returned
    np.testing.assert_array_equal(tau0, tau0_copy)
    fresh = CartesianImpedanceController(ctl.model)
    np.testing.assert_array_equal(fresh.torque(s0, cmd), tau0)  # no state leaks between ticks
    np.testing.assert_array_equal(fresh.robot_wrench(s0), w0)
