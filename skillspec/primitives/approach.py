"""Approach: move the set point to a pose above the hole at bounded speed (paper Sec. II-B: F_ff = 0)."""

from __future__ import annotations

import math

import numpy as np

from skillspec.model import bounds as B
from skillspec.model.base import si
from skillspec.model.bounds import Real
from skillspec.plugins.leaves import LeafArgs
from skillspec.plugins.registry import Registry
from skillspec.primitives.args import Offset, stiffness_rotational, stiffness_translational
from skillspec.primitives.context import SkillContext
from skillspec.runtime.status import RUNNING, SUCCESS


class ApproachArgs(LeafArgs):
    offset: tuple[Offset, Offset, Offset] = si(
        "m", "Target position relative to the hole's top centre, in the task frame (z points into the hole, "
        "so 'above' is negative z).", (0.0, 0.0, -0.01))
    speed: Real = si("m/s", "Maximum Cartesian speed of the moving set point.", 0.05, gt=0, le=B.SPEED_MAX)
    stiffness_translational: Real = stiffness_translational()
    stiffness_rotational: Real = stiffness_rotational()
    tolerance: Real = si("m", "Position error at which the approach counts as reached.", 0.001, gt=0,
                         le=B.PART_SIZE_MAX)



class Approach:
    """Move the set-point on a straight line to ``offset`` (task frame) at ``speed``; F_ff = 0.

    SUCCESS once the set-point has arrived and the TCP is within ``tolerance`` of it.
    """

    def __init__(self, args: ApproachArgs, ctx: SkillContext) -> None:
        self.args = args
        self.ctx = ctx
        self.target = np.asarray(args.offset, dtype=float)
        self._start = np.zeros(3)
        self._t0 = 0.0
        self._duration = 0.0

    def on_start(self, node: object = None) -> int:
        ctx = self.ctx
        self._start = ctx.x_task.copy()
        self._t0 = ctx.time
        self._duration = math.dist(self.target, self._start) / self.args.speed  # math.dist: no BLAS, same on every CPU
        return self.on_running(node)

    def on_running(self, node: object = None) -> int:
        ctx, a = self.ctx, self.args
        s = 1.0 if self._duration <= 0.0 else min(1.0, (ctx.time - self._t0) / self._duration)
        ctx.command_task(self._start + s * (self.target - self._start), a.stiffness_translational,
                         a.stiffness_rotational)
        if s >= 1.0 and math.dist(ctx.x_task, self.target) <= a.tolerance:
            return SUCCESS
        return RUNNING

    def on_halted(self, node: object = None) -> None:
        """Nothing to undo: the next primitive writes its own set-point."""


def register(registry: Registry) -> None:
    """Register Approach (``skillspec.primitives.builtin`` calls this, in the schemas' order)."""
    registry.register_leaf("Approach", "action", ApproachArgs,
                           "Move the set point to a pose above the hole at bounded speed; F_ff = 0. SUCCESS "
                           "when within tolerance.",
                           Approach)
