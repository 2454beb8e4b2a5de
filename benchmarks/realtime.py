"""Real-time budget of the control stack: per-tick compute in a wall-clock-paced 1 kHz loop (issue 15).

Usage: .venv/bin/python benchmarks/realtime.py [--seconds 60] [--gc on frozen off] [--franky]
       [--unpaced-seconds 12] [--spin]
       .venv/bin/python benchmarks/realtime.py --slowest-ticks 8 [--replays 10]
       .venv/bin/python benchmarks/realtime.py --franky-only [--cores 0:1]

What is measured:

* The real :func:`run_episode` loop (context + estimator + tree with its primitives + controller +
  monitor/trace) driven by a **replay backend**: the RobotStates of a recorded MuJoCo episode (BT,
  Object A, seed 0: the same ticks, so the tree takes the same path) are handed out one per 1 ms
  deadline of the wall clock (sleep to 150 us before the deadline, then spin). No physics runs in the
  loop. The compute of a tick is the wall time from ``step`` returning a state to the next ``step``
  call: everything our stack does in one period. The episode is replayed back to back until
  ``--seconds`` of ticks have been measured, for each garbage-collector mode (``episode/collector.py``).
* ``--franky``: one BT episode on Object B through pylibfranka against franky-sim (our launcher, a
  separate process) with the franka backend: the cycles libfranka reported missed (periods > 1 ms,
  ``control_command_success_rate``) and the client-side compute from a state's arrival to our command,
  broken down (issue 23): the backend's state conversion (``_state``) and our stack's Python per tick
  (wall and CPU), the server's CPU time over the episode (/proc), and each client part timed unpaced
  on the last state (pylibfranka field reads, ``_state``, ``step`` before ``writeOnce``, and
  pylibfranka's Model calls, which are not in the loop). ``--cores S:C`` pins the server to CPU S and the
  client to CPU C.
* ``--slowest-ticks N``: the N ticks of the recorded episode with the highest mean CPU time over
  ``--replays`` unpaced replays (gc off), with their minimum: ticks that are slow in every replay are slow
  because of what the stack does there (the tree's transitions), not because of the machine.

Prints p50 / p99 / p99.9 / max in us and the ticks over 100 us / 250 us / 1 ms, of the wall time and
of this thread's CPU time (``time.thread_time_ns``) over the same interval: on a shared machine the
difference is time the OS gave to other processes, not our code's.
"""

from __future__ import annotations

import argparse
import os
import selectors
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np

from skillspec.backends.base import RobotState
from skillspec.backends.mujoco_franka import MujocoFrankaBackend
from skillspec.episode.runner import run_episode

ROOT = Path(__file__).resolve().parents[1]
SKILL = ROOT / "skills" / "insertion_bt.yaml"
SPIN = 150e-6
"""s before a deadline when the pacer stops sleeping and spins (sleep overshoots by ~50-100 us)."""


class Recorder:
    """Wraps a MujocoFrankaBackend and keeps every state it returns."""

    def __init__(self, inner: MujocoFrankaBackend) -> None:
        self.inner, self.states = inner, []

    def reset(self, task: Any, seed: int) -> RobotState:
        state = self.inner.reset(task, seed)
        self.states = [state]
        return state

    def step(self, tau: np.ndarray) -> RobotState:
        state = self.inner.step(tau)
        self.states.append(state)
        return state

    def __getattr__(self, name: str) -> Any:
        return getattr(self.inner, name)


