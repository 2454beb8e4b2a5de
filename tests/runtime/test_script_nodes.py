"""Unit tests of the scripting built-ins not covered by the BT.CPP differential test, and of the
scripting attributes through the XML/YAML readers, the checker, the compiler and convert --to xml."""

from __future__ import annotations

from pathlib import Path

import pytest

from skillspec.io.errors import SpecErrors
from skillspec.runtime import PortError, Status, Tree, builtin_factory
from skillspec.runtime.blackboard import Blackboard
from skillspec.runtime.scripting import Environment, ScriptError, parse_script


def _run(desc: tuple, ticks: int = 20) -> tuple[list[int], Blackboard]:
    tree = Tree(builtin_factory().build(desc))
    out = []
    for _ in range(ticks):
        s = tree.tick_once()
        out.append(int(s))
        if s != Status.RUNNING:
            break
    return out, tree.blackboard


def test_script_language_values() -> None:
    bb = Blackboard()
    parse_script("a := 1; b := a + 1; c := 'x' .. a; d := (a == 1) ? 'y' : 'n'; e := 0x10 | 1")(Environment(bb, {}))
    assert (bb.get("a"), bb.get("b"), bb.get("c"), bb.get("d"), bb.get("e")) == (1, 2.0, "x1", "y", 17.0)
    with pytest.raises(ScriptError, match="parentheses"):
        parse_script("a || b && c")
    with pytest.raises(ScriptError, match="position 8"):
        parse_script("x := 1 +")
    with pytest.raises(ScriptError, match="doesn't exist"):
        parse_script("y = 1")(Environment(bb, {}))


def test_try_catch_runs_catch_child_and_fails() -> None:
    desc = ("TryCatch", "t", {}, [("Script", "a", {"code": "x := 1"}, []), ("AlwaysFailure", "f", {}, []),
                                  ("Script", "c", {"code": "caught := x"}, [])])
    statuses, bb = _run(desc)
    assert statuses == [3] and bb.get("caught") == 1


def test_sequence_star_is_sequence_with_memory_and_loops_pop_values() -> None:
    desc = ("SequenceStar", "s", {}, [("Script", "i", {"code": "sum := 0"}, []),
                                       ("LoopInt", "l", {"queue": "1;2;3", "value": "{v}"},
                                        [("Script", "a", {"code": "sum += v"}, [])])])
    statuses, bb = _run(desc)
    assert statuses[-1] == 2 and bb.get("sum") == 6


def test_sleep_uses_simulated_time_and_typed_key_errors_are_located() -> None:
    statuses, _ = _run(("Sleep", "z", {"msec": 3}, []))
    assert statuses == [1, 1, 1, 2]
    with pytest.raises(PortError, match="port 'num_cycles' expects int, but blackboard entry 'n' holds 2.5"):
        _run(("Sequence", "s", {}, [("Script", "a", {"code": "n := 2.5"}, []),
                                    ("Repeat", "r", {"num_cycles": "{n}"}, [("AlwaysSuccess", "x", {}, [])])]))
    with pytest.raises(PortError, match="blackboard entry 'm' \\(port 'num_cycles'\\) is not set"):
        _run(("Repeat", "r", {"num_cycles": "{m}"}, [("AlwaysSuccess", "x", {}, [])]))


def test_conditions_cost_nothing_when_absent() -> None:
    f = builtin_factory()
    plain = f.create_node("AlwaysSuccess", "a")
    cond = f.create_node("AlwaysSuccess", "b", {"_skipIf": "true"})
    assert type(plain).execute_tick is not type(cond).execute_tick
    assert type(plain).__name__ == type(cond).__name__ == "AlwaysSuccess"


XML = """<root BTCPP_format="4">
  <BehaviorTree>
    <Sequence>
      <Script code="x := 0"/>
      <Repeat num_cycles="3" _onSuccess="done := x">
        <Script code="x += 1" _skipIf="x &gt; 5"/>
      </Repeat>
      <ScriptCondition code="x == 3"/>
    </Sequence>
  </BehaviorTree>
  <TreeNodesModel><Action ID="Script"><input_port name="code"/></Action></TreeNodesModel>
</root>
"""


def test_xml_with_scripts_loads_compiles_and_converts_for_btcpp(tmp_path: Path) -> None:
    from skillspec.compiler import compile_skill, load_skill
    from skillspec.io.xml_writer import skill_to_xml

    path = tmp_path / "s.xml"
    path.write_text(XML)
    skill = load_skill(path)
    tree = compile_skill(skill, None, lambda leaf: None)
    assert tree.tick_while_running() == Status.SUCCESS and tree.blackboard.get("done") == 3
    btp = pytest.importorskip("behaviortreepy")
    bt = btp.BehaviorTreeFactory().create_tree_from_text(skill_to_xml(skill))
    assert bt.tick_while_running() == btp.NodeStatus.SUCCESS
    assert bt.root_blackboard().get_int("done") == 3


