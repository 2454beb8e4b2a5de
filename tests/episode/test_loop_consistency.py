"""The 1 kHz loop's C kernels compute what the plain numpy formulas compute, and neither tracing nor
the instrument hook changes an episode.

The kernels sum in another order than numpy/BLAS, so they agree with the formulas to rounding
(1e-12 relative), not bit for bit; an episode itself is deterministic (same inputs, same trace).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from skillspec.backends.base import RobotState
from skillspec.backends.task_loader import load_task
from skillspec.control.command import ImpedanceCommand
from skillspec.control.impedance import CartesianImpedanceController
from skillspec.episode.runner import SECTIONS, run_episode
from skillspec.estimation import ContactStateEstimator
from skillspec.model.realism import with_realism
from skillspec.primitives.context import SkillContext
from skillspec.primitives.wiggle import lissajous_wrench


def assert_close(actual, desired) -> None:
    np.testing.assert_allclose(actual, desired, rtol=1e-12, atol=1e-12)

ROOT = Path(__file__).resolve().parents[2]
BT = ROOT / "skills" / "insertion_bt.yaml"
TASK_A_FILE = ROOT / "skills" / "tasks" / "object_a.yaml"
# the franka preset (noise, model error, friction, delay) without the reflex, so the 2 s run reaches the wiggle
TASK_A = with_realism(load_task(TASK_A_FILE), preset="franka", reflex=None)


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
    assert calls["backend"] == calls["monitor"] == plain.ticks


def test_context_observe_equals_the_plain_formulas() -> None:
    rng = np.random.default_rng(3)
    frame = np.eye(4)
    frame[:3, :3], frame[:3, 3] = _random_rotation(rng), rng.normal(size=3)
    ctx = SkillContext(frame, ContactStateEstimator(), tare_wrench=False)  # the raw estimate: the plain formulas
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
        assert_close(ctx.x_task, rt @ (s.ee_position - frame[:3, 3]))
        assert_close(ctx.v_task, rt @ s.ee_twist[:3])
        assert_close(ctx.wrench_ext_task, ext)
        assert_close(ctx.wrench_ext_task_filtered, filtered)
        assert_close(ctx.wrench_robot_task[:3], tcp_to_task @ w_tcp[:3])
        assert_close(ctx.wrench_robot_task[3:], tcp_to_task @ w_tcp[3:])
        assert_close(ctx.contact_force_norm, np.linalg.norm(filtered[:3]))
        p, ff = rng.normal(size=3), rng.normal(size=6)
        ctx.command_task(p, 500.0, 20.0, ff)
        assert_close(ctx.command.position_d, frame[:3, 3] + frame[:3, :3] @ p)
        assert_close(ctx.command.wrench_ff[3:], frame[:3, :3] @ ff[3:])


def test_the_set_point_reads_back_exactly_as_commanded() -> None:
    """``desired_position_task`` is the task-frame set-point itself, bit for bit (Contact, Wiggle and Push
    start from it), not a rotation back from the base-frame command, whose rounding depended on the CPU's
    BLAS kernel; the primitive's own array may be passed back in (Push and Wiggle hold ``_hold``)."""
    rng = np.random.default_rng(4)
    frame = np.eye(4)
    frame[:3, :3], frame[:3, 3] = _random_rotation(rng), rng.normal(size=3)
    ctx = SkillContext(frame, ContactStateEstimator(), tare_wrench=False)
    np.testing.assert_array_equal(ctx.desired_position_task(), np.zeros(3))  # before any command: the origin
    for _ in range(200):
        p = rng.normal(size=3) * 0.05
        ctx.command_task(p, 500.0, 20.0)
        got = ctx.desired_position_task()
        assert got.tobytes() == p.tobytes()
        got += 1.0  # a copy: the caller may change it
        assert ctx.position_d_task.tobytes() == p.tobytes()
    held = ctx.position_d_task
    ctx.command_task(held, 500.0, 20.0)  # the bound array itself as the argument
    assert ctx.position_d_task.tobytes() == p.tobytes()


def test_lissajous_in_place_equals_the_formula() -> None:
    rng = np.random.default_rng(4)
    a, f, ph = rng.uniform(0.1, 5, 5), rng.uniform(0.1, 2, 5), rng.uniform(0, 6, 5)
    for t in rng.uniform(0, 30, 20):
        s = a * np.sin(2.0 * np.pi * f * t + ph)
        assert_close(lissajous_wrench(t, a, f, ph, 4.9), [s[0], s[1], 4.9, *s[2:]])


@pytest.fixture(scope="module")
def controller_and_states():
    from skillspec.backends.mujoco_franka import MujocoFrankaBackend

    backend = MujocoFrankaBackend()
    s0 = backend.reset(with_realism(load_task(TASK_A_FILE), preset="ideal"), 0)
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
