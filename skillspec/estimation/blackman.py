"""Causal Blackman-window FIR smoothing (paper Eq. 4-6), applied one sample at a time.

Window convention
-----------------
The paper writes (Eq. 4-5)::

    w[n] = 0.42 - 0.5 cos(2 pi n / N) + 0.08 cos(4 pi n / N),   n = 1..N,   w <- w / sum(w)

i.e. the denominator is ``N`` (not ``N - 1``) and the index runs 1..N.  That is exactly
``numpy.blackman(N + 1)[1:]``: the *periodic* ("DFT-even") Blackman window, rotated so that its
single zero tap sits at the end.  ``numpy.blackman(N)`` instead is the *symmetric* window
(denominator ``N - 1``, zeros at both ends).  We default to the paper's convention
(``convention="paper"``) and offer ``"numpy"`` for comparison; both are normalised to sum 1, so the
DC gain is exactly 1 and a constant signal passes unchanged.

Tap ``k = 0..N-1`` (lag ``k`` samples) is ``w[n = k + 1]``: lag 0 multiplies the newest sample, as in
``numpy.convolve(x, w)``.

Group delay
-----------
Both windows are symmetric about their centre, so the filter is linear-phase with a constant group
delay of

- ``"paper"``:  ``(N - 2) / 2`` samples (nonzero taps at lags 0..N-2) -> 24 samples = 24 ms for N = 50
  at 1 kHz;
- ``"numpy"``:  ``(N - 1) / 2`` samples -> 24.5 samples for N = 50.

This delay is part of every estimator decision that uses the filtered signals.

Start-up
--------
Before the first sample the history is filled with that first sample ("warm start"), so the first
output equals the first input and there is no transient from zero.  The equivalent batch reference is
``np.convolve(np.r_[np.full(N - 1, x[0]), x], w)[N - 1 : N - 1 + len(x)]``.
"""

from __future__ import annotations

from typing import Literal

import numpy as np

WindowConvention = Literal["paper", "numpy"]


def blackman_window(n: int = 50, convention: WindowConvention = "paper") -> np.ndarray:
    """Blackman window of length ``n`` normalised to sum 1 (dimensionless taps, lag order).

    ``convention="paper"`` follows Eq. 4 literally (``n / N``, index 1..N, last tap 0);
    ``convention="numpy"`` is ``numpy.blackman(n)`` (symmetric, ``n / (N - 1)``), normalised.
    """
    if not isinstance(n, int | np.integer) or n < 3:
        raise ValueError(f"window length n must be an integer >= 3, got {n!r}")
    if convention == "paper":
        k = np.arange(1, n + 1, dtype=float)
        w = 0.42 - 0.5 * np.cos(2.0 * np.pi * k / n) + 0.08 * np.cos(4.0 * np.pi * k / n)
        # cos(2 pi) rounding leaves ~1e-17 instead of 0 in the last tap; make it exact.
        w[-1] = 0.0
    elif convention == "numpy":
        w = np.blackman(n).astype(float)
    else:
        raise ValueError(f"unknown window convention {convention!r} (use 'paper' or 'numpy')")
    return w / w.sum()


def group_delay(n: int = 50, convention: WindowConvention = "paper") -> float:
    """Group delay of :class:`BlackmanFilter` in samples (multiply by dt for seconds)."""
    return (n - 2) / 2.0 if convention == "paper" else (n - 1) / 2.0


class BlackmanFilter:
    """Causal FIR filter ``y[t] = sum_k w[k] x[t - k]`` with a Blackman window, updated per sample.

    O(N) per sample, no re-filtering of history: the last ``N`` inputs live in a ring buffer stored
    twice (``buf[p]`` and ``buf[p + N]``) so the current window is always one contiguous slice and one
    ``numpy.dot`` computes the output.  Measured here (``python -m skillspec.estimation._bench``):
    ~0.75 us per scalar update vs ~1.9 us for a pure-Python multiply-accumulate over 50 taps; a
    ``dim=3`` update costs about the same as three scalar ones (~2.1-2.4 us).

    Args:
        n: window length N in samples (paper: 50).
        dim: number of channels filtered together; ``dim == 1`` takes and returns a ``float``,
            ``dim > 1`` takes an array-like ``(dim,)`` and returns a new ``ndarray (dim,)``.
        convention: window index convention, see :func:`blackman_window`.

    Units are those of the input (the filter has unit DC gain). Delay: :attr:`delay` samples.
    """

    def __init__(self, n: int = 50, dim: int = 1, convention: WindowConvention = "paper") -> None:
        if dim < 1:
            raise ValueError(f"dim must be >= 1, got {dim}")
        self.n: int = int(n)
        self.dim: int = int(dim)
        self.weights: np.ndarray = blackman_window(self.n, convention)
        self.delay: float = group_delay(self.n, convention)
        # Reversed so that the oldest sample (slice start) meets the largest lag.
        self._w_rev = np.ascontiguousarray(self.weights[::-1])
        shape = (2 * self.n,) if self.dim == 1 else (2 * self.n, self.dim)
        self._buf = np.zeros(shape)
        self._pos = 0
        self._started = False

    def reset(self) -> None:
        """Forget the history; the next sample warm-starts the buffer again."""
        self._buf.fill(0.0)
        self._pos = 0
        self._started = False

    def update(self, x: float | np.ndarray) -> float | np.ndarray:
        """Push one sample and return the filtered value (same units as ``x``)."""
        buf = self._buf
        n = self.n
        if not self._started:
            buf[...] = x  # warm start: pretend the signal was constant before t = 0
            self._started = True
        p = self._pos
        buf[p] = x
        buf[p + n] = x
        p += 1
        if p == n:
            p = 0
        self._pos = p
        # buf[p : p + n] holds oldest..newest; newest is at index p + n - 1.
        if self.dim == 1:
            return float(self._w_rev.dot(buf[p : p + n]))
        return self._w_rev @ buf[p : p + n]
