"""Moving z-score (paper Eq. 7): how anomalous a new sample is w.r.t. the previous window.

``z = (x - mu) / sigma`` where ``mu`` and ``sigma`` are the mean and standard deviation of the
*previous* ``window`` samples (the new sample is not part of its own reference; paper footnote 1:
the last 1 s, i.e. 1000 samples at 1 kHz).  Algorithm 1 order: compute z, *then* add the sample.

Running statistics use Welford's update with a remove step (a sliding-window variant), which works
with deviations from the running mean and so does not suffer the cancellation of naive
``sum(x^2) - n mu^2`` when the signal has a large offset (positions in m with um-scale noise).  To
bound slow round-off drift the sums are recomputed exactly from the buffer once every ``window``
samples (amortised O(1)).
"""

from __future__ import annotations

import math


class MovingZScore:
    """O(1)-per-sample moving z-score over the previous ``window`` samples.

    Args:
        window: number of previous samples used as reference (paper: 1000 = 1 s at 1 kHz).
        min_std: floor on sigma, in the units of the signal, so a perfectly flat reference gives a
            finite z (``(x - mu) / min_std``; exactly 0 when ``x == mu``) instead of inf/NaN.
        min_samples: while fewer reference samples than this are stored, :meth:`score` returns 0.
        ddof: delta degrees of freedom of sigma (0: population, 1: sample std).  At window 1000 the
            difference is 0.05 %; the paper does not specify.
    """

    def __init__(
        self, window: int = 1000, min_std: float = 1e-12, min_samples: int = 2, ddof: int = 0
    ) -> None:
        if window < 2:
            raise ValueError(f"window must be >= 2 samples, got {window}")
        if not min_std > 0.0:
            raise ValueError(f"min_std must be > 0, got {min_std}")
        if ddof not in (0, 1):
            raise ValueError(f"ddof must be 0 or 1, got {ddof}")
        self.window: int = int(window)
        self.min_std: float = float(min_std)
        self.min_samples: int = max(int(min_samples), ddof + 1)
        self.ddof: int = ddof
        self.reset()

    def reset(self) -> None:
        """Empty the reference buffer."""
        self._buf: list[float] = [0.0] * self.window
        self._pos = 0  # next slot to write (= oldest sample once full)
        self._count = 0
        self._mean = 0.0
        self._m2 = 0.0  # sum of squared deviations from the mean
        self._since_recompute = 0

    @property
    def count(self) -> int:
        """Number of reference samples currently stored (<= window)."""
        return self._count

    @property
    def mean(self) -> float:
        """Mean of the stored reference samples (signal units)."""
        return self._mean

    @property
    def std(self) -> float:
        """Standard deviation of the stored reference samples, floored at ``min_std``."""
        n = self._count - self.ddof
        var = self._m2 / n if n > 0 else 0.0
        return max(math.sqrt(var) if var > 0.0 else 0.0, self.min_std)

    def score(self, x: float) -> float:
        """z of ``x`` against the stored reference (dimensionless); does not add ``x``."""
        if self._count < self.min_samples:
            return 0.0
        n = self._count - self.ddof
        var = self._m2 / n
        sigma = math.sqrt(var) if var > 0.0 else 0.0
        if sigma < self.min_std:
            sigma = self.min_std
        return (x - self._mean) / sigma

    def push(self, x: float) -> None:
        """Add ``x`` to the reference buffer, evicting the oldest sample once full."""
        w = self.window
        p = self._pos
        if self._count < w:
            # Welford add.
            self._count += 1
            d = x - self._mean
            self._mean += d / self._count
            self._m2 += d * (x - self._mean)
        else:
            # Replace the oldest y by x at constant n (add and remove in one step).
            y = self._buf[p]
            old_mean = self._mean
            new_mean = old_mean + (x - y) / w
            self._mean = new_mean
            self._m2 += (x - y) * ((x - new_mean) + (y - old_mean))
            if self._m2 < 0.0:  # round-off can push a ~0 variance slightly negative
                self._m2 = 0.0
        self._buf[p] = x
        p += 1
        self._pos = 0 if p == w else p
        self._since_recompute += 1
        if self._since_recompute >= w:
            self._recompute()

    def update(self, x: float) -> float:
        """Return the z-score of ``x`` against the previous samples, then add ``x`` (Algorithm 1)."""
        z = self.score(x)
        self.push(x)
        return z

    def _recompute(self) -> None:
        """Exact two-pass mean and M2 from the buffer (cancels accumulated round-off)."""
        self._since_recompute = 0
        if self._count < self.window:
            vals = self._buf[: self._count]  # not yet wrapped: slots 0..count-1
        else:
            vals = self._buf
        n = len(vals)
        if n == 0:
            return
        mean = math.fsum(vals) / n
        self._mean = mean
        self._m2 = math.fsum((v - mean) * (v - mean) for v in vals)
