"""Unit tests of the control nodes' tick/halt semantics (BT.CPP v4)."""

from __future__ import annotations

import pytest

from skillspec.runtime import (
    Fallback,
    IfThenElse,
    LogicError,
    Parallel,
    ReactiveFallback,
    ReactiveSequence,
    Sequence,
    SequenceWithMemory,
    Status,
    Tree,
    WhileDoElse,
)

from .helpers import Act, Cond, run


def test_sequence_resumes_at_running_child_and_resets_on_failure() -> None:
    log: list[str] = []
    a, b = Act("a", "S", log), Act("b", "RRF", log)
    t = Tree(Sequence("seq", [a, b]))
    assert run(t, 3) == ["RUNNING", "RUNNING", "FAILURE"]
    assert log == ["a.start=SUCCESS", "b.start=RUNNING", "b.running=RUNNING", "b.running=FAILURE"]
    assert a.status == b.status == 0 and t.root.status == 0


def test_sequence_success_resets_children() -> None:
    log: list[str] = []
    a, b = Act("a", "S", log), Act("b", "RS", log)
    t = Tree(Sequence("seq", [a, b]))
    assert run(t, 2) == ["RUNNING", "SUCCESS"]
    assert a.status == 0 and b.status == 0


def test_sequence_all_skipped_is_skipped_and_partial_skip_succeeds() -> None:
    log: list[str] = []
    assert run(Tree(Sequence("s", [Cond("c1", "K", log), Cond("c2", "K", log)])), 1) == ["SKIPPED"]
    assert run(Tree(Sequence("s", [Cond("c1", "K", log), Cond("c2", "S", log)])), 1) == ["SUCCESS"]


def test_fallback_mirrors_sequence() -> None:
    log: list[str] = []
    a, b = Cond("a", "F", log), Act("b", "RS", log)
    t = Tree(Fallback("fb", [a, b]))
    assert run(t, 2) == ["RUNNING", "SUCCESS"]
    assert log == ["a=F", "b.start=RUNNING", "b.running=SUCCESS"]  # not re-evaluated: a ticked once
    assert run(Tree(Fallback("fb", [Cond("x", "F", log), Cond("y", "F", log)])), 1) == ["FAILURE"]


def test_sequence_with_memory_keeps_index_after_failure_and_yields_after_sync_success() -> None:
    log: list[str] = []
    a, b = Cond("a", "S", log), Act("b", "FS", log)
    t = Tree(SequenceWithMemory("swm", [a, b]))
    # tick 1: a succeeds synchronously from IDLE -> yields RUNNING (BT.CPP wake-up path)
    assert run(t, 3) == ["RUNNING", "FAILURE", "SUCCESS"]
    assert log == ["a=S", "b.start=FAILURE", "b.start=SUCCESS"]  # a not re-ticked after failure


def test_reactive_sequence_reticks_conditions_and_halts_running_child() -> None:
    log: list[str] = []
    c, a = Cond("c", "SSF", log), Act("a", "R", log)
    t = Tree(ReactiveSequence("rs", [c, a]))
    assert run(t, 3) == ["RUNNING", "RUNNING", "FAILURE"]
    assert log == ["c=S", "a.start=RUNNING", "c=S", "a.running=RUNNING", "c=F", "a.halt"]


def test_reactive_sequence_halts_other_running_child() -> None:
    log: list[str] = []
    a, b = Act("a", ["S", "R"], log), Act("b", "R", log)
    t = Tree(ReactiveSequence("rs", [a, b]))
    run(t, 2)
    # tick 1: a SUCCESS, b RUNNING; tick 2: a restarted (was reset), RUNNING -> b halted
    assert log == ["a.start=SUCCESS", "b.start=RUNNING", "a.start=RUNNING", "b.halt"]


