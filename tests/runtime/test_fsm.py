"""FSM engine: states are leaf nodes, transitions guarded by condition nodes."""

from __future__ import annotations

import pytest

from skillspec.runtime import ON_DONE, ON_FAILURE, ON_SUCCESS, Fsm, SimpleConditionNode, Status, Timeout, Tree

from .helpers import Act, Cond, run


def _legacy_fsm(log: list[str], inserted_after: int) -> tuple[Fsm, dict[str, Act]]:
    """Approach -> Contact -> Wiggle until inserted (the paper's FSM baseline shape)."""
    calls = {"n": 0}

    def inserted(_node: object) -> bool:
        calls["n"] += 1
        return calls["n"] > inserted_after

    acts = {"approach": Act("approach", "RS", log), "contact": Act("contact", "RRS", log),
            "wiggle": Act("wiggle", "R", log)}
    fsm = Fsm(
        states={"Approach": acts["approach"], "Contact": acts["contact"], "Wiggle": acts["wiggle"]},
        transitions=[
            ("Approach", ON_SUCCESS, "Contact"),
            ("Approach", ON_FAILURE, "Failed"),
            ("Contact", ON_SUCCESS, "Wiggle"),
            ("Wiggle", SimpleConditionNode(inserted, "Inserted"), "Done"),
        ],
        initial="Approach",
        terminal={"Done": Status.SUCCESS, "Failed": Status.FAILURE},
    )
    return fsm, acts


def test_fsm_runs_through_states_and_halts_active_action_on_transition() -> None:
    log: list[str] = []
    fsm, _ = _legacy_fsm(log, inserted_after=3)
    statuses = run(fsm, 10)
    assert statuses[-1] == "SUCCESS" and statuses.count("SUCCESS") == len(statuses) - statuses.index("SUCCESS")
    assert [h[1:] for h in fsm.history] == [("Approach", "Contact"), ("Contact", "Wiggle"), ("Wiggle", "Done")]
    assert log[:5] == ["approach.start=RUNNING", "approach.running=SUCCESS", "contact.start=RUNNING",
                       "contact.running=RUNNING", "contact.running=SUCCESS"]
    assert log[-1] == "wiggle.halt"  # leaving Wiggle halts it


def test_fsm_guard_checked_before_action_each_tick() -> None:
    log: list[str] = []
    guard = Cond("g", "FS", log)
    a = Act("a", "R", log)
    fsm = Fsm({"A": a}, [("A", guard, "End")], "A", {"End": Status.FAILURE})
    assert run(fsm, 3) == ["RUNNING", "FAILURE", "FAILURE"]
    assert log == ["g=F", "a.start=RUNNING", "g=S", "a.halt"]


def test_fsm_completed_action_not_reticked_and_on_done() -> None:
    log: list[str] = []
    a = Act("a", "F", log)
    fsm = Fsm({"A": a, "B": Act("b", "S", log)}, [("A", ON_DONE, "B"), ("B", ON_SUCCESS, "End")],
              "A", {"End": Status.SUCCESS})
    assert run(fsm, 3) == ["RUNNING", "RUNNING", "SUCCESS"]
    assert log == ["a.start=FAILURE", "b.start=SUCCESS"]


def test_fsm_tracing_halt_and_validation() -> None:
    log: list[str] = []
    fsm, acts = _legacy_fsm(log, inserted_after=100)
    tracer = fsm.enable_tracing()
    run(fsm, 8)
    paths = {e.path for e in tracer.events()}
    assert "Approach/approach" in paths and "Wiggle->Done/Inserted" in paths
    assert fsm.active == "Wiggle"
    fsm.halt()
    assert fsm.active == "Approach" and acts["wiggle"].status == 0 and log[-1] == "wiggle.halt"
    with pytest.raises(ValueError):
        Fsm({"A": None}, [("A", ON_SUCCESS, "Nowhere")], "A", {})
    with pytest.raises(ValueError):
        Fsm({"A": None}, [], "A", {"A": Status.RUNNING})


def test_fsm_and_tree_share_leaf_nodes_and_clocked_guards() -> None:
    log: list[str] = []
    # a Timeout-wrapped action as a state: the FSM hands it its (simulated) clock
    wig = Timeout("t", Act("w", "R", log), {"msec": 3})
    fsm = Fsm({"W": wig}, [("W", ON_FAILURE, "Fail")], "W", {"Fail": Status.FAILURE})
    assert run(fsm, 6) == ["RUNNING"] * 4 + ["FAILURE"] * 2
    # the same leaf class drives a Tree
    assert run(Tree(Act("x", "RS", log)), 2) == ["RUNNING", "SUCCESS"]