def test_bad_scripts_are_located_errors(tmp_path: Path) -> None:
    from skillspec.compiler import load_skill

    path = tmp_path / "bad.xml"
    path.write_text(XML.replace('_skipIf="x &gt; 5"', '_skipIff="x &gt; 5"').replace('code="x == 3"', 'code="x =="'))
    with pytest.raises(SpecErrors) as exc:
        load_skill(path)
    text = str(exc.value)
    assert "bad.xml:6:" in text and "did you mean '_skipIf'" in text
    assert "bad.xml:8:" in text and "expected an operand" in text
    yaml = tmp_path / "bad.yaml"
    yaml.write_text("name: y\ntree:\n  Sequence:\n    - Script: {code: 'a := 1', _while: 'a ||'}\n")
    with pytest.raises(SpecErrors, match="bad.yaml:4:.*_while"):
        load_skill(yaml)


def test_blackboard_key_on_a_primitive_port_resolves_at_tick_time(tmp_path: Path) -> None:
    """``{key}`` on a typed leaf port (Contact.speed: float) is validated when the action starts."""
    from skillspec.compiler import compile_skill, load_skill

    path = tmp_path / "k.yaml"
    path.write_text("name: k\ntree:\n  Sequence:\n    - Script: {code: \"v := '0.02'\"}\n"
                    "    - Contact: {speed: '{v}', force_threshold: 3.0}\n")
    skill = load_skill(path)  # was: "Input should be a valid number"
    seen = []

    def bind(leaf):  # a scripted action recording the validated args it was bound with
        return (lambda n: seen.append(leaf.args.speed) or Status.SUCCESS, lambda n: Status.SUCCESS, None)

    tree = compile_skill(skill, None, bind)
    assert tree.tick_once() == Status.SUCCESS and seen == [0.02]
    path.write_text(path.read_text().replace("v := '0.02'", "v := 'fast'"))
    tree = compile_skill(load_skill(path), None, bind)
    with pytest.raises(PortError, match="port 'speed' expects float, but blackboard entry 'v' holds 'fast'"):
        tree.tick_once()
    path.write_text(path.read_text().replace("v := 'fast'", "w := 1"))
    # nothing writes 'v' at all: known statically, so validation refuses it (issue 9, class 3)
    with pytest.raises(SpecErrors, match="port 'speed' of Contact reads blackboard key 'v', which nothing"):
        load_skill(path)
    path.write_text(path.read_text().replace("w := 1", "v := -5"))
    tree = compile_skill(load_skill(path), None, bind)
    with pytest.raises(PortError, match="port 'speed' from blackboard entry 'v' = -5.0"):
        tree.tick_once()


def test_scripted_document_validates_against_the_xsd(tmp_path: Path) -> None:
    from lxml import etree

    xsd = etree.XMLSchema(etree.parse(str(Path(__file__).resolve().parents[2] / "schemas" / "skill.xsd")))
    assert xsd.validate(etree.fromstring(XML.encode())), xsd.error_log.last_error


def _leaf(status: str) -> tuple:
    return ("AlwaysSuccess" if status == "S" else "AlwaysFailure", status, {}, [])


def test_parallel_all_counts_failures_against_max_failures() -> None:
    kids = [_leaf("S"), _leaf("F"), _leaf("F")]
    assert _run(("ParallelAll", "p", {"max_failures": 2}, kids))[0] == [3]
    assert _run(("ParallelAll", "p", {"max_failures": 3}, kids))[0] == [2]
    assert _run(("ParallelAll", "p", {"max_failures": -1}, kids))[0] == [2]  # -1: all 3 must fail


def test_switch_picks_the_matching_case_else_the_default_and_knows_enums() -> None:
    def switch(variable: str) -> tuple:
        return ("Switch3", "s", {"variable": variable, "case_1": "1", "case_2": "RED", "case_3": "2.5"},
                [("Script", "a", {"code": "r := 1"}, []), ("Script", "b", {"code": "r := 2"}, []),
                 ("Script", "c", {"code": "r := 3"}, []), ("Script", "d", {"code": "r := 0"}, [])])

    f = builtin_factory()
    f.register_scripting_enum("RED", 7)
    for variable, want in (("1", 1), ("7", 2), ("RED", 2), ("2.50", 3), ("x", 0), ("2", 0)):
        tree = Tree(f.build(switch(variable)))
        tree.tick_once()
        assert tree.blackboard.get("r") == want, variable
    tree = Tree(f.build(("ScriptCondition", "c", {"code": "RED == 7"}, [])))
    assert tree.tick_once() == Status.SUCCESS


def test_async_fallback_yields_and_wait_value_update_waits() -> None:
    statuses, _ = _run(("AsyncFallback", "f", {}, [_leaf("F"), _leaf("F"), _leaf("S")]))
    assert statuses == [1, 1, 2]
    desc = ("Sequence", "s", {}, [("Script", "i", {"code": "n := 0"}, []),
                                  ("WaitValueUpdate", "w", {"entry": "{m}"}, [("Script", "x", {"code": "n += 1"}, [])])])
    tree = Tree(builtin_factory().build(desc))
    assert [tree.tick_once() for _ in range(3)] == [Status.RUNNING] * 3  # m never written
    tree.blackboard.set("m", 1)
    assert tree.tick_once() == Status.SUCCESS and tree.blackboard.get("n") == 1


