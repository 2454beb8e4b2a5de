"""Moving z-score (Eq. 7) against a brute-force reference."""

from __future__ import annotations

import math

import numpy as np
import pytest

from skillspec.estimation import MovingZScore


def _brute(x: np.ndarray, window: int, min_std: float, min_samples: int, ddof: int) -> np.ndarray:
    z = np.zeros(len(x))
    for t in range(len(x)):
        ref = x[max(0, t - window) : t]  # previous samples only
        if len(ref) < max(min_samples, ddof + 1):
            continue
        sigma = max(float(np.std(ref, ddof=ddof)), min_std)
        z[t] = (x[t] - ref.mean()) / sigma
    return z


@pytest.mark.parametrize("ddof", [0, 1])
def test_matches_brute_force_with_offset_and_wraparound(ddof: int) -> None:
    # Position-like signal: 12 mm offset, um-scale noise, a drift and a jump; 6 windows long so the
    # ring buffer wraps and the periodic exact recompute runs several times.
    rng = np.random.default_rng(ddof)
    n, window = 1500, 250
    x = 0.012 + 2e-6 * rng.standard_normal(n) + 1e-8 * np.arange(n)
    x[900:] += 5e-5
    zs = MovingZScore(window, min_std=1e-12, ddof=ddof)
    got = np.array([zs.update(float(v)) for v in x])
    ref = _brute(x, window, 1e-12, 2, ddof)
    np.testing.assert_allclose(got, ref, rtol=1e-7, atol=1e-7)


def test_flat_signal_gives_finite_zero_then_floor() -> None:
    zs = MovingZScore(100, min_std=1e-6)
    for _ in range(300):
        z = zs.update(0.5)
        assert z == 0.0
    assert zs.std == 1e-6
    assert zs.update(0.5 + 3e-6) == pytest.approx(3.0, rel=1e-6)


def test_compute_then_add_order_and_min_samples() -> None:
    zs = MovingZScore(10, min_samples=2)
    assert zs.update(1.0) == 0.0  # no previous sample
    assert zs.update(2.0) == 0.0  # only one previous sample
    # previous = [1, 2]: mean 1.5, population std 0.5 -> z(3) = 3 (3 itself is not in the reference)
    assert zs.update(3.0) == pytest.approx(3.0)
    assert zs.count == 3
    strict = MovingZScore(10, min_samples=3)
    assert [strict.update(v) for v in (1.0, 2.0, 3.0)] == [0.0, 0.0, 0.0]
    assert strict.update(4.0) == pytest.approx((4.0 - 2.0) / math.sqrt(2.0 / 3.0))


def test_reset() -> None:
    zs = MovingZScore(5)
    for v in (1.0, 5.0, 2.0):
        zs.update(v)
    zs.reset()
    assert zs.count == 0 and zs.score(10.0) == 0.0


def test_long_run_no_drift() -> None:
    rng = np.random.default_rng(11)
    x = 1.0 + 1e-3 * rng.standard_normal(20_000)
    zs = MovingZScore(1000)
    for v in x:
        zs.update(float(v))
    tail = x[-1000:]
    assert zs.mean == pytest.approx(float(tail.mean()), rel=1e-14)
    assert zs.std == pytest.approx(float(tail.std()), rel=1e-9)
    assert math.isfinite(zs.score(2.0))


def test_bad_arguments() -> None:
    with pytest.raises(ValueError):
        MovingZScore(1)
    with pytest.raises(ValueError):
        MovingZScore(10, min_std=0.0)
