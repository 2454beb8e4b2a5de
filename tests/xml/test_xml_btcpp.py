"""The XML form is BehaviorTree.CPP v4: shipped trees and a hand-written BT.CPP document load and tick in
real BT.CPP (behaviortreepy) with the same tick-by-tick statuses and leaf events as skillspec."""

from __future__ import annotations

import random
from pathlib import Path

import pytest
from xml_scripted import leaf_kinds, run_btcpp, run_skillspec

from skillspec.compiler import load_skill
from skillspec.io.xml_writer import skill_to_xml

pytest.importorskip("behaviortreepy")

ROOT = Path(__file__).resolve().parents[2]
SKILLS = ROOT / "skills"
DATA = ROOT / "tests" / "data" / "xml"
TICKS = 40
SHIPPED_TREES = sorted(p for p in SKILLS.glob("*.xml") if not p.name.startswith(("_", ".")))


def _scripts(kinds: dict[str, str], seed: int) -> dict[str, list[str]]:
    rng = random.Random(seed)
    out = {}
    for name, kind in kinds.items():
        values = ["S", "F"] if kind == "condition" else ["S", "F", "R", "R", "R"]
        out[name] = [rng.choice(values) for _ in range(rng.randint(1, 7))]
    return out


def _compare(xml: str, skill, seeds: range) -> None:
    kinds = leaf_kinds(skill)
    for seed in seeds:
        scripts = _scripts(kinds, seed)
        ours = run_skillspec(skill, scripts, TICKS)
        theirs = run_btcpp(xml, kinds, scripts, TICKS)
        assert ours[0] == theirs[0], f"root statuses differ (seed {seed}, scripts {scripts})"
        assert ours[1] == theirs[1], f"leaf events differ (seed {seed}, scripts {scripts})"


def test_there_is_a_shipped_xml_tree() -> None:
    assert SKILLS / "insertion_bt.xml" in SHIPPED_TREES


@pytest.mark.parametrize("path", SHIPPED_TREES, ids=lambda p: p.name)
def test_shipped_xml_ticks_like_btcpp(path: Path) -> None:
    skill = load_skill(path)
    assert skill.tree is not None
    _compare(path.read_text(encoding="utf-8"), skill, range(60))


def test_insertion_scenario_is_identical() -> None:
    """The paper's story: approach, contact, wiggle until aligned, push, lose alignment, inserted."""
    path = SKILLS / "insertion_bt.xml"
    skill = load_skill(path)
    scripts = {"Approach": ["R", "S"], "Contact": ["R", "R", "S"], "Inserted": ["F"] * 9 + ["S"],
               "Aligned": ["F", "F", "S", "S", "F", "S"], "Wiggle": ["R"], "Push": ["R"]}
    ours = run_skillspec(skill, scripts, 16)
    theirs = run_btcpp(path.read_text(encoding="utf-8"), leaf_kinds(skill), scripts, 16)
    assert ours == theirs
    assert "Push.halt" in ours[1] and "SUCCESS" in ours[0]


def test_handwritten_btcpp_subtrees_import_tick_and_export(tmp_path: Path) -> None:
    path = DATA / "btcpp_subtrees.xml"
    skill = load_skill(path)
    assert skill.name == "Main" and set(skill.subtrees) == {"InsertLoop", "AlignThenPush"}
    sub = skill.tree.children[2]
    assert sub.type == "SubTree" and sub.ports == {"ID": "InsertLoop", "attempts": 3}
    inner = skill.subtrees["InsertLoop"].children[1]
    assert inner.ports == {"ID": "AlignThenPush", "tries": "{attempts}", "_autoremap": True}
    _compare(path.read_text(encoding="utf-8"), skill, range(60))
    # export (compact form) loads in BT.CPP, ticks the same, and re-imports to the same model
    exported = skill_to_xml(skill)
    out = tmp_path / "exported.xml"
    out.write_text(exported, encoding="utf-8")
    again = load_skill(out)
    assert again == skill
    _compare(exported, again, range(20))


def test_retry_reads_remapped_attempts_through_two_subtrees() -> None:
    """num_attempts="{tries}" -> tries="{attempts}" -> attempts="3": Wiggle always fails, so Retry gives up
    after 3 attempts (yielding RUNNING between attempts, as BT.CPP v4 does)."""
    path = DATA / "btcpp_subtrees.xml"
    skill = load_skill(path)
    scripts = {"Approach": ["S"], "Contact": ["S"], "Inserted": ["F"], "Aligned": ["F"], "Wiggle": ["F"],
               "Push": ["R"]}
    ours = run_skillspec(skill, scripts, 3)
    theirs = run_btcpp(path.read_text(encoding="utf-8"), leaf_kinds(skill), scripts, 3)
    assert ours == theirs
    assert ours[0] == ["RUNNING", "RUNNING", "FAILURE"] and ours[1].count("Wiggle.start=F") == 3


def test_btcpp_rejects_explicit_leaf_under_reactive_sequence_we_do_not() -> None:
    """BT.CPP 4.8.2 quirk (documented in docs/xml-format.md): ``<Action ID=.../>`` as a direct child of a
    ReactiveSequence fails to load with a misleading error and line; the compact form works. Our reader
    accepts both, and our writer only emits the compact form."""
    import behaviortreepy as btp

    from skillspec.io.xml_reader import parse_xml

    doc = ('<root BTCPP_format="4"><BehaviorTree ID="M"><ReactiveSequence><Action ID="Push"/>'
           "</ReactiveSequence></BehaviorTree></root>")
    f = btp.BehaviorTreeFactory()
    f.register_simple_stateful_action("Push", lambda n: btp.NodeStatus.RUNNING,
                                      lambda n: btp.NodeStatus.RUNNING, lambda n: None)
    with pytest.raises(RuntimeError, match="Unknown node type: Action"):
        f.create_tree_from_text(doc)
    f.create_tree_from_text(doc.replace('<Action ID="Push"/>', "<Push/>"))
    data, _ = parse_xml(doc)
    assert data["tree"] == {"ReactiveSequence": ["Push"]}
