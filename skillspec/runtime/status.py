"""Node status values, identical to BehaviorTree.CPP's ``NodeStatus``.

The engine stores and returns plain ``int`` values on its hot path (an ``IntEnum`` member
compares slower than an exact ``int`` in CPython); :class:`Status` is the public face and
compares equal to those ints.
"""

from __future__ import annotations

from enum import IntEnum


class Status(IntEnum):
    """Result of ticking a node (BT.CPP ``NodeStatus``)."""

    IDLE = 0
    RUNNING = 1
    SUCCESS = 2
    FAILURE = 3
    SKIPPED = 4


# Plain-int aliases used inside the engine.
IDLE = 0
RUNNING = 1
SUCCESS = 2
FAILURE = 3
SKIPPED = 4

#: ``STATUS_OF[i]`` converts an internal int to its :class:`Status` without an enum call.
STATUS_OF: tuple[Status, ...] = tuple(Status)


def is_completed(status: int) -> bool:
    """True for SUCCESS or FAILURE (BT.CPP ``isStatusCompleted``)."""
    return status == SUCCESS or status == FAILURE


def is_active(status: int) -> bool:
    """True unless IDLE or SKIPPED (BT.CPP ``isStatusActive``)."""
    return status != IDLE and status != SKIPPED


def to_status(value: object) -> int:
    """Normalise a leaf's return value (bool, ``Status`` or int) to an internal int."""
    if value is True:
        return SUCCESS
    if value is False:
        return FAILURE
    try:
        status = int(value)  # type: ignore[call-overload]
    except (TypeError, ValueError):
        raise TypeError(f"a node must return a Status or bool, got {value!r}") from None
    if not 0 <= status <= 4:
        raise TypeError(f"a node must return a Status or bool, got {value!r}")
    return status
