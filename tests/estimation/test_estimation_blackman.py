"""Blackman window (Eq. 4-5) and the incremental causal FIR filter (Eq. 6)."""

from __future__ import annotations

import numpy as np
import pytest

from skillspec.estimation import BlackmanFilter, blackman_window, group_delay


def _reference(x: np.ndarray, w: np.ndarray) -> np.ndarray:
    """Batch causal convolution with the filter's warm-start convention (history = x[0])."""
    n = len(w)
    pad = np.concatenate([np.repeat(x[:1], n - 1, axis=0), x], axis=0)
    if x.ndim == 1:
        return np.convolve(pad, w)[n - 1 : n - 1 + len(x)]
    return np.stack([np.convolve(pad[:, j], w)[n - 1 : n - 1 + len(x)] for j in range(x.shape[1])], axis=1)


def test_paper_window_matches_eq4_and_numpy_relation() -> None:
    n = 50
    w = blackman_window(n)
    k = np.arange(1, n + 1)
    eq4 = 0.42 - 0.5 * np.cos(2 * np.pi * k / n) + 0.08 * np.cos(4 * np.pi * k / n)
    assert w.shape == (n,)
    assert w.sum() == pytest.approx(1.0, abs=1e-15)
    np.testing.assert_allclose(w, eq4 / eq4.sum(), atol=1e-16)
    # Eq. 4 with n/N, n = 1..N is numpy's symmetric window of length N+1 without its first zero.
    ref = np.blackman(n + 1)[1:]
    np.testing.assert_allclose(w, ref / ref.sum(), atol=1e-16)
    assert w[-1] == 0.0
    np.testing.assert_allclose(w[: n - 1], w[n - 2 :: -1], atol=1e-17)  # symmetric about lag (N-2)/2


def test_numpy_convention() -> None:
    w = blackman_window(50, "numpy")
    np.testing.assert_allclose(w, np.blackman(50) / np.blackman(50).sum(), atol=1e-16)
    assert group_delay(50, "numpy") == 24.5
    assert group_delay(50, "paper") == 24.0


@pytest.mark.parametrize("convention", ["paper", "numpy"])
@pytest.mark.parametrize("n", [3, 10, 50])
def test_filter_equals_batch_convolution(n: int, convention: str) -> None:
    rng = np.random.default_rng(n)
    x = rng.standard_normal(777) * 3.0 + 1.5
    f = BlackmanFilter(n, convention=convention)
    y = np.array([f.update(float(v)) for v in x])
    np.testing.assert_allclose(y, _reference(x, f.weights), rtol=0, atol=1e-12)


def test_filter_dim3_equals_batch_convolution() -> None:
    rng = np.random.default_rng(3)
    x = rng.standard_normal((500, 3)) * np.array([1e-3, 1e-2, 5.0])
    f = BlackmanFilter(50, dim=3)
    y = np.array([f.update(row) for row in x])
    assert y.shape == (500, 3)
    np.testing.assert_allclose(y, _reference(x, f.weights), rtol=0, atol=1e-12)


def test_warm_start_constant_passes_unchanged() -> None:
    f = BlackmanFilter(50)
    out = [f.update(0.0123) for _ in range(120)]
    np.testing.assert_allclose(out, 0.0123, rtol=1e-14)


def test_group_delay_on_a_ramp() -> None:
    # Linear phase: once the window is full of ramp, y[t] = x[t - delay] exactly.
    f = BlackmanFilter(50)
    x = np.arange(300, dtype=float) * 1e-3
    y = np.array([f.update(v) for v in x])
    np.testing.assert_allclose(y[60:], x[60:] - f.delay * 1e-3, atol=1e-12)


def test_reset_forgets_history() -> None:
    rng = np.random.default_rng(7)
    x = rng.standard_normal(200)
    f = BlackmanFilter(50)
    first = [f.update(v) for v in x]
    f.reset()
    second = [f.update(v) for v in x]
    assert first == second


def test_bad_arguments() -> None:
    with pytest.raises(ValueError):
        blackman_window(2)
    with pytest.raises(ValueError):
        blackman_window(50, "hann")  # type: ignore[arg-type]
    with pytest.raises(ValueError):
        BlackmanFilter(50, dim=0)
