"""Push: keep (part of) the last feed-forward wrench, optionally with a new axial push (paper Sec. II-B)."""

from __future__ import annotations

from typing import Literal

from pydantic import Field

from skillspec.control.command import DEFAULT_STIFFNESS_ROTATIONAL, DEFAULT_STIFFNESS_TRANSLATIONAL
from skillspec.model import bounds as B
from skillspec.model.base import si
from skillspec.model.bounds import Real
from skillspec.plugins.leaves import LeafArgs
from skillspec.plugins.registry import Registry
from skillspec.primitives.args import stiffness_rotational, stiffness_translational
from skillspec.primitives.context import SkillContext, kernel_arrays
from skillspec.primitives.hold_lateral import HoldLateral
from skillspec.runtime.status import RUNNING


class PushArgs(LeafArgs):
    stiffness_translational: Real = stiffness_translational(DEFAULT_STIFFNESS_TRANSLATIONAL)
    stiffness_rotational: Real = stiffness_rotational(DEFAULT_STIFFNESS_ROTATIONAL)
    push_force: Real | None = si("N", "Axial push force; null keeps the axial component of the last "
                                 "feed-forward wrench (a_z after a Wiggle).", None, ge=0, le=B.FORCE_MAX)
    keep: Literal["wrench", "force", "axial"] = Field(
        "wrench", description="Which part of the last feed-forward wrench F_ff Push holds: 'wrench' (all six "
        "components, the paper's literal rule), 'force' (Fx, Fy, Fz; torques zeroed) or 'axial' (Fz only).")


#: components of the task-frame wrench [Fx, Fy, Fz, Mx, My, Mz] that Push holds, per ``keep``
PUSH_KEEP = {
    "wrench": (1.0, 1.0, 1.0, 1.0, 1.0, 1.0),
    "force": (1.0, 1.0, 1.0, 0.0, 0.0, 0.0),
    "axial": (0.0, 0.0, 1.0, 0.0, 0.0, 0.0),
}


class Push(HoldLateral):
    """Keep (part of) the feed-forward wrench of the moment Push started, optionally with a new axial push.

    The paper's Push keeps all of F_ff. With rigid contacts a frozen wiggle *torque* presses the peg into
    two-point contact and wedges it (see docs/backend.md), so ``keep: force`` drops the torques.
    """

    def __init__(self, args: PushArgs, ctx: SkillContext) -> None:
        super().__init__(ctx)
        self.args = args
        self._wrench = kernel_arrays(6)

    def on_start(self, node: object = None) -> int:
        self._start_hold()
        # element by element, not np.multiply: a ufunc first called at this rare transition is cold and
        # cost ~10-20 us of the tick (docs/performance.md, "Transition ticks"); same products, bit for bit
        ff, wrench = self.ctx.wrench_ff_task, self._wrench
        for i, keep in enumerate(PUSH_KEEP[self.args.keep]):
            wrench[i] = ff[i] * keep
        if self.args.push_force is not None:
            self._wrench[2] = self.args.push_force
        return self.on_running(node)

    def on_running(self, node: object = None) -> int:
        a = self.args
        self.ctx.command_task(self._set_point(), a.stiffness_translational, a.stiffness_rotational, self._wrench)
        return RUNNING


def register(registry: Registry) -> None:
    """Register Push (``skillspec.primitives.builtin`` calls this, in the schemas' order)."""
    registry.register_leaf("Push", "action", PushArgs,
                           "Keep the last F_ff (or push with push_force); RUNNING until halted.",
                           Push)