class PacedReplay:
    """Backend protocol without physics: the recorded states, one per wall-clock millisecond.

    ``compute_ns`` gets the wall time from each ``step`` return to the next ``step`` call (ns), ``cpu_ns``
    this thread's CPU time over the same interval (ns: wall minus the time the OS ran something else).
    """

    realtime_loop = True

    def __init__(self, recorded: Recorder, compute_ns: np.ndarray, cpu_ns: np.ndarray, pace: bool = True,
                 spin: float = SPIN) -> None:
        self.pace, self.cpu_ns, self._returned_cpu, self.spin = pace, cpu_ns, 0, spin
        sim = recorded.inner
        self.dt, self.pin_model, self.tcp_frame = sim.dt, sim.pin_model, sim.tcp_frame
        self.hole_frame_nominal, self.hole_frame_true = sim.hole_frame_nominal, sim.hole_frame_true
        self._packed = [s.packed for s in recorded.states]
        self._times = [s.time for s in recorded.states]
        self._x_true = sim.tcp_in_hole(True)
        self.compute_ns, self.count = compute_ns, 0
        self.tick_index = np.zeros(len(compute_ns), dtype=np.int64)
        """Per measured tick: the index, in the recorded episode, of the state that tick computed on."""
        self._i = 0
        self._returned = 0
        self._deadline = 0.0

    limit_violations: dict[str, int] = {"torque": 0, "torque_rate": 0}
    diagnostics: dict[str, float] = {}

    def reset(self, task: Any, seed: int) -> RobotState:
        self._i = 0
        return RobotState.from_packed(self._times[0], self._packed[0].copy())

    def step(self, tau: np.ndarray) -> RobotState:
        now, cpu = time.perf_counter_ns(), time.thread_time_ns()
        if self._returned and self.count < len(self.compute_ns):
            self.compute_ns[self.count] = now - self._returned
            self.cpu_ns[self.count] = cpu - self._returned_cpu
            self.tick_index[self.count] = self._i
            self.count += 1
        if not self._returned:
            self._deadline = time.perf_counter() + self.dt
        remaining = self._deadline - time.perf_counter()
        if self.pace and remaining > self.spin:
            time.sleep(remaining - self.spin)
        while self.pace and time.perf_counter() < self._deadline:
            pass
        self._deadline += self.dt
        self._i = min(self._i + 1, len(self._packed) - 1)
        state = RobotState.from_packed(self._times[self._i], self._packed[self._i].copy())
        self._returned_cpu = time.thread_time_ns()
        self._returned = time.perf_counter_ns()
        return state

    def tcp_in_hole(self, true: bool = True) -> np.ndarray:
        return self._x_true.copy()

    def finish(self) -> None:
        self._returned = 0  # the time between episodes is set-up, not a tick


def record_episode(task: Path, seed: int) -> Recorder:
    recorder = Recorder(MujocoFrankaBackend(contact_wrench=True))
    result = run_episode(SKILL, task, seed=seed, backend=recorder, record=False)
    print(f"recorded {SKILL.name} on {task.name} seed {seed}: {result.outcome}, {result.ticks} ticks")
    return recorder


def percentiles(ns: np.ndarray) -> str:
    us = ns / 1e3
    p50, p99, p999 = np.percentile(us, [50, 99, 99.9])
    return (f"p50 {p50:6.1f}  p99 {p99:6.1f}  p99.9 {p999:6.1f}  max {us.max():7.1f} us   "
            f"> 100 us: {int(np.sum(us > 100))}, > 250 us: {int(np.sum(us > 250))}, > 1 ms: {int(np.sum(us > 1000))}")


def paced(recorded: Recorder, task: Path, seed: int, seconds: float, gc_mode: str,
          pace: bool = True, spin: float = SPIN) -> tuple[np.ndarray, np.ndarray]:
    """(wall ns, CPU ns) per tick over ``seconds`` of ticks, episodes replayed back to back."""
    n = int(seconds * 1000)
    compute, cpu = np.zeros(n, dtype=np.int64), np.zeros(n, dtype=np.int64)
    backend = PacedReplay(recorded, compute, cpu, pace, spin)
    while backend.count < n:
        run_episode(SKILL, task, seed=seed, backend=backend, gc_mode=gc_mode, record=True)
    return compute[:backend.count], cpu[:backend.count]


def tick_costs(recorded: Recorder, task: Path, seed: int, episodes: int) -> tuple[np.ndarray, np.ndarray]:
    """Per tick of the recorded episode: (mean, min) CPU us over ``episodes`` unpaced replays, gc off (NaN
    for the first tick, which is set-up, not measured). A tick that is slow in every replay is slow because
    of what the stack does there (a transition), not because of the machine."""
    n = episodes * (len(recorded.states) - 1)
    compute, cpu = np.zeros(n, dtype=np.int64), np.zeros(n, dtype=np.int64)
    backend = PacedReplay(recorded, compute, cpu, pace=False)
    for _ in range(episodes):
        run_episode(SKILL, task, seed=seed, backend=backend, gc_mode="off", record=True)
    index, us = backend.tick_index[:backend.count], cpu[:backend.count] / 1e3
    size = len(recorded.states)
    count = np.bincount(index, minlength=size)
    mean = np.where(count > 0, np.bincount(index, us, size) / np.maximum(count, 1), np.nan)
    low = np.full(size, np.inf)
    np.minimum.at(low, index, us)
    return mean, np.where(count > 0, low, np.nan)


