"""Real-time contact-state estimator for peg-in-hole insertion (paper Sec. II-C, Algorithm 1).

Pipeline, once per control tick (dt = 1 ms):

1. Blackman-filter (Eq. 4-6, N = 50) the three inputs x_z, v_z, f_res_z (causal FIR, group delay
   24 samples with the paper's window convention; that delay is part of every decision below).
2. Moving z-score (Eq. 7) of the *filtered* x_z against the previous ``window_s`` of filtered x_z.
3. State machine (Algorithm 1)::

       SEARCHING --(x_z - x_z0 > epsilon)--> STUCK --(z > z_threshold)--> UNSTUCK
       UNSTUCK --(f_res_z passed a local maximum; v_ref <- alpha v_z)--> ALIGNED
       UNSTUCK | ALIGNED --(v_z < v_ref)--> STUCK

Sign convention: task frame with z pointing *into* the hole, so inserting increases x_z and v_z > 0.

Interpretations of Algorithm 1 (see docs/estimation.md):

(a) The pseudocode nests "if f_res_z is local maximum" inside the Stuck->Unstuck branch, which would
    only allow alignment on the single tick where the state becomes Unstuck.  Here the test is made on
    that tick *and* on every later tick while Unstuck.  A local maximum is detected causally on the
    filtered force: the sample ``h`` ticks ago (``h = local_max_window / dt``) is the maximum of the
    last ``2h + 1`` samples, and the signal rose by at least ``local_max_prominence`` over the ``h``
    samples before it and fell by at least as much over the ``h`` samples after it.  Detection thus
    lags the filtered peak by ``h`` ticks (and the raw peak by ``h`` + the filter delay).
(b) "v < v_ref" is tested in Unstuck and Aligned (s != Stuck), as in the pseudocode.
(c) Searching -> Stuck when filtered x_z - x_z0 > epsilon, x_z0 being the raw x_z given to
    :meth:`ContactStateEstimator.reset` (or the first sample if none is given).
(d) All three signals are filtered first (Eq. 6); z-score and local maximum run on filtered values.
(e) v_ref is only defined by the paper at alignment.  Before any alignment, and again on every
    Stuck->Unstuck transition, v_ref is set to ``v_ref_unstuck`` (default 0 m/s): an Unstuck peg that
    stops or backs out (filtered v_z < 0) is Stuck again.  On alignment v_ref = alpha * filtered v_z
    of that tick.
(f) Sigma of the z-score is floored at ``z_min_std`` (m): in simulation a stuck peg can be almost
    perfectly still, and without a floor a sub-micrometre twitch would give z > 3.
(g) Re-arming: Stuck -> Unstuck needs z > z_threshold on a tick *after* z has been <= ``z_rearm``
    (default: z_threshold) at least once since Stuck was entered.  Without it the motion that ends
    Searching (a drop of more than epsilon, still in progress) or the motion just before Aligned ->
    Stuck is itself a z > 3 anomaly and would flip the state to Unstuck on the next tick, so T1 would
    mark the end of searching rather than a new unjamming.  ``z_rearm=math.inf`` gives the literal
    Algorithm 1.
"""

from __future__ import annotations

import math
from enum import IntEnum
from typing import NamedTuple

from skillspec.estimation.blackman import BlackmanFilter, WindowConvention
from skillspec.estimation.zscore import MovingZScore


class ContactState(IntEnum):
    """Contact states of Algorithm 1 (int values are stable: they are written to traces)."""

    SEARCHING = 0
    STUCK = 1
    UNSTUCK = 2
    ALIGNED = 3


class StateEvent(NamedTuple):
    """One state transition: update index (0 = first update after reset), time in s, states."""

    tick: int
    time: float
    from_state: ContactState
    to_state: ContactState


_SEARCHING = ContactState.SEARCHING
_STUCK = ContactState.STUCK
_UNSTUCK = ContactState.UNSTUCK
_ALIGNED = ContactState.ALIGNED


