"""Per-tick cost of the full closed loop (BT episode) vs bare mj_step of the same scene, in one run.

Usage: .venv/bin/python benchmarks/episode_loop.py [--skill skills/insertion_bt.yaml]
       [--task skills/tasks/object_a.yaml] [--seed 0] [--repeat 3]

What is measured (each the best of ``--repeat`` runs; the machine is shared):

* total: the real :func:`run_episode` loop, whole episode (approach, contact, wiggle, push until
  inserted), with the trace on (``record=True``, what ``skillspec run`` does) and off (tuning). Setup
  (compiling the skill, building the controller) is measured with a 1-tick episode and subtracted.
* sections: the same episode with ``run_episode(..., instrument=hook)``. The hook wraps each per-tick
  callable *once, before the loop* (context.observe, controller.robot_wrench/torque, estimator.update,
  tree.tick_once, the leaves' on_start/on_running and conditions, the monitor, backend.step)
  in a ``perf_counter_ns`` pair. Design choice: no twin of the loop to keep in sync, and no per-tick
  ``if timing:`` in the product loop: with the hook off the loop calls the plain bound methods. The
  wrapper's own cost (measured on a no-op, ~0.1-0.2 us per call) is subtracted from each section;
  "tree" is tick_once minus the primitives it calls; "loop glue" is total minus the sections.
* backend.step includes the physics: MuJoCo is called from the step kernel (C), where a Python
  wrapper cannot time it separately.
* bare mj_step: the torques the instrumented episode applied (``qfrc_applied`` after the backend's
  limits, captured by an observer) replayed open loop through plain ``mj_step`` on the same compiled
  scene (``sim_loop.bare_replay``). The replay drifts from the closed-loop path but sees a comparable
  amount of contact (printed).

Ratios follow issue 5 ((total - physics) / physics, target <= 1.5) and issue 3
((controller + backend.step) / bare, target <= 2.5; real-time factor >= 40).
"""

from __future__ import annotations

import argparse
import sys
import time
from collections import defaultdict
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from sim_loop import bare_replay  # noqa: E402 (benchmarks/ is not a package)

from skillspec.backends.mujoco_franka import MujocoFrankaBackend  # noqa: E402
from skillspec.compiler import load_skill  # noqa: E402
from skillspec.episode.runner import SECTIONS, run_episode  # noqa: E402
from skillspec.spec.task import load_task  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]


class SectionTimer:
    """``instrument`` hook for :func:`run_episode`: accumulates wall ns and call counts per section."""

    def __init__(self) -> None:
        self.ns: dict[str, int] = defaultdict(int)
        self.calls: dict[str, int] = defaultdict(int)

    def __call__(self, section: str, fn: Callable[..., Any]) -> Callable[..., Any]:
        ns, calls, clock = self.ns, self.calls, time.perf_counter_ns

        def timed(*args: Any) -> Any:
            t0 = clock()
            out = fn(*args)
            ns[section] += clock() - t0
            calls[section] += 1
            return out

        return timed


def wrapper_overhead_ns(n: int = 200_000) -> float:
    """Cost of one :class:`SectionTimer` wrapper call around a no-op, ns (subtracted per call)."""
    timer = SectionTimer()
    noop = timer("x", lambda *a: None)
    t0 = time.perf_counter_ns()
    for _ in range(n):
        noop(1)
    wrapped = time.perf_counter_ns() - t0
    plain = lambda *a: None  # noqa: E731
    t0 = time.perf_counter_ns()
    for _ in range(n):
        plain(1)
    return (wrapped - (time.perf_counter_ns() - t0)) / n


