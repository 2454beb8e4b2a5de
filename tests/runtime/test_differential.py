"""Differential property tests: skillspec.runtime vs BehaviorTree.CPP (behaviortreepy).

Random trees of the shared built-in nodes with scripted condition/stateful-action leaves
are ticked in both engines; the root status sequence and the leaf event sequence
(start / running / halt / condition ticks, then a final halt of the whole tree) must match.
"""

from __future__ import annotations

import os

import pytest
from hypothesis import HealthCheck, given, settings

from .difftools import run_btcpp, run_ours, to_xml, trees_and_scripts

pytest.importorskip("behaviortreepy")

TICKS = 25
EXAMPLES = int(os.environ.get("SKILLSPEC_DIFF_EXAMPLES", "200"))
COMMON = settings(max_examples=EXAMPLES, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def _compare(desc: tuple, scripts: dict[int, list[str]]) -> None:
    ours = run_ours(desc, scripts, TICKS)
    theirs = run_btcpp(desc, scripts, TICKS)
    assert ours[0] == theirs[0], f"root statuses differ\n{to_xml(desc, scripts)}\nscripts={scripts}"
    assert ours[1] == theirs[1], f"leaf events differ\n{to_xml(desc, scripts)}\nscripts={scripts}"


@COMMON
@given(trees_and_scripts())
def test_same_statuses_and_leaf_events(case: tuple) -> None:
    _compare(*case)


@settings(max_examples=max(EXAMPLES * 3 // 4, 1), deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(trees_and_scripts(skipped=True, max_depth=3))
def test_same_with_skipped_leaves(case: tuple) -> None:
    _compare(*case)
