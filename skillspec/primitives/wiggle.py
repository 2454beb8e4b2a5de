"""Insertion-phase primitives: Wiggle (paper Eq. 3) and Push (keeps the last F_ff).

Both hold the lateral set-point where the primitive started and let the set-point follow the TCP along
the insertion axis, so that along z only the feed-forward push a_z acts (a spring towards a fixed depth
would fight the insertion as the peg goes deeper).
"""

from __future__ import annotations

import numpy as np

from skillspec.control.impedance import lissajous_wrench
from skillspec.primitives.catalog import PushArgs, WiggleArgs
from skillspec.primitives.context import SkillContext
from skillspec.runtime.status import RUNNING


class _HoldLateral:
    """Shared set-point rule of Wiggle and Push: lateral hold, axial follow."""

    def __init__(self, ctx: SkillContext) -> None:
        self.ctx = ctx
        self._hold = np.zeros(3)

    def _start_hold(self) -> None:
        self._hold = self.ctx.desired_position_task()

    def _set_point(self) -> np.ndarray:
        self._hold[2] = self.ctx.x_task[2]
        return self._hold

    def on_halted(self, node: object = None) -> None:
        """Nothing to undo: the next primitive writes its own set-point."""


class Wiggle(_HoldLateral):
    """Lissajous feed-forward wrench in x, y, rx, ry, rz plus constant push a_z; RUNNING until halted.

    The time base of Eq. 3 is the time since contact, so a Wiggle resumed after a Push continues the
    same curve instead of restarting it.
    """

    def __init__(self, args: WiggleArgs, ctx: SkillContext) -> None:
        super().__init__(ctx)
        self.args = args
        self.amplitude = np.array([*args.amplitude_force, *args.amplitude_torque], dtype=float)
        self.frequency = np.array([*args.frequency_force, *args.frequency_torque], dtype=float)
        self.phase = np.array([*args.phase_force, *args.phase_torque], dtype=float)
        self._wrench = np.zeros(6)

    def on_start(self, node: object = None) -> int:
        self._start_hold()
        return self.on_running(node)

    def on_running(self, node: object = None) -> int:
        ctx, a = self.ctx, self.args
        lissajous_wrench(ctx.insertion_time, self.amplitude, self.frequency, self.phase, a.push_force,
                         out=self._wrench)
        ctx.command_task(self._set_point(), a.stiffness_translational, a.stiffness_rotational, self._wrench)
        return RUNNING


#: components of the task-frame wrench [Fx, Fy, Fz, Mx, My, Mz] that Push holds, per ``keep``
PUSH_KEEP = {
    "wrench": np.ones(6),
    "force": np.array([1.0, 1.0, 1.0, 0.0, 0.0, 0.0]),
    "axial": np.array([0.0, 0.0, 1.0, 0.0, 0.0, 0.0]),
}


class Push(_HoldLateral):
    """Keep (part of) the feed-forward wrench of the moment Push started, optionally with a new axial push.

    The paper's Push keeps all of F_ff. With rigid contacts a frozen wiggle *torque* presses the peg into
    two-point contact and wedges it (see docs/backend.md), so ``keep: force`` drops the torques.
    """

    def __init__(self, args: PushArgs, ctx: SkillContext) -> None:
        super().__init__(ctx)
        self.args = args
        self._wrench = np.zeros(6)

    def on_start(self, node: object = None) -> int:
        self._start_hold()
        np.multiply(self.ctx.wrench_ff_task, PUSH_KEEP[self.args.keep], out=self._wrench)
        if self.args.push_force is not None:
            self._wrench[2] = self.args.push_force
        return self.on_running(node)

    def on_running(self, node: object = None) -> int:
        a = self.args
        self.ctx.command_task(self._set_point(), a.stiffness_translational, a.stiffness_rotational, self._wrench)
        return RUNNING
