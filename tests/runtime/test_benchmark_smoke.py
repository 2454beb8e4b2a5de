"""The tick benchmark runs and all three engines produce the same leaf events."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest

pytest.importorskip("behaviortreepy")
pytest.importorskip("py_trees")

_PATH = Path(__file__).resolve().parents[2] / "benchmarks" / "bt_tick.py"


def _load() -> object:
    spec = importlib.util.spec_from_file_location("bt_tick", _PATH)
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_engines_agree_and_benchmark_runs(capsys: pytest.CaptureFixture[str]) -> None:
    bench = _load()
    logs = {e: bench.event_log(e, 12) for e in bench.ENGINES}  # type: ignore[attr-defined]
    assert logs["skillspec"] == logs["btcpp"] == logs["py_trees"]
    assert "Wiggle.halt" in logs["skillspec"] or "Push.halt" in logs["skillspec"]
    assert bench.main(["--ticks", "300", "--repeats", "1"]) == 0  # type: ignore[attr-defined]
    assert "py_trees/skillspec" in capsys.readouterr().out
