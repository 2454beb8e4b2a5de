"""Tick cost of the paper's depth-5 insertion tree: skillspec vs py_trees vs BT.CPP.

Tree (root Sequence at depth 1, depth 5):

    Sequence[Approach, Contact,
             ReactiveFallback[Inserted,
                              ReactiveSequence[ReactiveFallback[Aligned, Wiggle], Push]]]

This is the shipped skills/insertion_bt.yaml (the inner ReactiveFallback re-checks Aligned every tick).

Leaves are scripted Python callables, identical in every engine (each returns that engine's
native status values; BT.CPP calls them through pybind11): Approach/Contact succeed
on start, Inserted is always false, Aligned alternates false/true per call, Wiggle runs for
one tick then succeeds, Push keeps running. Because Aligned is re-checked on every tick, the
steady state keeps switching between Wiggle and Push, each start halting the other: the
reactive switching the insertion skill relies on. Every engine ticks the same scripts and the
benchmark checks that the leaf-event logs agree before timing.

Usage: python benchmarks/bt_tick.py [--ticks N] [--repeats R]
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from collections.abc import Callable
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

XML = """
<root BTCPP_format="4">
  <BehaviorTree ID="Insertion">
    <Sequence>
      <Approach/>
      <Contact/>
      <ReactiveFallback>
        <Inserted/>
        <ReactiveSequence>
          <ReactiveFallback>
            <Aligned/>
            <Wiggle/>
          </ReactiveFallback>
          <Push/>
        </ReactiveSequence>
      </ReactiveFallback>
    </Sequence>
  </BehaviorTree>
</root>
"""


class Script:
    """Leaf scripts returning engine-native status values; optionally logs leaf events."""

    def __init__(self, running: object, success: object, true: object, false: object,
                 log: list[str] | None = None) -> None:
        self.R = running
        self.S = success
        self.T = true  # what a condition returns when it holds (engine-native)
        self.F = false
        self.aligned_calls = 0
        self.log = log

    def _ev(self, e: str) -> None:
        if self.log is not None:
            self.log.append(e)

    # conditions
    def inserted(self, _node: object = None) -> object:
        self._ev("Inserted")
        return self.F

    def aligned(self, _node: object = None) -> object:
        self.aligned_calls += 1
        self._ev("Aligned")
        return self.F if self.aligned_calls & 1 else self.T

    # stateful actions
    def approach_start(self, _node: object = None) -> object:
        self._ev("Approach.start")
        return self.S

    def contact_start(self, _node: object = None) -> object:
        self._ev("Contact.start")
        return self.S

    def done_running(self, _node: object = None) -> object:
        return self.S

    def wiggle_start(self, _node: object = None) -> object:
        self._ev("Wiggle.start")
        return self.R

    def wiggle_running(self, _node: object = None) -> object:
        self._ev("Wiggle.running")
        return self.S

    def wiggle_halted(self, _node: object = None) -> None:
        self._ev("Wiggle.halt")

    def push_start(self, _node: object = None) -> object:
        self._ev("Push.start")
        return self.R

    def push_running(self, _node: object = None) -> object:
        self._ev("Push.running")
        return self.R

    def push_halted(self, _node: object = None) -> None:
        self._ev("Push.halt")


def register_leaves(script: Script, condition: Callable[..., object], stateful: Callable[..., object]) -> None:
    """Register the six leaves with a factory's ``condition(id, fn)`` and
    ``stateful(id, on_start, on_running, on_halted)`` (skillspec and BT.CPP alike)."""
    stateful("Approach", script.approach_start, script.done_running, None)
    stateful("Contact", script.contact_start, script.done_running, None)
    condition("Inserted", script.inserted)
    condition("Aligned", script.aligned)
    stateful("Wiggle", script.wiggle_start, script.wiggle_running, script.wiggle_halted)
    stateful("Push", script.push_start, script.push_running, script.push_halted)


# -- engines: each returns a zero-argument tick callable -----------------------------------------
def make_skillspec(script: Script) -> Callable[[], object]:
    from skillspec.runtime import Tree, builtin_factory

    f = builtin_factory()
    register_leaves(script, f.register_simple_condition, f.register_stateful_action)

    def leaf(t: str) -> tuple:
        return (t, t, {}, [])

    desc = ("Sequence", "root", {}, [
        leaf("Approach"), leaf("Contact"),
        ("ReactiveFallback", "rf", {}, [
            leaf("Inserted"),
            ("ReactiveSequence", "rs", {}, [
                ("ReactiveFallback", "fb", {}, [leaf("Aligned"), leaf("Wiggle")]),
                leaf("Push")])])])
    tree = Tree(f.build(desc))
    assert tree.depth() == 5
    return tree.tick_once


def make_btcpp(script: Script) -> Callable[[], object]:
    import behaviortreepy as btp

    f = btp.BehaviorTreeFactory()
    register_leaves(script, f.register_simple_condition, f.register_simple_stateful_action)
    tree = f.create_tree_from_text(XML)
    make_btcpp.keepalive = (f, tree)  # type: ignore[attr-defined]
    return tree.tick_exactly_once


def make_py_trees(script: Script) -> Callable[[], object]:
    import py_trees
    from py_trees.common import Status as PS

    class Cond(py_trees.behaviour.Behaviour):
        def __init__(self, name: str, fn: Callable[[], PS]) -> None:
            super().__init__(name)
            self.fn = fn

        def update(self) -> PS:
            return self.fn()

    class Stateful(py_trees.behaviour.Behaviour):
        """BT.CPP StatefulActionNode semantics on py_trees hooks."""

        def __init__(self, name: str, start: Callable, running: Callable, halted: Callable | None) -> None:
            super().__init__(name)
            self.start, self.running, self.halted = start, running, halted
            self.started = False

        def initialise(self) -> None:
            self.started = False

        def update(self) -> PS:
            if not self.started:
                self.started = True
                return self.start()
            return self.running()

        def terminate(self, new_status: PS) -> None:
            if new_status == PS.INVALID and self.halted is not None:
                self.halted()

    seq = py_trees.composites.Sequence("root", memory=True, children=[
        Stateful("Approach", script.approach_start, script.done_running, None),
        Stateful("Contact", script.contact_start, script.done_running, None),
        py_trees.composites.Selector("rf", memory=False, children=[
            Cond("Inserted", script.inserted),
            py_trees.composites.Sequence("rs", memory=False, children=[
                py_trees.composites.Selector("fb", memory=False, children=[
                    Cond("Aligned", script.aligned),
                    Stateful("Wiggle", script.wiggle_start, script.wiggle_running, script.wiggle_halted)]),
                Stateful("Push", script.push_start, script.push_running, script.push_halted)])])])
    tree = py_trees.trees.BehaviourTree(seq)
    tree.setup()
    return tree.tick


def _status_values(engine: str) -> tuple[object, object, object, object]:
    """(RUNNING, SUCCESS, condition-true, condition-false) in each engine's native form."""
    if engine.startswith("skillspec"):
        from skillspec.runtime import Status
        return Status.RUNNING, Status.SUCCESS, True, False  # bool is the documented fast path
    if engine == "btcpp":
        import behaviortreepy as btp
        S = btp.NodeStatus
        return S.RUNNING, S.SUCCESS, S.SUCCESS, S.FAILURE
    from py_trees.common import Status as PS
    return PS.RUNNING, PS.SUCCESS, PS.SUCCESS, PS.FAILURE


