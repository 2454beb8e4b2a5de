"""The set-point rule Wiggle and Push share: hold the lateral set point where the primitive started and
let it follow the TCP along the insertion axis, so that along z only the feed-forward push a_z acts (a
spring towards a fixed depth would fight the insertion as the peg goes deeper)."""

from __future__ import annotations

import numpy as np

from skillspec.primitives.context import SkillContext, kernel_arrays


class HoldLateral:
    """Base of Wiggle and Push: lateral hold, axial follow."""

    def __init__(self, ctx: SkillContext) -> None:
        self.ctx = ctx
        self._hold = kernel_arrays(3)

    def _start_hold(self) -> None:
        self._hold[:] = self.ctx.position_d_task  # in place: the kernel has seen this array already

    def _set_point(self) -> np.ndarray:
        self._hold[2] = self.ctx.x_task[2]
        return self._hold

    def on_halted(self, node: object = None) -> None:
        """Nothing to undo: the next primitive writes its own set-point."""