class ContactStateEstimator:
    """Algorithm 1 on Blackman-filtered signals, O(N) per tick (N = filter length).

    Args:
        dt: tick period in s (1 kHz -> 0.001).
        epsilon: insertion depth in m that ends Searching (filtered x_z - x_z0 > epsilon).
        z_threshold: moving z-score above which Stuck becomes Unstuck (paper: 3, dimensionless).
        alpha: discount of the velocity at alignment giving v_ref (paper: 0.1, dimensionless).
        window_s: z-score reference window in s (paper: the last 1 s).
        filter_n: Blackman window length N in samples (paper: 50).
        local_max_window: half-width h of the local-maximum test, in s (rounded to ticks, >= 1).
        local_max_prominence: minimum rise before and fall after the peak of filtered f_res_z, N.
        z_min_std: floor on sigma of filtered x_z in m (see interpretation (f)).
        v_ref_unstuck: v_ref in m/s while Unstuck before an alignment (interpretation (e)).
        z_rearm: z must be <= this (dimensionless) once in Stuck before Unstuck can fire
            (interpretation (g)); ``None`` means ``z_threshold``, ``math.inf`` disables re-arming.
        filter_convention: Blackman window convention, ``"paper"`` (default) or ``"numpy"``.

    Read-only attributes updated every tick (cheap to log): ``tick``, ``time`` (s), ``state``,
    ``z`` (last z-score; 0 while Searching, as Algorithm 1 initialises it), ``x_f`` (m), ``v_f``
    (m/s), ``f_f`` (N) filtered inputs, ``v_ref`` (m/s), ``x_z0`` (m), ``peak_tick`` (update index
    of the filtered force peak behind the last alignment, or -1), ``events`` (list of
    :class:`StateEvent`), ``t1`` / ``t2`` (first Stuck->Unstuck / first Aligned event or None).
    """

    SNAPSHOT_FIELDS: tuple[str, ...] = ("tick", "time", "state", "z", "x_f", "v_f", "f_f", "v_ref")

    def __init__(
        self,
        dt: float = 0.001,
        epsilon: float = 5e-4,
        z_threshold: float = 3.0,
        alpha: float = 0.1,
        window_s: float = 1.0,
        filter_n: int = 50,
        local_max_window: float = 0.02,
        local_max_prominence: float = 0.2,
        z_min_std: float = 5e-6,
        v_ref_unstuck: float = 0.0,
        z_rearm: float | None = None,
        filter_convention: WindowConvention = "paper",
    ) -> None:
        if not dt > 0.0:
            raise ValueError(f"dt must be > 0 s, got {dt}")
        if not epsilon >= 0.0:
            raise ValueError(f"epsilon must be >= 0 m, got {epsilon}")
        if not local_max_prominence >= 0.0:
            raise ValueError(f"local_max_prominence must be >= 0 N, got {local_max_prominence}")
        self.dt: float = float(dt)
        self.epsilon: float = float(epsilon)
        self.z_threshold: float = float(z_threshold)
        self.alpha: float = float(alpha)
        self.window_s: float = float(window_s)
        self.filter_n: int = int(filter_n)
        self.local_max_window: float = float(local_max_window)
        self.local_max_prominence: float = float(local_max_prominence)
        self.z_min_std: float = float(z_min_std)
        self.v_ref_unstuck: float = float(v_ref_unstuck)
        self.z_rearm: float = self.z_threshold if z_rearm is None else float(z_rearm)

        window = max(2, round(window_s / dt))
        self._h: int = max(1, round(local_max_window / dt))
        self._peak_len: int = 2 * self._h + 1
        # One 3-channel filter (x_z, v_z, f_res_z): one numpy call per tick; measured on par with or
        # slightly faster than three scalar filters (see _bench.py).
        self._filt = BlackmanFilter(self.filter_n, 3, filter_convention)
        self.filter_delay_s: float = self._filt.delay * self.dt
        self._zs = MovingZScore(window, min_std=self.z_min_std)
        self.reset()

    # ------------------------------------------------------------------ lifecycle
    def reset(self, x_z0: float | None = None, t0: float = 0.0) -> None:
        """Start a new estimation in SEARCHING.

        Args:
            x_z0: reference insertion depth in m (Algorithm 1 "record current x_z as x_z0");
                ``None`` records the first x_z passed to :meth:`update`.
            t0: time in s of the first :meth:`update` call (update ``k`` is at ``t0 + k dt``).
        """
        if x_z0 is not None and not math.isfinite(x_z0):
            raise ValueError(f"x_z0 must be finite, got {x_z0!r}")
        self.x_z0: float | None = None if x_z0 is None else float(x_z0)
        self.t0: float = float(t0)
        self._filt.reset()
        self._zs.reset()
        self._peak_buf: list[float] = [0.0] * self._peak_len
        self._peak_pos = 0
        self._peak_count = 0
        self.tick: int = -1
        self.time: float = self.t0 - self.dt
        self.state: ContactState = _SEARCHING
        self.z: float = 0.0
        self.x_f: float = math.nan
        self.v_f: float = math.nan
        self.f_f: float = math.nan
        self.v_ref: float = self.v_ref_unstuck
        self.peak_tick: int = -1
        self.armed: bool = False  # see interpretation (g)
        self.events: list[StateEvent] = []
        self.t1: StateEvent | None = None
        self.t2: StateEvent | None = None

    # ------------------------------------------------------------------ per tick
    def update(self, x_z: float, v_z: float, f_res_z: float) -> ContactState:
        """Feed one tick of measurements and return the new state.

        Args:
            x_z: insertion depth in m (task frame, z into the hole).
            v_z: velocity along the insertion axis in m/s (positive into the hole).
            f_res_z: residual force along z in N (Eq. 8-9).

        Raises:
            ValueError: if any input is NaN or infinite (the estimator state is left unchanged).
        """
        if not (math.isfinite(x_z) and math.isfinite(v_z) and math.isfinite(f_res_z)):
            raise ValueError(
                f"ContactStateEstimator.update: non-finite input at tick {self.tick + 1}: "
                f"x_z={x_z!r} m, v_z={v_z!r} m/s, f_res_z={f_res_z!r} N"
            )
        k = self.tick + 1
        self.tick = k
        self.time = self.t0 + k * self.dt
        xf, vf, ff = self._filt.update((x_z, v_z, f_res_z)).tolist()
        self.x_f = xf
        self.v_f = vf
        self.f_f = ff
        # Peak ring buffer is fed every tick so a peak just before Stuck->Unstuck is visible.
        p = self._peak_pos
        self._peak_buf[p] = ff
        p += 1
        self._peak_pos = 0 if p == self._peak_len else p
        self._peak_count += 1

        s = self.state
        zs = self._zs
        if s is _SEARCHING:
            if self.x_z0 is None:
                self.x_z0 = float(x_z)
            if xf - self.x_z0 > self.epsilon:
                self._transition(_STUCK)  # searching success
                self.z = z = zs.score(xf)
                self.armed = z <= self.z_rearm
        else:
            z = zs.score(xf)
            self.z = z
            if s is _STUCK:
                if z > self.z_threshold and self.armed:
                    self._transition(_UNSTUCK)
                    self.v_ref = self.v_ref_unstuck
                    if self._passed_local_max():  # the paper's nested test, same tick
                        self._align(vf)
                elif z <= self.z_rearm:
                    self.armed = True
            elif s is _UNSTUCK and self._passed_local_max():  # interpretation (a)
                self._align(vf)
            elif vf < self.v_ref:  # s is UNSTUCK or ALIGNED here: interpretation (b)
                self._transition(_STUCK)
                self.armed = z <= self.z_rearm
        zs.push(xf)  # Algorithm 1: add x_z to the z-score buffer after scoring it
        return self.state

    def snapshot(self) -> tuple[int, float, int, float, float, float, float, float]:
        """Per-tick values in :attr:`SNAPSHOT_FIELDS` order (plain numbers, for tracers)."""
        return (self.tick, self.time, int(self.state), self.z, self.x_f, self.v_f, self.f_f, self.v_ref)

    # ------------------------------------------------------------------ helpers
    def _transition(self, to: ContactState) -> None:
        ev = StateEvent(self.tick, self.time, self.state, to)
        self.events.append(ev)
        if self.t1 is None and ev.from_state is _STUCK and to is _UNSTUCK:
            self.t1 = ev
        if self.t2 is None and to is _ALIGNED:
            self.t2 = ev
        self.state = to

    def _align(self, vf: float) -> None:
        self._transition(_ALIGNED)
        self.v_ref = self.alpha * vf
        self.peak_tick = self.tick - self._h

    def _passed_local_max(self) -> bool:
        """True if the filtered f_res_z sample h ticks ago is a local maximum (see (a))."""
        n = self._peak_len
        if self._peak_count < n:
            return False
        buf = self._peak_buf
        h = self._h
        pos = self._peak_pos  # oldest sample; newest is at pos - 1
        cand = buf[(pos + h) % n]
        prom = self.local_max_prominence
        # Cheap reject first (most ticks): the newest sample has not fallen enough.
        if buf[pos - 1] > cand - prom:
            return False
        seq = buf[pos:] + buf[:pos]  # oldest..newest, cand at index h
        before = seq[:h]
        after = seq[h + 1 :]
        return (
            cand >= max(before)
            and cand > max(after)
            and cand - min(before) >= prom
            and cand - min(after) >= prom
        )