def test_try_catch_on_halt_and_unset_blackboard() -> None:
    f = builtin_factory()
    f.register_stateful_action("Busy", lambda n: Status.RUNNING, lambda n: Status.RUNNING)
    desc = ("TryCatch", "t", {"catch_on_halt": True},
            [("Busy", "b", {}, []), ("Script", "c", {"code": "cleanup := 1"}, [])])
    tree = Tree(f.build(desc))
    assert tree.tick_once() == Status.RUNNING
    tree.halt()
    assert tree.blackboard.get("cleanup") == 1
    statuses, bb = _run(("Sequence", "s", {}, [("Script", "a", {"code": "k := 1"}, []),
                                               ("UnsetBlackboard", "u", {"key": "k"}, [])]))
    assert statuses == [2] and "k" not in bb


def test_while_halts_a_running_node_and_runs_on_halted() -> None:
    f = builtin_factory()
    f.register_stateful_action("Busy", lambda n: Status.RUNNING, lambda n: Status.RUNNING)
    desc = ("Sequence", "s", {}, [("Script", "i", {"code": "go := true; halted := 0"}, []),
                                  ("Busy", "b", {"_while": "go", "_onHalted": "halted += 1"}, [])])
    tree = Tree(f.build(desc))
    assert tree.tick_once() == Status.RUNNING
    tree.blackboard.set("go", 0)
    assert tree.tick_once() == Status.SUCCESS  # _while false: halted, SKIPPED; the Sequence succeeds
    assert tree.blackboard.get("halted") == 1


YAML = """name: scripted
tree:
  Sequence:
    - Script: {code: "x := 0; s := 'a'"}
    - ParallelAll:
        max_failures: 1
        children:
          - LoopInt: {queue: [1, 2, 3], value: "{v}", child: {Script: {code: "x += v"}}}  # XML: "1;2;3"
          - Script: {code: "s := s .. 'b'", _post: "p := 1"}
    - Switch2:
        variable: "{x}"
        case_1: "6"
        case_2: "7"
        children: [{Script: {code: "hit := 1"}}, AlwaysFailure, AlwaysFailure]
    - Precondition: {if: "hit == 1", else: FAILURE, child: {Script: {code: "done := x", _skipIf: "x > 10"}}}
"""


def test_yaml_skill_with_new_nodes_exports_xml_that_btcpp_ticks_the_same(tmp_path: Path) -> None:
    from skillspec.compiler import compile_skill, load_skill
    from skillspec.io.xml_writer import skill_to_xml

    path = tmp_path / "scripted.yaml"
    path.write_text(YAML)
    skill = load_skill(path)
    tree = compile_skill(skill, None, lambda leaf: None)
    ours = [tree.tick_once().name for _ in range(6)]
    btp = pytest.importorskip("behaviortreepy")
    bt = btp.BehaviorTreeFactory().create_tree_from_text(skill_to_xml(skill))
    theirs = [bt.tick_exactly_once().name for _ in range(6)]
    assert ours == theirs and "SUCCESS" in ours
    bb = bt.root_blackboard()
    from skillspec.runtime.scripting import _to_text

    mine = {k: _to_text(tree.blackboard.get(k)) for k in tree.blackboard.keys()}
    assert mine == {k: bb.get_string(k) for k in bb.get_keys()}
    assert {"hit", "done", "p"} <= set(mine)


def test_new_nodes_are_writers_in_the_blackboard_key_analysis(tmp_path: Path) -> None:
    """Script assignments, pre/post-condition scripts, SetBlackboard and LoopInt's value feed the
    static check of the rel-valid work: a key read after them is not reported as never written."""
    from skillspec.compiler import load_skill

    path = tmp_path / "w.yaml"
    path.write_text("name: w\ntree:\n  Sequence:\n"
                    "    - Script: {code: \"a := 1\", _post: \"c := 2\"}\n"
                    "    - SetBlackboard: {value: '3', output_key: k}\n"
                    "    - LoopInt: {queue: '1;2', value: '{v}', child: {Repeat: {num_cycles: '{v}', child: AlwaysSuccess}}}\n"
                    "    - Repeat: {num_cycles: '{a}', child: AlwaysSuccess}\n"
                    "    - Repeat: {num_cycles: '{c}', child: AlwaysSuccess}\n"
                    "    - Repeat: {num_cycles: '{k}', child: AlwaysSuccess}\n")
    load_skill(path)  # no "nothing writes" error
    path.write_text(path.read_text().replace("'{k}'", "'{never}'"))
    with pytest.raises(SpecErrors, match="reads blackboard key 'never', which nothing in the main tree writes"):
        load_skill(path)