def proc_cpu_s(pid: int) -> float:
    """CPU time (user + system, all threads) of process ``pid`` so far, s (/proc/<pid>/stat)."""
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def timed_franka_backend() -> Any:
    """A FrankaBackend subclass that times, per tick, its state conversion (``_state``: pylibfranka fields ->
    packed numpy state, Jacobian, wrench estimate) and the stack's Python between ``step`` returning and the
    next ``step`` call (tree, estimator, controller, monitor), wall and this thread's CPU, in ns."""
    from skillspec.backends.franka.backend import FrankaBackend

    class TimedFranka(FrankaBackend):
        def __init__(self, *args: Any, **kwargs: Any) -> None:
            super().__init__(*args, **kwargs)
            self.segments: dict[str, list[int]] = {k: [] for k in ("state", "state_cpu", "python", "python_cpu")}
            self._mark = (0, 0)

        def _state(self, raw: Any, tau_cmd: np.ndarray, period: float | None = None) -> RobotState:
            t0, c0 = time.perf_counter_ns(), time.thread_time_ns()
            state = super()._state(raw, tau_cmd, period)
            t1, c1 = time.perf_counter_ns(), time.thread_time_ns()
            if period is not None:
                self.segments["state"].append(t1 - t0)
                self.segments["state_cpu"].append(c1 - c0)
                self._mark = (t1, c1)
            return state

        def step(self, tau: np.ndarray) -> RobotState:
            if self._mark[0]:
                self.segments["python"].append(time.perf_counter_ns() - self._mark[0])
                self.segments["python_cpu"].append(time.thread_time_ns() - self._mark[1])
                self._mark = (0, 0)
            return super().step(tau)

    return TimedFranka


