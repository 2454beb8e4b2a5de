"""Per-update cost of the estimator: ``python -m skillspec.estimation._bench [n_updates]``."""

from __future__ import annotations

import sys
import time

import numpy as np

from skillspec.estimation.blackman import BlackmanFilter
from skillspec.estimation.contact_state import ContactState, ContactStateEstimator


def _per_update_us(fn, n: int) -> float:
    t = time.perf_counter()
    fn(n)
    return (time.perf_counter() - t) / n * 1e6


def main(n: int = 200_000) -> None:
    """Print microseconds per update for the filter variants and each estimator state."""
    rng = np.random.default_rng(0)
    x = (1e-6 * rng.standard_normal(n)).tolist()
    v = (1e-4 * rng.standard_normal(n)).tolist()
    f = (0.1 * rng.standard_normal(n)).tolist()

    def scalar_filter(m: int) -> None:
        flt = BlackmanFilter(50)
        for i in range(m):
            flt.update(x[i])

    def python_fir(m: int) -> None:  # the pure-Python alternative, for comparison
        w = BlackmanFilter(50).weights.tolist()
        ring = [0.0] * 50
        rot = [w[-p:] + w[:-p] if p else w[:] for p in range(50)]
        p = 0
        for i in range(m):
            ring[p] = x[i]
            r = rot[p]
            s = 0.0
            for j in range(50):
                s += r[j] * ring[j]
            p = (p + 1) % 50

    def three_channel_filter(m: int) -> None:
        flt = BlackmanFilter(50, dim=3)
        for i in range(m):
            flt.update((x[i], v[i], f[i])).tolist()

    print(f"BlackmanFilter(50) scalar, numpy dot : {_per_update_us(scalar_filter, n):6.2f} us")
    print(f"pure-Python 50-tap FIR loop          : {_per_update_us(python_fir, n // 4):6.2f} us")
    print(f"BlackmanFilter(50, dim=3) + tolist   : {_per_update_us(three_channel_filter, n):6.2f} us")
    for name, x0, force in (
        ("SEARCHING", 0.0, None),
        ("STUCK", -1e-3, None),
        ("UNSTUCK (forced each tick)", -1e-3, ContactState.UNSTUCK),
    ):
        est = ContactStateEstimator()
        est.reset(x0)

        def loop(m: int, est: ContactStateEstimator = est, force: ContactState | None = force) -> None:
            u = est.update
            for i in range(m):
                if force is not None:
                    est.state = force
                u(x[i], v[i], f[i])

        print(f"ContactStateEstimator.update {name:<27}: {_per_update_us(loop, n):6.2f} us")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 200_000)
