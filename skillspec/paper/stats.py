"""Statistics of the report: Wilson intervals for rates, a seeded percentile bootstrap for means and
ratios, and the definition of "converges" used for the fine-tuning claims."""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import numpy as np

#: a learning curve has converged at the first update from which every later mean cost stays within
#: this fraction of the curve's total change (|c_0 - c_final|) of its final value
CONVERGENCE_TOLERANCE = 0.1
BOOTSTRAP_RESAMPLES = 2000
Z95 = 1.959963984540054


def wilson(successes: int, n: int, z: float = Z95) -> tuple[float, float]:
    """Wilson score interval of a binomial rate (95 % by default); (0, 1) for n = 0."""
    if n <= 0:
        return 0.0, 1.0
    p = successes / n
    denom = 1 + z * z / n
    centre = (p + z * z / (2 * n)) / denom
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / denom
    # the interval always holds p; rounding alone can put the bound a hair inside it (k = n gave an upper bound
    # of 1 - 1e-16, a negative error bar for Fig. 5)
    return max(0.0, min(p, centre - half)), min(1.0, max(p, centre + half))


def bootstrap(statistic: Callable[..., float], groups: Sequence[Sequence[float] | np.ndarray], seed: int,
              resamples: int = BOOTSTRAP_RESAMPLES) -> tuple[float, float]:
    """95 % percentile interval of ``statistic(*groups)``, each group resampled with replacement on its own.

    Resamples whose statistic is not finite (e.g. a ratio with a zero denominator) are dropped; with none
    left the interval is (nan, nan). ``seed`` makes it deterministic.
    """
    rng = np.random.default_rng(seed)
    arrays = [np.asarray(g, dtype=float) for g in groups]
    if any(len(a) == 0 for a in arrays):
        return math.nan, math.nan
    values = []
    for _ in range(resamples):
        v = statistic(*(a[rng.integers(0, len(a), len(a))] for a in arrays))
        if math.isfinite(v):
            values.append(v)
    if not values:
        return math.nan, math.nan
    lo, hi = np.percentile(values, [2.5, 97.5])
    return float(lo), float(hi)


def convergence_update(curve: Sequence[float], tolerance: float = CONVERGENCE_TOLERANCE) -> int:
    """First update u with |c(v) - c_final| <= tolerance * |c_0 - c_final| for every v >= u.

    ``curve[u]`` is the mean cost of the distribution mean before update u (the last entry after the
    last update). A flat curve has converged at 0.
    """
    c = np.asarray(curve, dtype=float)
    if len(c) == 0:
        raise ValueError("empty learning curve")
    band = tolerance * abs(c[0] - c[-1])
    outside = np.nonzero(np.abs(c - c[-1]) > band)[0]
    return 0 if len(outside) == 0 else int(outside[-1]) + 1


def relative_decrease(ours: float, baseline: float) -> float:
    """1 - ours / baseline (0.3 = "30 % less"); nan when the baseline is 0 or not finite."""
    if not (math.isfinite(ours) and math.isfinite(baseline)) or baseline == 0:
        return math.nan
    return 1.0 - ours / baseline
