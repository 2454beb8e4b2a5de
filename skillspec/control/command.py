"""The command a skill writes every tick and the controller reads: Cartesian impedance set-point."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


def _zeros(n: int) -> np.ndarray:
    return np.zeros(n)


@dataclass
class ImpedanceCommand:
    """Set-point of the Cartesian impedance law with feed-forward wrench (paper Eq. 2).

    All vectors are expressed in the robot base frame. Translational entries first, then rotational.
    Every field may be changed between ticks (adaptive stiffness, time-varying feed-forward).

    Attributes:
        position_d: desired TCP position x_d (3,), m.
        rotation_d: desired TCP orientation (3, 3) rotation matrix.
        velocity_d: desired TCP twist (6,), m/s and rad/s.
        stiffness: diagonal of K(t) (6,), N/m and Nm/rad.
        damping: diagonal of D (6,), Ns/m and Nms/rad; ``None`` means critical damping
            2 * sqrt(K_i * Lambda_ii) with the task-space inertia Lambda of the current configuration.
        wrench_ff: feed-forward wrench F_ff(t) (6,), N and Nm.
        accel_d: desired TCP acceleration (6,), m/s^2 and rad/s^2, or ``None`` (term Lambda * xdd_d omitted).
        q_nullspace: joint posture (7,) rad pulled towards in the nullspace of the task, or ``None``
            (then only nullspace damping acts).
        nullspace_stiffness: joint stiffness of the posture term, Nm/rad (damping 2*sqrt of it).
    """

    position_d: np.ndarray = field(default_factory=lambda: _zeros(3))
    rotation_d: np.ndarray = field(default_factory=lambda: np.eye(3))
    velocity_d: np.ndarray = field(default_factory=lambda: _zeros(6))
    stiffness: np.ndarray = field(default_factory=lambda: np.array([500.0, 500.0, 500.0, 25.0, 25.0, 25.0]))
    damping: np.ndarray | None = None
    wrench_ff: np.ndarray = field(default_factory=lambda: _zeros(6))
    accel_d: np.ndarray | None = None
    q_nullspace: np.ndarray | None = None
    nullspace_stiffness: float = 5.0
