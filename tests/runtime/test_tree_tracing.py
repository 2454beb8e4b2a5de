"""Tree surface, the insertion tree's depth, and tracing."""

from __future__ import annotations

from skillspec.runtime import Status, Tree, builtin_factory


def _insertion_tree(aligned: list[bool]) -> Tree:
    f = builtin_factory()
    f.register_stateful_action("Approach", lambda n: Status.SUCCESS, lambda n: Status.SUCCESS)
    f.register_stateful_action("Contact", lambda n: Status.SUCCESS, lambda n: Status.SUCCESS)
    f.register_simple_condition("Inserted", lambda n: False)
    f.register_simple_condition("Aligned", lambda n: aligned[0])
    f.register_stateful_action("Wiggle", lambda n: Status.RUNNING, lambda n: Status.RUNNING)
    f.register_stateful_action("Push", lambda n: Status.RUNNING, lambda n: Status.RUNNING)

    def leaf(t: str) -> tuple:
        return (t, t, {}, [])
    return Tree(f.build(("Sequence", "root", {}, [
        leaf("Approach"), leaf("Contact"),
        ("ReactiveFallback", "rf", {}, [leaf("Inserted"), ("ReactiveSequence", "rs", {}, [
            ("Fallback", "fb", {}, [leaf("Aligned"), leaf("Wiggle")]), leaf("Push")])])])))


def test_insertion_tree_depth_is_five() -> None:
    tree = _insertion_tree([False])
    assert tree.depth() == 5
    assert len(tree.nodes()) == 10
    assert tree.node("Push").path == "root/rf/rs/Push"


def test_tracing_records_every_tick_and_can_be_disabled() -> None:
    aligned = [True]
    tree = _insertion_tree(aligned)
    tracer = tree.enable_tracing()
    assert tree.tick_once() == Status.RUNNING
    events = list(tracer.events())
    assert [(e.path, e.status) for e in events] == [
        ("root/Approach", Status.SUCCESS), ("root/Contact", Status.SUCCESS),
        ("root/rf/Inserted", Status.FAILURE), ("root/rf/rs/fb/Aligned", Status.SUCCESS),
        ("root/rf/rs/fb", Status.SUCCESS), ("root/rf/rs/Push", Status.RUNNING),
        ("root/rf/rs", Status.RUNNING), ("root/rf", Status.RUNNING), ("root", Status.RUNNING)]
    tree.tick_once()
    assert set(tracer.ticks()) == {0, 1}
    assert "root/rf/rs/Push" in tracer.format()
    tree.disable_tracing()
    n = len(tracer.records)
    tree.tick_once()
    assert len(tracer.records) == n
    # the fast path is restored: cached child callables are plain bound methods again
    assert all(getattr(c, "__self__", None) is not None for c in tree.root._ct)  # type: ignore[attr-defined]


def test_tracing_sink_and_limit() -> None:
    tree = _insertion_tree([False])
    got: list[tuple[int, str, int]] = []
    tracer = tree.enable_tracing(sink=lambda t, node, s: got.append((t, node.name, s)), max_records=3)
    tree.tick_once()
    assert len(tracer.records) == 3 and len(got) == 9


def test_tree_clock_advances_and_pretty() -> None:
    tree = _insertion_tree([False])
    for _ in range(10):
        tree.tick_once()
    assert abs(tree.clock() - 0.010) < 1e-12 and tree.tick_count == 10
    assert tree.pretty().splitlines()[0] == "Sequence 'root'"
