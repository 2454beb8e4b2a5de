import numpy as np
import pytest

from skillspec.episode.plot import save_episode_plot
from skillspec.episode.trace import Column, Trace, TraceFormatError, TraceRecorder, load_trace


def _recorded(n: int = 3000) -> Trace:
    rec = TraceRecorder([Column("time", 1, "s"), Column("x_task", 3, "m"), Column("v_task", 3, "m/s"),
                         Column("wrench_robot", 6, "N, Nm"), Column("wrench_ext", 6, "N, Nm"),
                         Column("leaf", 1, "", "i2"), Column("estimator_state", 1, "", "i1")], capacity=8)
    for k in range(n):
        i = rec.next_index()
        rec.data["time"][i] = k * 1e-3
        rec.data["x_task"][i] = (0.0, 0.0, 1e-5 * k)
        rec.data["v_task"][i, 2] = 1e-2
        rec.data["wrench_robot"][i, 2] = 5.0 + np.sin(k * 1e-2)
        rec.data["leaf"][i] = k // 1000
        rec.data["estimator_state"][i] = min(k // 700, 3)
    meta = {"leaf_names": ["Approach", "Contact", "Wiggle"],
            "estimator_state_names": ["SEARCHING", "STUCK", "UNSTUCK", "ALIGNED"],
            "events": {"T1": 1.5, "T2": 2.1, "T3": 2.99}}
    return Trace(rec.arrays(), meta)


def test_recorder_grows_and_round_trips(tmp_path):
    trace = _recorded()
    assert len(trace) == 3000
    path = trace.save(tmp_path / "t.npz")
    back = load_trace(path)
    assert back.meta["events"]["T2"] == pytest.approx(2.1)
    np.testing.assert_array_equal(back["x_task"], trace["x_task"])
    assert back["leaf"].dtype == np.int16


def test_plot_writes_png(tmp_path):
    out = save_episode_plot([_recorded(), _recorded()], tmp_path / "fig.png", titles=["BT", "FSM"])
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert out.stat().st_size > 20_000


def test_bad_trace_files_give_format_errors(tmp_path):
    with pytest.raises(TraceFormatError, match="no such file"):
        load_trace(tmp_path / "missing.npz")
    junk = tmp_path / "junk.npz"
    junk.write_bytes(b"not a zip")
    with pytest.raises(TraceFormatError, match="not a NumPy .npz archive"):
        load_trace(junk)
    np.savez(tmp_path / "other.npz", a=np.zeros(3))
    with pytest.raises(TraceFormatError, match="not a skillspec trace"):
        load_trace(tmp_path / "other.npz")
