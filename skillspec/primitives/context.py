"""What the primitives of one episode share: the measured state seen in the task frame, the
impedance command they write, and the contact-state estimator.

The episode loop calls :meth:`SkillContext.observe` once per tick *before* the tree is ticked, so every
leaf reads the same consistent task-frame quantities and none recomputes them.
"""

from __future__ import annotations

import math

import numpy as np

from skillspec.backends.base import RobotState
from skillspec.control.command import ImpedanceCommand
from skillspec.estimation import ContactStateEstimator


class SkillContext:
    """Per-episode shared state of the primitives (no globals: one context per episode).

    Task frame: origin at the hole's believed top-centre, z into the hole (see docs/contracts.md).

    Attributes:
        task_rotation: base-from-task rotation (3, 3).
        task_origin: task-frame origin in the base frame (3,), m.
        command: the impedance set-point written by the active primitive, read by the controller.
        estimator: contact-state estimator, started by :meth:`begin_insertion`.
        x_task: TCP position in the task frame (3,), m; ``x_task[2]`` is the insertion depth x_z.
        v_task: TCP linear velocity in the task frame (3,), m/s.
        wrench_ext_task: estimated external wrench on the TCP in the task frame (6,), N, Nm.
        wrench_ext_task_filtered: the same, low-pass filtered with time constant ``force_filter_tau`` s.
        wrench_robot_task: wrench the robot exerts on the peg, F_r and tau_r of Eq. 8, task frame (6,), N, Nm.
        wrench_ff_task: the feed-forward wrench last commanded, task frame (6,), N, Nm (Push keeps it).
        insertion_start: time contact was established, s (None during pre-insertion).
    """

    def __init__(self, task_frame: np.ndarray, estimator: ContactStateEstimator, dt: float = 0.001,
                 force_filter_tau: float = 0.01) -> None:
        self.dt = dt
        # first-order low-pass of the external wrench: single-tick impact spikes of stiff contacts must
        # not count as "contact established" (the peg may bounce off a chamfer)
        self._force_alpha = dt / (force_filter_tau + dt)
        self.task_rotation = np.array(task_frame[:3, :3], dtype=float)
        self.task_origin = np.array(task_frame[:3, 3], dtype=float)
        self._rot_t = self.task_rotation.T.copy()
        # the tool's desired orientation: TCP z along the insertion axis (the backend's TCP convention)
        self.tool_rotation_d = self.task_rotation.copy()
        self.estimator = estimator
        self.command = ImpedanceCommand(position_d=self.task_origin.copy(), rotation_d=self.tool_rotation_d.copy())
        self.state = RobotState()
        self.time = 0.0
        self.x_task = np.zeros(3)
        self.v_task = np.zeros(3)
        self.wrench_ext_task = np.zeros(6)
        self.wrench_ext_task_filtered = np.zeros(6)
        self.wrench_robot_task = np.zeros(6)
        self.wrench_ff_task = np.zeros(6)
        self.insertion_start: float | None = None
        # per-tick scratch: observe() and command_task() write in place (1 kHz, no allocations)
        self._tcp_to_task = np.zeros((3, 3))
        self._dp = np.zeros(3)
        self._dw = np.zeros(6)
        self._p3 = np.zeros(3)
        self.success_depth = 0.0
        """depth that counts as inserted for the task, m (set by the episode from the task)"""

    # -- per tick, called by the episode loop ------------------------------------------------------
    def observe(self, state: RobotState, wrench_robot_tcp: np.ndarray) -> None:
        """Take this tick's measurement.

        Args:
            state: the backend's measured state.
            wrench_robot_tcp: F_r, tau_r of Eq. 8 in the TCP (body) frame (6,), N, Nm.
        """
        # In place, but the same numpy/BLAS call per product as the plain expressions (bit-identical
        # results; the contact episodes are sensitive to the last bit). x_task, v_task and the wrenches
        # keep their identity across ticks: readers that need an old value copy it.
        rt = self._rot_t
        tcp_to_task = np.dot(rt, state.ee_rotation, out=self._tcp_to_task)
        self.state = state
        self.time = state.time
        np.dot(rt, np.subtract(state.ee_position, self.task_origin, out=self._dp), out=self.x_task)
        np.dot(rt, state.ee_twist[:3], out=self.v_task)
        w = state.wrench_ext_hat
        we, wf, wr = self.wrench_ext_task, self.wrench_ext_task_filtered, self.wrench_robot_task
        np.dot(rt, w[:3], out=we[:3])
        np.dot(rt, w[3:], out=we[3:])
        dw = np.subtract(we, wf, out=self._dw)
        dw *= self._force_alpha
        wf += dw
        np.dot(tcp_to_task, wrench_robot_tcp[:3], out=wr[:3])
        np.dot(tcp_to_task, wrench_robot_tcp[3:], out=wr[3:])

    @property
    def depth(self) -> float:
        """Insertion depth x_z of the TCP below the hole's top surface, m."""
        return float(self.x_task[2])

    @property
    def axial_contact_force(self) -> float:
        """Force with which the environment pushes the peg back out of the hole, N (> 0 in contact).

        The estimated external wrench is the force the environment exerts on the TCP, so a surface
        resisting the insertion gives a negative task-z component. Low-pass filtered (``force_filter_tau``).
        """
        return float(-self.wrench_ext_task_filtered[2])

    @property
    def contact_force_norm(self) -> float:
        """Norm of the low-pass filtered external force, N (what the force limit watches)."""
        f = self.wrench_ext_task_filtered[:3]
        return math.sqrt(f.dot(f))  # = np.linalg.norm for a 1-D array, bit for bit, 3x cheaper

    @property
    def residual_force_z(self) -> float:
        """f_res,z = F_r,z - F_ext,z along the insertion axis (Eq. 9), N.

        F_ext of Eq. 9 is the force the peg exerts on the environment, i.e. minus ``wrench_ext_task``
        (the environment's force on the TCP), so f_res is the net axial force on the peg.
        """
        return float(self.wrench_robot_task[2] + self.wrench_ext_task[2])

    # -- written by primitives ---------------------------------------------------------------------
    def command_task(self, position_task: np.ndarray, stiffness_translational: float,
                     stiffness_rotational: float, wrench_ff_task: np.ndarray | None = None) -> None:
        """Set the impedance set-point from task-frame quantities.

        Args:
            position_task: desired TCP position in the task frame (3,), m.
            stiffness_translational: isotropic K for x, y, z, N/m (frame-independent).
            stiffness_rotational: isotropic K for rx, ry, rz, Nm/rad.
            wrench_ff_task: feed-forward wrench in the task frame (6,), N, Nm; None means zero.
        """
        cmd = self.command
        rot = self.task_rotation
        np.add(self.task_origin, np.dot(rot, position_task, out=self._p3), out=cmd.position_d)
        cmd.rotation_d[:] = self.tool_rotation_d
        cmd.stiffness[:3] = stiffness_translational
        cmd.stiffness[3:] = stiffness_rotational
        if wrench_ff_task is None:
            self.wrench_ff_task[:] = 0.0
            cmd.wrench_ff[:] = 0.0
        else:
            self.wrench_ff_task[:] = wrench_ff_task
            ff = cmd.wrench_ff
            np.dot(rot, wrench_ff_task[:3], out=ff[:3])
            np.dot(rot, wrench_ff_task[3:], out=ff[3:])

    def desired_position_task(self) -> np.ndarray:
        """The current set-point x_d in the task frame (3,), m."""
        return self._rot_t @ (self.command.position_d - self.task_origin)

    def begin_insertion(self) -> None:
        """Mark the end of pre-insertion (contact established) and start the estimator there."""
        if self.insertion_start is None:
            self.insertion_start = self.time
            # x_z0 is this tick's sample; the estimator's first update is the next tick's
            self.estimator.reset(self.depth, t0=self.time + self.dt)

    @property
    def insertion_time(self) -> float:
        """Time since contact was established, s (0 before); the time base t of Eq. 3."""
        return 0.0 if self.insertion_start is None else self.time - self.insertion_start