def make_skillspec_traced(script: Script) -> Callable[[], object]:
    tick = make_skillspec(script)
    tick.__self__.enable_tracing()  # type: ignore[attr-defined]  # records every node tick
    return tick


ENGINES = {"skillspec": make_skillspec, "btcpp": make_btcpp, "py_trees": make_py_trees}


def event_log(engine: str, ticks: int = 12) -> list[str]:
    """Leaf events of the first ``ticks`` ticks (to check the engines agree)."""
    log: list[str] = []
    tick = ENGINES[engine](Script(*_status_values(engine), log=log))
    for i in range(ticks):
        log.append(f"-- tick {i}")
        tick()
    return log


def time_engine(engine: str, ticks: int, repeats: int) -> float:
    """Best-of-``repeats`` mean us/tick over ``ticks`` steady-state ticks."""
    results = []
    make = make_skillspec_traced if engine == "skillspec+trace" else ENGINES[engine]
    for _ in range(repeats):
        tick = make(Script(*_status_values(engine)))
        for _ in range(30):  # reach the steady state
            tick()
        t0 = time.perf_counter()
        for _ in range(ticks):
            tick()
        results.append((time.perf_counter() - t0) / ticks * 1e6)
    return min(results), statistics.median(results)  # type: ignore[return-value]


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--ticks", type=int, default=100_000)
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args(argv)

    logs = {e: event_log(e) for e in ENGINES}
    for e in ("btcpp", "py_trees"):
        if logs[e] != logs["skillspec"]:
            print(f"WARNING: leaf event log of {e} differs from skillspec", file=sys.stderr)
    print(f"leaf event logs agree: skillspec==btcpp: {logs['skillspec'] == logs['btcpp']}, "
          f"skillspec==py_trees: {logs['skillspec'] == logs['py_trees']}")

    res = {e: time_engine(e, args.ticks if e != "py_trees" else max(args.ticks // 5, 1000), args.repeats)
           for e in ENGINES}
    res["skillspec+trace"] = time_engine("skillspec+trace", max(args.ticks // 5, 1000), args.repeats)
    print(f"{'engine':16s} {'best us/tick':>12s} {'median':>8s}")
    for e, (best, med) in res.items():
        print(f"{e:16s} {best:12.3f} {med:8.3f}")
    s = res["skillspec"][0]
    print(f"btcpp/skillspec   = {res['btcpp'][0] / s:.2f}x  (>= 1.0 means skillspec at or below BT.CPP)")
    print(f"py_trees/skillspec = {res['py_trees'][0] / s:.2f}x  (target >= 10x)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
