"""franky-sim launcher: a libfranka-protocol FR3 simulator with the task's hole and the peg in the hand.

Run as its own process (the server embedded in the client's process hung at connect)::

    python -m skillspec.backends.franka.sim_server --task skills/tasks/object_b.yaml --seed 0 \\
        --hostname 127.0.0.1 --ground-truth runs/franky_truth.json

then point the franka backend at it: ``skillspec run RUNCONFIG --backend franka --robot-ip 127.0.0.1``.
The true hole is the nominal pose moved by the task's uncertainty drawn with ``--seed`` (the same draw
as the MuJoCo backend's ``reset(task, seed)``); the client knows only the nominal pose, as on a robot.
It prints ``READY <hostname>`` once the server's sockets are bound, and on SIGTERM/SIGINT writes the
ground truth (the peg tip in the true hole frame, the largest peg-hole contact force) to
``--ground-truth`` as JSON before exiting.
"""

from __future__ import annotations

import argparse
import json
import signal
from pathlib import Path
from types import FrameType

import mujoco
import numpy as np

from skillspec.backends.franka.sim_scene import add_task_to_scene
from skillspec.backends.ik import offset_transform, solve_ik, start_pose
from skillspec.backends.panda_model import TCP_FRAME
from skillspec.backends.scene import compile_task
from skillspec.backends.task_loader import load_task
from skillspec.model.task import TaskSpec

HAND_BODY = "robot0_hand"


class GroundTruth:
    """Post-step callback: peg tip in the true hole frame and the largest peg-hole contact force."""

    def __init__(self, hole_frame: np.ndarray):
        self.hole_frame = hole_frame
        self.tip_in_hole = np.full(3, np.nan)
        self.max_depth = -np.inf
        self.max_contact_force = 0.0
        self.steps = 0
        self._ids: tuple[int, set[int], set[int]] | None = None
        self._force = np.zeros(6)

    def __call__(self, sim: object) -> None:
        model, data = sim.model, sim.data  # type: ignore[attr-defined]
        if self._ids is None:
            site = model.site("peg_tip").id
            peg, hole = model.body("peg").id, model.body("hole").id
            self._ids = (site, set(np.flatnonzero(model.geom_bodyid == peg)),
                         set(np.flatnonzero(model.geom_bodyid == hole)))
        site, peg_geoms, hole_geoms = self._ids
        f = self.hole_frame
        self.tip_in_hole = f[:3, :3].T @ (data.site_xpos[site] - f[:3, 3])
        self.max_depth = max(self.max_depth, float(self.tip_in_hole[2]))
        total = np.zeros(3)
        for i in range(data.ncon):
            c = data.contact[i]
            if (c.geom1 in peg_geoms and c.geom2 in hole_geoms) or (c.geom2 in peg_geoms and c.geom1 in hole_geoms):
                mujoco.mj_contactForce(model, data, i, self._force)
                total += c.frame.reshape(3, 3).T @ self._force[:3]
        self.max_contact_force = max(self.max_contact_force, float(np.linalg.norm(total)))
        self.steps += 1

    def summary(self) -> dict[str, object]:
        """JSON-friendly ground truth (m, N)."""
        return {"tip_in_hole": self.tip_in_hole.tolist(), "depth": float(self.tip_in_hole[2]),
                "max_depth": self.max_depth, "max_contact_force": self.max_contact_force, "steps": self.steps}


def true_hole_frame(task: TaskSpec, seed: int) -> np.ndarray:
    """4x4 true task frame: the nominal pose offset by the task's uncertainty drawn with ``seed``."""
    lateral, angular = task.uncertainty.sample(np.random.default_rng(seed))
    return task.hole.nominal_pose.matrix() @ offset_transform(lateral, angular)


def initial_configuration(task: TaskSpec, at_start: bool) -> tuple[float, ...] | None:
    """Arm configuration the simulator starts in: the task's start pose (IK) or franky-sim's default."""
    if not at_start:
        return None
    c = compile_task(task)
    return tuple(float(v) for v in solve_ik(c.pin_model, TCP_FRAME, start_pose(task), c.q_start))


def main(argv: list[str] | None = None) -> int:
    """Start the server; returns the exit code."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--task", type=Path, required=True, help="task file (hole, peg, friction)")
    parser.add_argument("--seed", type=int, default=0, help="seed of the true hole pose draw")
    parser.add_argument("--hostname", default="127.0.0.1", help="loopback address to bind (port 1337)")
    parser.add_argument("--ground-truth", type=Path, default=None, help="JSON file written on exit")
    parser.add_argument("--at-start", action="store_true",
                        help="start the arm at the task's start pose instead of franky-sim's default")
    args = parser.parse_args(argv)
    from franky_sim import SimulationServer  # deferred: franky-sim (optional, tests only)
    from franky_sim.mujoco_simulator import MujocoSimulator  # deferred: franky-sim (optional)

    task = load_task(args.task)
    hole = true_hole_frame(task, args.seed)
    truth = GroundTruth(hole)
    stop = {"requested": False}

    def on_signal(signum: int, frame: FrameType | None) -> None:
        stop["requested"] = True
        raise KeyboardInterrupt

    signal.signal(signal.SIGTERM, on_signal)
    q0 = initial_configuration(task, args.at_start)
    sim = MujocoSimulator(enable_visualization=False)
    sim.init()
    robot = sim.add_robot() if q0 is None else sim.add_robot(initial_q=q0)
    add_task_to_scene(sim.scene, task, hole, HAND_BODY)
    sim.register_post_step_callback(truth)
    try:
        with SimulationServer(sim, hostname_candidates=[args.hostname]) as server:
            print(f"READY {robot.hostname}", flush=True)
            server.run_forever()
    except KeyboardInterrupt:
        pass
    finally:
        if args.ground_truth is not None:
            args.ground_truth.write_text(json.dumps(truth.summary(), indent=2) + "\n", encoding="utf-8")
    return 0


if __name__ == "__main__":
    # imported here: only the entry point loads the installed plugins (a task may use their peg kinds)
    from skillspec.plugins.module_main import run_module_main

    run_module_main(main, "sim_server")
