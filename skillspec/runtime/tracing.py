"""Tick tracing: which nodes were ticked in each tick and what they returned.

Tracing is installed by swapping the cached child-tick callables of every parent
(``ControlNode._ct`` / ``DecoratorNode._c``) for recording wrappers; removing it restores the
plain bound methods, so an untraced tree pays nothing. Records are ``(tick, uid, status)``
int tuples appended in completion order (children before their parent).
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Iterator
from typing import NamedTuple

from .node import ControlNode, DecoratorNode, TreeNode
from .status import STATUS_OF, Status


class TraceEvent(NamedTuple):
    """One traced node tick."""

    tick: int
    uid: int
    path: str
    status: Status


class Tracer:
    """Collects trace records; optionally forwards each to ``sink(tick, node, status)``."""

    def __init__(self, nodes: Iterable[TreeNode], sink: Callable[[int, TreeNode, int], None] | None = None,
                 max_records: int | None = None) -> None:
        self.tick_index = 0
        self.records: list[tuple[int, int, int]] = []
        self.sink = sink
        self.max_records = max_records
        self._nodes = {n.uid: n for n in nodes}

    def wrap(self, node: TreeNode) -> Callable[[], int]:
        """A callable that ticks ``node`` and records the result."""
        tick = node.execute_tick
        uid = node.uid
        records = self.records
        append = records.append
        sink = self.sink
        limit = self.max_records

        def traced() -> int:
            status = tick()
            if limit is None or len(records) < limit:
                append((self.tick_index, uid, status))
            if sink is not None:
                sink(self.tick_index, node, status)
            return status

        return traced

    def install(self, nodes: Iterable[TreeNode]) -> None:
        """Swap recording wrappers into every parent's cached child callables."""
        for node in nodes:
            if isinstance(node, ControlNode):
                node._ct = tuple(self.wrap(c) for c in node.children)
            elif isinstance(node, DecoratorNode) and node.child is not None:
                node._c = self.wrap(node.child)

    @staticmethod
    def uninstall(nodes: Iterable[TreeNode]) -> None:
        """Restore the plain bound methods."""
        for node in nodes:
            node._rebind()

    def events(self) -> Iterator[TraceEvent]:
        """Records as :class:`TraceEvent` (with node paths and ``Status`` values)."""
        nodes = self._nodes
        for tick, uid, status in self.records:
            node = nodes.get(uid)
            yield TraceEvent(tick, uid, node.path if node is not None else "?", STATUS_OF[status])

    def ticks(self) -> dict[int, list[TraceEvent]]:
        """Events grouped by tick index."""
        out: dict[int, list[TraceEvent]] = {}
        for ev in self.events():
            out.setdefault(ev.tick, []).append(ev)
        return out

    def clear(self) -> None:
        """Drop all records."""
        self.records.clear()

    def format(self) -> str:
        """Human-readable dump, one line per record."""
        return "\n".join(f"{e.tick:6d} {e.status.name:8s} {e.path}" for e in self.events())