def test_reactive_sequence_optional_single_running_child_check() -> None:
    log: list[str] = []
    a, b = Act("a", ["S", "R"], log), Act("b", "R", log)
    t = Tree(ReactiveSequence("rs", [a, b]))
    ReactiveSequence.throw_if_multiple_running = True
    try:
        t.tick_once()
        with pytest.raises(LogicError):
            t.tick_once()
    finally:
        ReactiveSequence.throw_if_multiple_running = False


def test_reactive_fallback() -> None:
    log: list[str] = []
    c, a = Cond("c", "FFS", log), Act("a", "R", log)
    t = Tree(ReactiveFallback("rf", [c, a]))
    assert run(t, 3) == ["RUNNING", "RUNNING", "SUCCESS"]
    assert log[-2:] == ["c=S", "a.halt"]


@pytest.mark.parametrize(
    ("succ", "fail", "scripts", "expected"),
    [
        (-1, 1, ["S", "RS", "RRS"], ["RUNNING", "RUNNING", "SUCCESS"]),  # all must succeed
        (1, 1, ["RS", "RRS", "RRR"], ["RUNNING", "SUCCESS"]),
        (1, -1, ["F", "RF", "RS"], ["RUNNING", "SUCCESS"]),  # fail only if all fail
        (-1, 1, ["S", "F", "R"], ["FAILURE"]),
        (3, 2, ["F", "S", "RF"], ["FAILURE"]),  # can no longer reach 3 successes
    ],
)
def test_parallel_thresholds(succ: int, fail: int, scripts: list[str], expected: list[str]) -> None:
    log: list[str] = []
    kids = [Act(f"a{i}", s, log) for i, s in enumerate(scripts)]
    t = Tree(Parallel("p", kids, {"success_count": succ, "failure_count": fail}))
    assert run(t, len(expected)) == expected
    assert all(k.status == 0 for k in kids)  # completion resets (and halts) all children


def test_parallel_does_not_retick_completed_children_and_checks_threshold_range() -> None:
    log: list[str] = []
    a, b = Act("a", "S", log), Act("b", "RRS", log)
    t = Tree(Parallel("p", [a, b], {"success_count": 2, "failure_count": 1}))
    run(t, 3)
    assert log.count("a.start=SUCCESS") == 1
    with pytest.raises(LogicError):
        Tree(Parallel("p", [Act("x", "S", log)], {"success_count": 3})).tick_once()


def test_if_then_else_does_not_reevaluate_condition_while_branch_runs() -> None:
    log: list[str] = []
    c, th, el = Cond("c", "SF", log), Act("then", "RS", log), Act("else", "S", log)
    t = Tree(IfThenElse("ite", [c, th, el]))
    assert run(t, 3) == ["RUNNING", "SUCCESS", "SUCCESS"]
    assert log == ["c=S", "then.start=RUNNING", "then.running=SUCCESS", "c=F", "else.start=SUCCESS"]
    assert run(Tree(IfThenElse("i2", [Cond("c", "F", log), Act("x", "S", log)])), 1) == ["FAILURE"]


def test_while_do_else_is_reactive_and_halts_other_branch() -> None:
    log: list[str] = []
    c, do, el = Cond("c", "SF", log), Act("do", "R", log), Act("else", "R", log)
    t = Tree(WhileDoElse("wde", [c, do, el]))
    assert run(t, 2) == ["RUNNING", "RUNNING"]
    assert log == ["c=S", "do.start=RUNNING", "c=F", "do.halt", "else.start=RUNNING"]


def test_child_count_checked() -> None:
    log: list[str] = []
    with pytest.raises(LogicError):
        Tree(IfThenElse("bad", [Cond("c", "S", log)])).tick_once()


def test_halt_resets_everything_to_idle() -> None:
    log: list[str] = []
    a = Act("a", "R", log)
    seq = Sequence("s", [Cond("c", "S", log), a])
    t = Tree(seq)
    t.tick_once()
    assert a.status == Status.RUNNING
    t.halt()
    assert log[-1] == "a.halt"
    assert all(n.status == 0 for n in t.nodes())
    t.tick_once()
    assert log[-2:] == ["c=S", "a.start=RUNNING"]  # restarted from the first child
