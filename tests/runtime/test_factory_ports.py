"""Blackboard, ports, manifests, factory and SubTree remapping."""

from __future__ import annotations

import xml.etree.ElementTree as ET

import pytest

from skillspec.runtime import (
    BUILTIN_TYPES,
    Blackboard,
    LogicError,
    NodeKind,
    PortError,
    PortSpec,
    Status,
    Tree,
    builtin_factory,
    input_port,
    output_port,
    subtree_blackboard,
    tree_nodes_model_xml,
)
from skillspec.runtime.ports import PortDirection, blackboard_key, convert_from_string


def test_blackboard_remapping_and_autoremap() -> None:
    root = Blackboard()
    root.set("a", 1)
    root.set("b", 2)
    child = subtree_blackboard(root, {"x": "{a}", "lit": "7"})
    assert child.get("x") == 1 and child.get("lit") == "7"
    assert "b" not in child  # no autoremap
    child.set("x", 10)
    assert root.get("a") == 10
    child.set("local", 3)
    assert "local" not in root
    auto = subtree_blackboard(root, {"_autoremap": True})
    assert auto.get("b") == 2
    auto.set("new", 5)
    assert root.get("new") == 5
    auto.set("_private", 1)  # private keys are never autoremapped
    assert "_private" not in root
    assert auto.get("@a") == 10
    with pytest.raises(KeyError):
        child.get("missing")


def test_ports_literal_reference_default_and_conversion() -> None:
    f = builtin_factory()
    seen: dict[str, object] = {}

    def cond(node: object) -> bool:
        seen["k"] = node.get_input("k")  # type: ignore[attr-defined]
        seen["v"] = node.get_input("v")  # type: ignore[attr-defined]
        node.set_output("out", 42)  # type: ignore[attr-defined]
        return True

    f.register_simple_condition("C", cond, ports=[
        input_port("k", float, 1.5, "gain"), input_port("v", list, description="vec"),
        output_port("out", int)])
    bb = Blackboard()
    bb.set("vec", "1;2;3")
    node = f.create_node("C", "c", {"v": "{vec}", "out": "{result}"}, blackboard=bb)
    assert Tree(node).tick_once() == Status.SUCCESS
    assert seen == {"k": 1.5, "v": [1.0, 2.0, 3.0]} and bb.get("result") == 42
    with pytest.raises(PortError):
        f.create_node("C", "c", {"nope": 1})
    with pytest.raises(PortError):
        f.create_node("C", "c", {"out": "literal"})
    assert f.manifests["C"].ports["k"] == PortSpec("k", PortDirection.INPUT, float, 1.5, "gain")


def test_port_helpers() -> None:
    assert blackboard_key("{abc}") == "abc"
    assert blackboard_key("{=}", "port") == "port"
    assert blackboard_key("abc") is None
    assert convert_from_string("true", bool) is True
    assert convert_from_string("3", int) == 3


def test_builtin_manifests_and_child_counts() -> None:
    f = builtin_factory()
    assert BUILTIN_TYPES <= set(f.manifests)
    assert f.manifests["Parallel"].ports["success_count"].default == -1
    assert f.manifests["IfThenElse"].max_children == 3
    assert f.manifests["Inverter"].kind is NodeKind.DECORATOR
    with pytest.raises(LogicError):
        f.create_node("Inverter", "i", children=[])
    with pytest.raises(KeyError):
        f.create_node("Nope")


def test_tree_nodes_model_xml_is_valid_xml() -> None:
    f = builtin_factory()
    f.register_stateful_action("Wiggle", lambda n: Status.RUNNING, lambda n: Status.RUNNING,
                               ports=[input_port("amplitude", float, 1.0, "N")])
    xml = f.tree_nodes_model_xml()
    root = ET.fromstring(xml)
    assert root.tag == "TreeNodesModel"
    port = root.find("Action/input_port")
    assert port is not None and port.get("name") == "amplitude" and port.get("default") == "1.0"
    ET.fromstring(tree_nodes_model_xml(f.manifests))  # built-ins too


def test_subtree_via_build_with_remapping() -> None:
    f = builtin_factory()
    f.register_simple_condition("Check", lambda n: n.get_input("flag"), ports=[input_port("flag", bool)])
    bb = Blackboard()
    bb.set("door_open", True)
    desc = ("Sequence", "root", {}, [
        ("SubTree", "sub", {"ok": "{door_open}"}, [("Check", "check", {"flag": "{ok}"}, [])])])
    tree = Tree(f.build(desc, bb))
    assert tree.tick_once() == Status.SUCCESS
    bb.set("door_open", False)
    assert tree.tick_once() == Status.FAILURE
    assert tree.depth() == 3
    assert [n.path for n in tree.nodes()] == ["root", "root/sub", "root/sub/check"]


def test_function_leaves() -> None:
    f = builtin_factory()
    calls: list[str] = []
    f.register_simple_action("Do", lambda n: calls.append("do") or Status.SUCCESS)
    f.register_stateful_action("Act", lambda n: Status.RUNNING, lambda n: Status.SUCCESS,
                               lambda n: calls.append("halt"))
    tree = Tree(f.build(("Sequence", "s", {}, [("Do", "d", {}, []), ("Act", "a", {}, [])])))
    assert tree.tick_once() == Status.RUNNING
    tree.halt()
    assert calls == ["do", "halt"]
    f.register_simple_action("Bad", lambda n: Status.RUNNING)
    with pytest.raises(LogicError):
        Tree(f.create_node("Bad")).tick_once()
