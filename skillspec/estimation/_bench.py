"""Per-update cost of the estimator: ``python -m skillspec.estimation._bench [n_updates]``."""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Callable

import numpy as np

from skillspec.estimation.blackman import BlackmanFilter
from skillspec.estimation.contact_state import ContactState, ContactStateEstimator


def _per_update_us(fn: Callable[[int], None], n: int, repeat: int = 3) -> float:
    """Best of ``repeat`` runs of ``fn(n)``, in us per call (the machine may be shared)."""
    best = float("inf")
    for _ in range(repeat):
        t = time.perf_counter()
        fn(n)
        best = min(best, time.perf_counter() - t)
    return best / n * 1e6


def _state_signals(state: ContactState, n: int, rng: np.random.Generator) -> tuple[list[float], ...]:
    """Inputs (x_z m, v_z m/s, f_res_z N) that hold the default estimator in ``state`` for ``n`` ticks.

    Reached by the signals themselves (no state forcing): noise about x_z0 = 0 keeps SEARCHING; 1 mm
    past x_z0 with um noise is STUCK (below the sigma floor); a steady 10 mm/s descent after that is
    UNSTUCK (z > 3, filtered v_z > v_ref = 0, force noise far below the local-maximum prominence).
    """
    x = 1e-6 * rng.standard_normal(n)
    v = 1e-4 * rng.standard_normal(n)
    f = 0.02 * rng.standard_normal(n)
    if state is ContactState.UNSTUCK:
        x = x + 1e-5 * np.arange(n)  # 10 mm/s at 1 kHz
        v = v + 0.01
    return x.tolist(), v.tolist(), f.tolist()


def main(n: int = 200_000, estimator: type = ContactStateEstimator) -> None:
    """Print microseconds per update for the filter variants and each estimator state.

    ``estimator`` is the class timed (another implementation with the same API can be compared).
    """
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
    warm = 1500  # fills the 1 s z-score window and arms Stuck -> Unstuck
    for state, x0 in ((ContactState.SEARCHING, 0.0), (ContactState.STUCK, -1e-3), (ContactState.UNSTUCK, -1e-3)):
        est = estimator()
        est.reset(x0)
        pre = _state_signals(ContactState.STUCK if x0 else state, warm, rng)
        for a, b, c in zip(*pre, strict=True):
            est.update(a, b, c)
        xs, vs, fs = _state_signals(state, n, rng)

        def loop(m: int, est: ContactStateEstimator = est, xs: list = xs, vs: list = vs, fs: list = fs) -> None:
            u = est.update
            for i in range(m):
                u(xs[i], vs[i], fs[i])

        us = _per_update_us(loop, n)
        stayed = est.state == state and (state is ContactState.UNSTUCK or len(est.events) <= 1)
        note = "" if stayed else f"  (left {state.name}: now {est.state.name}, {len(est.events)} events)"
        print(f"ContactStateEstimator.update {state.name:<10}: {us:6.2f} us{note}")

    est = estimator()
    est.reset(-1e-3)
    est.update(0.0, 0.0, 0.0)

    def read_state_z(m: int, est: ContactStateEstimator = est) -> None:
        for _ in range(m):
            est.state  # noqa: B018 (timing the attribute reads)
            est.z  # noqa: B018

    print(f"read est.state + est.z               : {_per_update_us(read_state_z, n):6.2f} us")


def _command_line(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(prog="python -m skillspec.estimation._bench", description=__doc__.splitlines()[0])
    parser.add_argument("n_updates", nargs="?", type=int, default=200_000, help="updates per timing (1..10^8)")
    args = parser.parse_args(argv)
    if not 1 <= args.n_updates <= 10**8:
        parser.error("n_updates must be in 1..10^8")
    main(args.n_updates)
    return 0


if __name__ == "__main__":  # reads no file: argparse's usage errors (exit 2) are all its bad input
    sys.exit(_command_line(sys.argv[1:]))
