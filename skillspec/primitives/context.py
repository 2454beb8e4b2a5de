"""What the primitives of one episode share: the measured state seen in the task frame, the
impedance command they write, and the contact-state estimator.

The episode loop calls :meth:`SkillContext.observe` once per tick *before* the tree is ticked, so every
leaf reads the same consistent task-frame quantities and none recomputes them.
"""

from __future__ import annotations

import numpy as np

from skillspec.backends.base import STATE_LAYOUT, STATE_SIZE, RobotState
from skillspec.control.command import ImpedanceCommand
from skillspec.errors import KernelMismatch
from skillspec.estimation import ContactStateEstimator
from skillspec.layouts import (
    COMMAND_LAYOUT,
    COMMAND_SIZE,
    CONTEXT_VIEWS,
    SCALARS_LAYOUT,
    SCALARS_SIZE,
    kernel_mismatches,
)
from skillspec.primitives import _context_kernel
from skillspec.primitives._context_kernel import ContextKernel

SCALARS: dict[str, int] = {name: offset for name, (offset, _n) in SCALARS_LAYOUT.items()}
"""Index of each per-tick scalar in :attr:`SkillContext.scalars` (``layouts.SCALARS_LAYOUT``)."""
if _problems := kernel_mismatches(_context_kernel, {"SCALARS": SCALARS, "SCALARS_SIZE": SCALARS_SIZE,
                                                    "CONTEXT_VIEWS": CONTEXT_VIEWS}):
    raise KernelMismatch("skillspec.primitives._context_kernel", _problems)  # a stale build: other offsets

_DEPTH, _V_Z, _F_RES_Z = SCALARS["depth"], SCALARS["v_z"], SCALARS["residual_force_z"]
_AXIAL_FORCE, _FORCE_NORM = SCALARS["axial_contact_force"], SCALARS["contact_force_norm"]



def kernel_arrays(*shape: int) -> np.ndarray:
    """A zeroed float64 array a leaf passes to the context's kernel on its ticks, its buffer asked for once now.

    numpy describes an array's buffer on the first request and keeps the description for the array's life,
    so the first tick that hands a new array to a C kernel allocates; asking here, at assembly, keeps that
    out of the 1 kHz loop (tests/episode/test_no_alloc.py).
    """
    array = np.zeros(shape)
    memoryview(array).release()
    return array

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
        wrench_ext_task: estimated external wrench on the TCP in the task frame (6,), N, Nm, minus
            ``wrench_offset_task``.
        wrench_offset_task: the estimate's reading on the first tick when ``tare_wrench`` (the robot at
            rest in free space: sensor offsets and model error), else zeros (6,), N, Nm.
        wrench_ext_task_filtered: the same, low-pass filtered with time constant ``force_filter_tau`` s.
        wrench_robot_task: wrench the robot exerts on the peg, F_r and tau_r of Eq. 8, task frame (6,), N, Nm.
        wrench_ff_task: the feed-forward wrench last commanded, task frame (6,), N, Nm (Push keeps it).
        position_d_task: the set-point x_d last commanded, task frame (3,), m (zeros before the first).
        insertion_start: time contact was established, s (None during pre-insertion).
    """

    def __init__(self, task_frame: np.ndarray, estimator: ContactStateEstimator, dt: float = 0.001,
                 force_filter_tau: float = 0.01, *, tare_wrench: bool) -> None:
        """Args:
            tare_wrench: take the first tick's estimated external wrench as its zero, as a robot program
                tares the force reading before a contact skill (a real Franka's estimate carries offsets
                of a few N in free space). No default here: the skill's ``estimator.wrench_tare`` (default
                true) is the one.
        """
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
        self.wrench_offset_task = np.zeros(6)
        self.position_d_task = np.zeros(3)
        self.scalars = np.zeros(SCALARS_SIZE)
        """Per-tick scalars written by observe (layout ``SCALARS``; other kernels may bind it)."""
        self.insertion_start: float | None = None
        self.success_depth = 0.0
        """depth that counts as inserted for the task, m (set by the episode from the task)"""
        # The per-tick arithmetic runs in C (_context_kernel.c) on these arrays, written in place: they
        # keep their identity across ticks, so readers that need an old value copy it.
        views = tuple(self.command.packed if name == "command" else getattr(self, name) for name in CONTEXT_VIEWS)
        st, cmd = STATE_LAYOUT, COMMAND_LAYOUT
        self._kernel = ContextKernel(
            self.task_rotation, self.task_origin, self._force_alpha, views,
            (STATE_SIZE, st["ee_position"][0], st["ee_rotation"][0], st["ee_twist"][0], st["wrench_ext_hat"][0]),
            (COMMAND_SIZE, cmd["position_d"][0], cmd["rotation_d"][0], cmd["stiffness"][0], cmd["wrench_ff"][0]),
        )
        if tare_wrench:
            self._kernel.tare()
        self._observe = self._kernel.observe
        self._command_task = self._kernel.command_task

    # -- per tick, called by the episode loop ------------------------------------------------------
    def observe(self, state: RobotState, wrench_robot_tcp: np.ndarray) -> None:
        """Take this tick's measurement.

        Args:
            state: the backend's measured state.
            wrench_robot_tcp: F_r, tau_r of Eq. 8 in the TCP (body) frame (6,), N, Nm.
        """
        self.state = state
        self.time = state.time
        self._observe(state.packed, wrench_robot_tcp)

    @property
    def depth(self) -> float:
        """Insertion depth x_z of the TCP below the hole's top surface, m."""
        return float(self.scalars[_DEPTH])

    @property
    def v_z(self) -> float:
        """TCP velocity along the insertion axis, m/s (> 0 into the hole)."""
        return float(self.scalars[_V_Z])

    @property
    def axial_contact_force(self) -> float:
        """Force with which the environment pushes the peg back out of the hole, N (> 0 in contact).

        The estimated external wrench is the force the environment exerts on the TCP, so a surface
        resisting the insertion gives a negative task-z component. Low-pass filtered (``force_filter_tau``).
        """
        return float(self.scalars[_AXIAL_FORCE])

    @property
    def contact_force_norm(self) -> float:
        """Norm of the low-pass filtered external force, N (what the force limit watches)."""
        return float(self.scalars[_FORCE_NORM])

    @property
    def residual_force_z(self) -> float:
        """f_res,z = F_r,z - F_ext,z along the insertion axis (Eq. 9), N.

        F_ext of Eq. 9 is the force the peg exerts on the environment, i.e. minus ``wrench_ext_task``
        (the environment's force on the TCP), so f_res is the net axial force on the peg.
        """
        return float(self.scalars[_F_RES_Z])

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
        self._command_task(position_task, stiffness_translational, stiffness_rotational, wrench_ff_task)

    def desired_position_task(self) -> np.ndarray:
        """The current set-point x_d in the task frame (3,), m: a copy of ``position_d_task``.

        Kept as ``command_task`` received it, not rotated back from the base-frame command: that round trip
        was a BLAS ``dgemv`` whose rounding depends on the CPU and which, cold at a primitive's start, cost
        ~15-35 us of the slowest ticks (docs/performance.md, "Transition ticks").
        """
        return self.position_d_task.copy()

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
