"""Finite-state machine engine over the same leaf nodes as the behavior trees.

A state holds one leaf ``TreeNode`` (the primitives a BT would use); a transition is
``(from_state, guard, to_state)`` where the guard is a condition ``TreeNode`` or one of the
sentinels :data:`ON_SUCCESS`, :data:`ON_FAILURE`, :data:`ON_DONE`, :data:`ALWAYS` (which
look at the active state's action result instead of ticking a node).

Each :meth:`Fsm.tick_once`: the first outgoing transition of the active state whose guard
returns SUCCESS fires (halting the active action), then the (possibly new) active state's
action is ticked. A state's action is entered fresh (IDLE) and, once it has completed, is
not ticked again until the state is left. Entering a terminal state returns its status.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping
from typing import Any

from .node import TreeNode
from .status import STATUS_OF, Status
from .tracing import Tracer
from .tree import Runnable, SimClock


class _Sentinel:
    __slots__ = ("name",)

    def __init__(self, name: str) -> None:
        self.name = name

    def __repr__(self) -> str:
        return self.name


#: Guard: fires once the active action returned SUCCESS.
ON_SUCCESS: Any = _Sentinel("ON_SUCCESS")
#: Guard: fires once the active action returned FAILURE.
ON_FAILURE: Any = _Sentinel("ON_FAILURE")
#: Guard: fires once the active action completed (SUCCESS or FAILURE).
ON_DONE: Any = _Sentinel("ON_DONE")
#: Guard: always fires.
ALWAYS: Any = _Sentinel("ALWAYS")

Guard = TreeNode | _Sentinel


class Fsm(Runnable):
    """State machine with the ``Tree`` surface (``tick_once``, ``halt``, ``enable_tracing``).

    ``states`` maps a state name to its action node (``None`` for terminal states);
    ``terminal`` maps terminal state names to SUCCESS or FAILURE.
    """

    def __init__(self, states: Mapping[str, TreeNode | None],
                 transitions: Iterable[tuple[str, Guard, str]], initial: str,
                 terminal: Mapping[str, Status | int], clock: Callable[[], float] | None = None,
                 dt: float = 0.001) -> None:
        self.states = dict(states)
        self.terminal = {k: int(v) for k, v in terminal.items()}
        for name in self.terminal:
            self.states.setdefault(name, None)
        for name, st in self.terminal.items():
            if st not in (2, 3):
                raise ValueError(f"terminal state '{name}' must be SUCCESS or FAILURE")
        if initial not in self.states:
            raise ValueError(f"unknown initial state '{initial}'")
        self._out: dict[str, list[tuple[Guard, str]]] = {s: [] for s in self.states}
        for src, guard, dst in transitions:
            if src not in self.states or dst not in self.states:
                raise ValueError(f"transition {src!r} -> {dst!r} names an unknown state")
            self._out[src].append((guard, dst))
        self.initial = initial
        self.active = initial
        self._result = 0  # last status of the active action
        self._own_clock: SimClock | None = None
        if clock is None:
            self._own_clock = SimClock(dt)
            clock = self._own_clock
        self.clock = clock
        self.tick_count = 0
        self.tracer: Tracer | None = None
        self.history: list[tuple[int, str, str]] = []  # (tick, from, to)
        self._nodes: list[TreeNode] = []
        self._index()

    def _index(self) -> None:
        seen: set[int] = set()
        nodes: list[TreeNode] = []
        for name, action in self.states.items():
            if action is not None and id(action) not in seen:
                seen.add(id(action))
                action.path = f"{name}/{action.name}"
                nodes.append(action)
        for src, outs in self._out.items():
            for guard, dst in outs:
                if isinstance(guard, TreeNode) and id(guard) not in seen:
                    seen.add(id(guard))
                    guard.path = f"{src}->{dst}/{guard.name}"
                    nodes.append(guard)
        for uid, node in enumerate(nodes):
            node.uid = uid
            set_clock = getattr(node, "set_clock", None)
            if set_clock is not None:
                set_clock(self.clock)
        self._nodes = nodes

    def nodes(self) -> list[TreeNode]:
        """Action and guard nodes, in uid order."""
        return list(self._nodes)

    def _tick(self, node: TreeNode) -> int:
        status = node.execute_tick()
        tracer = self.tracer
        if tracer is not None:
            tracer.records.append((self.tick_count, node.uid, status))
        return status

    def _guard_fires(self, guard: Guard) -> bool:
        if guard is ALWAYS:
            return True
        if guard is ON_SUCCESS:
            return self._result == 2
        if guard is ON_FAILURE:
            return self._result == 3
        if guard is ON_DONE:
            return self._result == 2 or self._result == 3
        status = self._tick(guard)  # type: ignore[arg-type]
        if status != 1:
            guard.status = 0  # type: ignore[union-attr]  # guards are re-evaluated from IDLE
        return status == 2

    def _enter(self, state: str) -> None:
        old = self.states[self.active]
        if old is not None:
            if old.status == 1:
                old.halt()
            old.status = 0
        self.history.append((self.tick_count, self.active, state))
        self.active = state
        self._result = 0

    def tick_once(self) -> Status:
        """Evaluate transitions, then tick the active state's action."""
        result = self._step()
        self.tick_count += 1
        if self._own_clock is not None:
            self._own_clock.now += self._own_clock.dt
        return STATUS_OF[result]

    def _step(self) -> int:
        term = self.terminal.get(self.active)
        if term is not None:
            return term
        for guard, dst in self._out[self.active]:
            if self._guard_fires(guard):
                self._enter(dst)
                break
        term = self.terminal.get(self.active)
        if term is not None:
            return term
        action = self.states[self.active]
        if action is not None and self._result not in (2, 3):
            s = self._tick(action)
            if s != 4:
                self._result = s
        return 1

    def halt(self) -> None:
        """Halt the active action and return to the initial state."""
        action = self.states[self.active]
        if action is not None:
            if action.status == 1:
                action.halt()
            action.status = 0
        self.active = self.initial
        self._result = 0

    def enable_tracing(self, sink: Callable[[int, TreeNode, int], None] | None = None,
                       max_records: int | None = None) -> Tracer:
        """Record every action/guard tick as ``(tick, uid, status)``."""
        if self.tracer is None:
            self.tracer = Tracer(self._nodes, sink, max_records)
        return self.tracer

    def disable_tracing(self) -> Tracer | None:
        """Stop recording; returns the old tracer."""
        tracer, self.tracer = self.tracer, None
        return tracer

    def depth(self) -> int:
        """An FSM is flat: 1."""
        return 1
