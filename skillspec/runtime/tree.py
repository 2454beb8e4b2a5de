"""Tree: owns the root node, the blackboard and the simulated clock."""

from __future__ import annotations

from collections.abc import Callable

from .blackboard import Blackboard
from .node import TreeNode
from .status import STATUS_OF, Status
from .tracing import Tracer

_STATUS_OF = STATUS_OF  # module-level alias read on every tick


class SimClock:
    """Simulated time in seconds; ``Tree`` advances it by ``dt`` after each tick if it owns it."""

    __slots__ = ("now", "dt")

    def __init__(self, dt: float = 0.001, start: float = 0.0) -> None:
        self.now = start
        self.dt = dt

    def __call__(self) -> float:
        return self.now

    def advance(self, dt: float | None = None) -> None:
        """Move time forward by ``dt`` (default: one tick)."""
        self.now += self.dt if dt is None else dt


class Runnable:
    """What Tree and Fsm share: ``tick_while_running`` over their own ``tick_once``."""

    def tick_once(self) -> Status:
        raise NotImplementedError

    def tick_while_running(self, max_ticks: int = 1_000_000) -> Status:
        """Tick until no longer RUNNING (or ``max_ticks`` is reached)."""
        status = Status.RUNNING
        for _ in range(max_ticks):
            status = self.tick_once()
            if status != Status.RUNNING:
                break
        return status


class Tree(Runnable):
    """A runnable behavior tree (BT.CPP ``Tree``).

    ``clock() -> float`` is simulated time in seconds used by Timeout/Delay. If no clock is
    given the tree owns a :class:`SimClock` that advances ``dt`` (1 ms) after every tick.
    """

    def __init__(self, root: TreeNode, blackboard: Blackboard | None = None,
                 clock: Callable[[], float] | None = None, dt: float = 0.001) -> None:
        self.root = root
        self.blackboard = blackboard if blackboard is not None else root.blackboard
        self._own_clock: SimClock | None = None
        if clock is None:
            self._own_clock = SimClock(dt)
            clock = self._own_clock
        self.clock: Callable[[], float] = clock
        self.tick_count = 0
        self.tracer: Tracer | None = None
        self._nodes: list[TreeNode] = []
        self._index()
        self._root_tick = root.execute_tick

    def _index(self) -> None:
        """Assign uids and paths; hand the clock to nodes that need one."""
        self._nodes = []

        def visit(node: TreeNode, prefix: str) -> None:
            node.uid = len(self._nodes)
            node.path = f"{prefix}/{node.name}" if prefix else node.name
            self._nodes.append(node)
            set_clock = getattr(node, "set_clock", None)
            if set_clock is not None:
                set_clock(self.clock)
            for child in node.children_list():
                visit(child, node.path)

        visit(self.root, "")

    # -- running ---------------------------------------------------------------------------
    def tick_once(self) -> Status:
        """Tick the root exactly once (BT.CPP ``tickExactlyOnce``)."""
        if self.tracer is not None:
            self.tracer.tick_index = self.tick_count
        s = self._root_tick()
        if s == 2 or s == 3:
            self.root.status = 0  # BT.CPP resets a completed root
        self.tick_count += 1
        clock = self._own_clock
        if clock is not None:
            clock.now += clock.dt
        return _STATUS_OF[s]

    def halt(self) -> None:
        """Halt the tree like BT.CPP ``haltTree``: halt the root, then every node, then reset.

        Visiting every node matters: a node can be RUNNING under an IDLE parent (e.g. an
        action that returned SKIPPED after RUNNING keeps its RUNNING status).
        """
        root = self.root
        root.halt()
        for node in self._nodes:
            node.halt()
        root.status = 0

    # -- introspection -----------------------------------------------------------------------
    def nodes(self) -> list[TreeNode]:
        """All nodes, depth first, in uid order."""
        return list(self._nodes)

    def node(self, path_or_name: str) -> TreeNode:
        """Find a node by full path or by (unique) name."""
        for n in self._nodes:
            if n.path == path_or_name:
                return n
        matches = [n for n in self._nodes if n.name == path_or_name]
        if len(matches) != 1:
            raise KeyError(f"{len(matches)} nodes match {path_or_name!r}")
        return matches[0]

    def depth(self) -> int:
        """Depth of the tree, root = 1 (a SubTree node counts as one level)."""
        def d(node: TreeNode) -> int:
            kids = node.children_list()
            return 1 + (max(d(c) for c in kids) if kids else 0)
        return d(self.root)

    # -- tracing -------------------------------------------------------------------------------
    def enable_tracing(self, sink: Callable[[int, TreeNode, int], None] | None = None,
                       max_records: int | None = None) -> Tracer:
        """Start recording every node tick; returns the :class:`Tracer`."""
        if self.tracer is None:
            self.tracer = Tracer(self._nodes, sink, max_records)
            self.tracer.install(self._nodes)
            self._root_tick = self.tracer.wrap(self.root)
        return self.tracer

    def disable_tracing(self) -> Tracer | None:
        """Stop recording (restores the untraced fast path); returns the old tracer."""
        tracer = self.tracer
        if tracer is not None:
            Tracer.uninstall(self._nodes)
            self._root_tick = self.root.execute_tick
            self.tracer = None
        return tracer

    def __repr__(self) -> str:
        return f"Tree(root={self.root!r}, nodes={len(self._nodes)})"

    def pretty(self) -> str:
        """Indented text rendering of the tree."""
        lines: list[str] = []

        def visit(node: TreeNode, level: int) -> None:
            tid = node.manifest.type_id if node.manifest is not None else type(node).__name__
            label = tid if node.name == tid else f"{tid} '{node.name}'"
            lines.append("  " * level + label)
            for c in node.children_list():
                visit(c, level + 1)

        visit(self.root, 0)
        return "\n".join(lines)