def microbench(fn: Any, n: int = 3000) -> float:
    """Median CPU-bound cost of ``fn()`` over ``n`` calls in 10 batches, us."""
    batches = []
    for _ in range(10):
        t0 = time.perf_counter_ns()
        for _ in range(n // 10):
            fn()
        batches.append((time.perf_counter_ns() - t0) / (n // 10) / 1e3)
    return float(np.median(batches))


def client_parts(backend: Any) -> dict[str, float]:
    """Unpaced cost (us, median of batches) of each part of the client's per-tick work, on the last state
    the robot sent: pylibfranka field reads (what ``_state`` reads), the whole ``_state``, the part of
    ``step`` before ``writeOnce`` (gravity, limits, the Torques command), and pylibfranka Model calls
    (mass, coriolis, zero_jacobian: not in our 1 kHz path, timed for comparison)."""
    import pinocchio as pin

    from skillspec.backends.franka.safety import limit_torque

    raw = backend._last_raw
    plf = backend._plf
    out: dict[str, float] = {}

    def fields() -> tuple[Any, ...]:
        return (raw.q, raw.dq, raw.tau_J, raw.O_T_EE, raw.O_F_ext_hat_K, raw.control_command_success_rate)

    out["pylibfranka field reads"] = microbench(fields)
    out["_state (fields -> numpy, J, wrench)"] = microbench(lambda: backend._state(raw, np.zeros(7), 0.001))
    q, tau, last = np.array(raw.q), np.zeros(7), np.array(raw.tau_J_d)

    def pre_write() -> None:
        g = pin.computeGeneralizedGravity(backend.pin_model, backend._data, q)
        tau_d, _, _ = limit_torque(tau - g, g, last)
        plf.Torques(tau_d.tolist())

    out["step before writeOnce (gravity, limits, Torques)"] = microbench(pre_write)
    try:
        model = backend.connection.load_model()
        if not np.any(raw.O_ddP_O):
            raw.O_ddP_O = [0.0, 0.0, -9.81]
        out["Model.mass + coriolis + zero_jacobian (not per tick)"] = microbench(
            lambda: (model.mass(raw), model.coriolis(raw), model.zero_jacobian(raw)), 1000)
    except Exception as exc:  # noqa: BLE001 (a report line, not the measurement's point)
        print(f"  (Model calls not timed: {exc})")
    return out


def pin_process(pid: int, cpus: set[int]) -> None:
    """Restrict every thread of process ``pid`` (``/proc/<pid>/task``) to ``cpus``."""
    for tid in os.listdir(f"/proc/{pid}/task"):
        os.sched_setaffinity(int(tid), cpus)


def franky_episode(task: Path, seed: int, cores: tuple[int, int] | None = None) -> dict[str, Any]:
    """One BT episode through pylibfranka against our franky-sim launcher (a separate process), with the
    client's per-tick segments, the server's CPU time over the episode and the client parts' unpaced cost.

    ``cores``: (server CPU, client CPU): each process and its threads pinned to a core of its own, as on a
    robot, where the simulator's work is the robot controller's and our PC's core is ours (None: the OS
    schedules both over every core)."""
    pid = os.getpid()  # a loopback address of our own: libfranka's port 1337 is fixed
    client_cpus = os.sched_getaffinity(0)  # restored after a pinned episode
    host = f"127.{(pid >> 16) & 255}.{(pid >> 8) & 255}.{(pid & 255) or 1}"
    with tempfile.TemporaryDirectory() as tmp:
        cmd = [sys.executable, "-m", "skillspec.backends.franka.sim_server", "--task", str(task),
               "--seed", str(seed), "--hostname", host, "--ground-truth", str(Path(tmp) / "truth.json")]
        proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True,
                                env={**os.environ, "PYTHONPATH": str(ROOT)})
        try:
            with selectors.DefaultSelector() as sel:
                sel.register(proc.stdout, selectors.EVENT_READ)
                if not sel.select(timeout=90) or not proc.stdout.readline().startswith("READY"):
                    raise RuntimeError("franky-sim launcher did not start")
            if cores is not None:
                pin_process(proc.pid, {cores[0]})
                pin_process(os.getpid(), {cores[1]})
            backend = timed_franka_backend()(host, 60.0, realtime="ignore")
            server0, client0, wall0 = proc_cpu_s(proc.pid), os.times(), time.perf_counter()
            result = run_episode(SKILL, task, seed=seed, backend=backend, t_max=15.0)
            server1, client1, wall1 = proc_cpu_s(proc.pid), os.times(), time.perf_counter()
            segments = {k: np.asarray(v) for k, v in backend.segments.items()}  # before client_parts adds to them
            parts = client_parts(backend)
            client_cpu = (client1.user - client0.user) + (client1.system - client0.system)
            return {"outcome": result.outcome, "t_exe": result.t_exe, **result.backend,
                    "segments": segments, "parts": parts,
                    "server_cpu_s": server1 - server0, "client_cpu_s": client_cpu, "wall_s": wall1 - wall0}
        finally:
            proc.send_signal(signal.SIGTERM)
            proc.wait(timeout=15)
            if cores is not None:
                pin_process(os.getpid(), client_cpus)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--task", type=Path, default=ROOT / "skills" / "tasks" / "object_a.yaml")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--seconds", type=float, default=60.0, help="measured ticks per gc mode, s")
    parser.add_argument("--gc", nargs="+", default=["on", "frozen", "off"])
    parser.add_argument("--franky", action="store_true", help="also run one episode against franky-sim")
    parser.add_argument("--franky-only", action="store_true", help="only the franky-sim episode")
    parser.add_argument("--spin", action="store_true",
                        help="pace by spinning the whole period instead of sleeping (keeps the core and its caches)")
    parser.add_argument("--slowest-ticks", type=int, default=0, metavar="N",
                        help="only: the N slowest ticks of the episode by mean CPU time, unpaced, gc off, over "
                             "--replays replays (which ticks are slow every time)")
    parser.add_argument("--replays", type=int, default=10)
    parser.add_argument("--cores", default=None, metavar="SERVER:CLIENT",
                        help="franky-sim: pin the server and the client to these CPUs (e.g. 0:1)")
    parser.add_argument("--unpaced-seconds", type=float, default=12.0,
                        help="also the same loop unpaced (no sleep: the issue's baseline), s per mode; 0: skip")
    args = parser.parse_args()
    if args.franky_only:
        args.gc, args.unpaced_seconds, args.franky = [], 0.0, True
    recorded = record_episode(args.task, args.seed) if args.gc else None
    if args.slowest_ticks:
        mean, low = tick_costs(recorded, args.task, args.seed, args.replays)
        p50, p99 = np.nanpercentile(mean, [50, 99])
        slowest = np.argsort(np.nan_to_num(mean, nan=-1.0))[::-1][:args.slowest_ticks]
        print(f"unpaced, gc off, {args.replays} replays: median tick {p50:.1f} us CPU, p99 {p99:.1f} (of the "
              f"ticks' means); the {args.slowest_ticks} slowest ticks by mean (tick: mean / min us CPU):")
        print("  " + ", ".join(f"{i}: {mean[i]:.1f} / {low[i]:.1f}" for i in slowest))
        return
    if args.gc:
        print(f"paced 1 kHz loop, {args.seconds:g} s per mode, compute per tick (tree + estimator + controller + "
              "context + monitor/trace; no physics):")
    for mode in args.gc:
        ns, cpu = paced(recorded, args.task, args.seed, args.seconds, mode, spin=1.0 if args.spin else SPIN)
        print(f"  gc {mode:6s} {len(ns):6d} ticks  wall {percentiles(ns)}", flush=True)
        print(f"  {'':27s}cpu  {percentiles(cpu)}", flush=True)
    if args.unpaced_seconds > 0:
        print(f"unpaced (ticks back to back, as the issue's baseline), {args.unpaced_seconds:g} s of ticks per mode:")
        for mode in args.gc:
            ns, cpu = paced(recorded, args.task, args.seed, args.unpaced_seconds, mode, pace=False)
            print(f"  gc {mode:6s} {len(ns):6d} ticks  wall {percentiles(ns)}", flush=True)
            print(f"  {'':27s}cpu  {percentiles(cpu)}", flush=True)
    if args.franky:
        task_b = ROOT / "skills" / "tasks" / "object_b.yaml"
        print(f"franky-sim, BT on object_b seed 0 (load average {os.getloadavg()[0]:.2f} before):", flush=True)
        cores = tuple(int(c) for c in args.cores.split(":")) if args.cores else None
        if cores:
            print(f"  server pinned to CPU {cores[0]}, client to CPU {cores[1]}")
        d = franky_episode(task_b, 0, cores)
        print(f"  {d['outcome']} in {d['t_exe']:.3f} s, {d['ticks']:.0f} ticks; libfranka: missed cycles "
              f"{d['missed_cycles']:.0f}, min control_command_success_rate {d['min_success_rate']:.3f}, late "
              f"commands (> 1 ms) {d['late_commands']:.0f}")
        print(f"  client compute per tick (state arrival -> command, wall): p50 {d['compute_p50'] * 1e6:.0f} us, "
              f"p99 {d['compute_p99'] * 1e6:.0f} us, p99.9 {d['compute_p999'] * 1e6:.0f} us, max "
              f"{d['max_compute'] * 1e6:.0f} us")
        seg = d["segments"]
        print(f"  of which _state (pylibfranka -> numpy, J, wrench)  wall {percentiles(seg['state'])}")
        print(f"  {'':49s}cpu  {percentiles(seg['state_cpu'])}")
        print(f"  of which our per-tick Python (tree, controller...) wall {percentiles(seg['python'])}")
        print(f"  {'':49s}cpu  {percentiles(seg['python_cpu'])}")
        wall_ms = d["wall_s"] * 1e3
        print(f"  CPU over the episode ({d['wall_s']:.1f} s wall): client process {d['client_cpu_s']:.2f} s "
              f"({d['client_cpu_s'] / wall_ms * 1e6:.0f} us per 1 ms period, set-up included), franky-sim server "
              f"{d['server_cpu_s']:.2f} s ({d['server_cpu_s'] / wall_ms * 1e6:.0f} us per 1 ms period)")
        print("  client parts, unpaced, median of batches:")
        for name, us in d["parts"].items():
            print(f"    {name:55s} {us:7.1f} us")
        print(f"  load average after: {os.getloadavg()[0]:.2f}")

if __name__ == "__main__":
    main()