class TorqueCapture:
    """Observer that keeps the joint torques the backend applied on every step (after its limits)."""

    def __init__(self) -> None:
        self.rows: list[np.ndarray] = []

    def on_tick(self, backend: MujocoFrankaBackend) -> None:
        self.rows.append(backend.data.qfrc_applied[:7].copy())


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--skill", default=str(ROOT / "skills" / "insertion_bt.yaml"))
    parser.add_argument("--task", default=str(ROOT / "skills" / "tasks" / "object_a.yaml"))
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    skill, task = load_skill(args.skill), load_task(args.task)
    backend = MujocoFrankaBackend()
    run_episode(skill, task, args.seed, backend=backend, t_max=0.01)  # compile the scene outside timing

    def wall(**kw: Any) -> tuple[float, Any]:
        t0 = time.perf_counter()
        r = run_episode(skill, task, args.seed, backend=backend, **kw)
        return time.perf_counter() - t0, r

    setup, loop_rec, loop_norec, sec_best, bare_best = [], [], [], None, []
    result = capture = None
    for _ in range(args.repeat):
        setup.append(wall(t_max=0.001, record=True)[0])
        w, result = wall(record=True)
        loop_rec.append(w)
        loop_norec.append(wall(record=False)[0])
        timer, capture = SectionTimer(), TorqueCapture()
        wall(record=True, instrument=timer, observer=capture)
        if sec_best is None or sum(timer.ns.values()) < sum(sec_best.ns.values()):
            sec_best = timer
        w_bare, contact_share, _ = bare_replay(backend, task, np.asarray(capture.rows))
        bare_best.append(w_bare)
    assert result is not None and sec_best is not None and capture is not None
    n = result.ticks
    n_steps = len(capture.rows)
    over = wrapper_overhead_ns()
    per_tick = {s: (sec_best.ns[s] - over * sec_best.calls[s]) / n / 1e3 for s in SECTIONS}
    per_tick["tree"] -= per_tick["primitives"]  # tick_once includes the leaves it ticks
    t_setup = min(setup)
    total = (min(loop_rec) - t_setup) / n * 1e6
    total_norec = (min(loop_norec) - t_setup) / n * 1e6
    physics = min(bare_best) / n_steps * 1e6
    sim_s = n * backend.dt

    print(f"{Path(args.skill).name} on {task.name}, seed {args.seed}: {result.outcome}, {n} ticks "
          f"({sim_s:.3f} s simulated), best of {args.repeat}; wrapper overhead {over:.0f} ns/call subtracted")
    print(f"  {'bare mj_step (replayed torques)':34s} {physics:7.2f} us/tick   (contact on {contact_share:.0%} of steps)")
    names = {"backend": "backend.step", "controller": "controller (robot_wrench + torque)",
             "estimator": "estimator.update", "tree": "tree tick (without leaves)",
             "primitives": "primitives (leaves + conditions)", "context": "context.observe",
             "monitor": "monitor (metrics + trace row)"}
    print(f"  {names['backend']:34s} {per_tick['backend']:7.2f} us/tick   (includes the physics)")
    for s in ("controller", "estimator", "tree", "primitives", "context", "monitor"):
        print(f"  {names[s]:34s} {per_tick[s]:7.2f} us/tick")
    glue = total - sum(per_tick.values())
    print(f"  {'loop glue (rest of run_episode)':34s} {glue:7.2f} us/tick")
    print(f"  {'total, trace on':34s} {total:7.2f} us/tick   real-time x{backend.dt * 1e6 / total:6.1f}")
    print(f"  {'total, trace off':34s} {total_norec:7.2f} us/tick   real-time x{backend.dt * 1e6 / total_norec:6.1f}")
    ctl_step = per_tick["controller"] + per_tick["backend"]
    print(f"ratios vs bare mj_step ({physics:.2f} us):")
    print(f"  total / physics                {total / physics:6.2f}   (trace off {total_norec / physics:.2f})")
    print(f"  (total - physics) / physics    {(total - physics) / physics:6.2f}   (trace off "
          f"{(total_norec - physics) / physics:.2f}; issue 5 target <= 1.5)")
    print(f"  (controller + step) / physics  {ctl_step / physics:6.2f}   (issue 3 target <= 2.5)")
    print(f"  setup per episode (not in per-tick numbers): {t_setup * 1e3:.1f} ms")


if __name__ == "__main__":
    main()
