"""Scripted leaves for unit tests."""

from __future__ import annotations

from collections.abc import Sequence

from skillspec.runtime import ConditionNode, StatefulActionNode, Status

_MAP = {"S": Status.SUCCESS, "F": Status.FAILURE, "R": Status.RUNNING, "K": Status.SKIPPED}


class _Scripted:
    """Plays ``script`` on successive calls (the last value repeats), logging to ``log``."""

    __slots__ = ()  # the concrete node classes hold the slots
    script: list[str]
    calls: int
    log: list[str]

    def __init__(self, name: str, script: str | Sequence[str], log: list[str]) -> None:
        super().__init__(name)  # type: ignore[call-arg]
        self.script = list(script)
        self.calls = 0
        self.log = log

    def _next(self) -> str:
        v = self.script[min(self.calls, len(self.script) - 1)]
        self.calls += 1
        return v


class Act(_Scripted, StatefulActionNode):
    """Stateful action returning ``script`` values on successive calls (last one repeats)."""

    __slots__ = ("script", "calls", "log")

    def on_start(self) -> int:
        s = _MAP[self._next()]
        self.log.append(f"{self.name}.start={Status(s).name}")
        return s

    def on_running(self) -> int:
        s = _MAP[self._next()]
        self.log.append(f"{self.name}.running={Status(s).name}")
        return s

    def on_halted(self) -> None:
        self.log.append(f"{self.name}.halt")


class Cond(_Scripted, ConditionNode):
    """Condition returning ``script`` values on successive ticks (last one repeats)."""

    __slots__ = ("script", "calls", "log")

    def tick(self) -> int:
        v = self._next()
        self.log.append(f"{self.name}={v}")
        return _MAP[v]


def run(tree: object, n: int) -> list[str]:
    """Tick ``n`` times; return status names."""
    return [tree.tick_once().name for _ in range(n)]  # type: ignore[attr-defined]
