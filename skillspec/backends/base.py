"""The robot-shaped interface every backend offers: a 1 kHz loop of torques in, measured state out.

It mirrors what a real torque-controlled arm (Franka's libfranka) gives each millisecond, so that a
real-robot backend can be added beside the MuJoCo one.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Protocol

import numpy as np


@dataclass
class RobotState:
    """Measured robot state at one control tick (all arrays in SI units, base frame unless noted).

    Attributes:
        time: time since reset, s.
        q: joint positions (7,), rad.
        dq: joint velocities (7,), rad/s.
        tau_J: measured joint torques (7,), Nm.
        tau_cmd: commanded joint torques of the last step after limits (7,), Nm.
        ee_position: TCP (peg tip) position (3,), m.
        ee_rotation: TCP orientation (3, 3).
        ee_twist: TCP twist (6,), m/s then rad/s.
        wrench_ext_hat: external wrench on the TCP estimated from joint torques and the model (6,),
            N then Nm, like Franka's O_F_ext_hat_K.
        contact_wrench_true: ground-truth contact wrench on the peg from the simulator (6,), N then Nm;
            zeros on a real robot. For logging and tests only, never for control.
    """

    time: float = 0.0
    q: np.ndarray = field(default_factory=lambda: np.zeros(7))
    dq: np.ndarray = field(default_factory=lambda: np.zeros(7))
    tau_J: np.ndarray = field(default_factory=lambda: np.zeros(7))
    tau_cmd: np.ndarray = field(default_factory=lambda: np.zeros(7))
    ee_position: np.ndarray = field(default_factory=lambda: np.zeros(3))
    ee_rotation: np.ndarray = field(default_factory=lambda: np.eye(3))
    ee_twist: np.ndarray = field(default_factory=lambda: np.zeros(6))
    wrench_ext_hat: np.ndarray = field(default_factory=lambda: np.zeros(6))
    contact_wrench_true: np.ndarray = field(default_factory=lambda: np.zeros(6))


class Backend(Protocol):
    """A torque-controlled 7-DoF arm stepped at a fixed control period."""

    dt: float
    """Control period, s (0.001 for 1 kHz)."""

    hole_frame_nominal: np.ndarray
    """4x4 pose of the task frame the skill believes in (hole top-centre, z into the hole)."""

    limit_violations: dict[str, int]
    """Counts of clipped commands, e.g. {'torque': n, 'torque_rate': m}."""

    def reset(self, task: Any, seed: int) -> RobotState:
        """Start a new episode of ``task`` (a TaskSpec) with randomness drawn from ``seed``."""
        ...

    def step(self, tau: np.ndarray) -> RobotState:
        """Apply joint torques ``tau`` (7,), Nm, for one control period and return the new state."""
        ...
