"""Physics-fidelity measurements of a task's compiled scene (used by the tests and docs/backend.md).

* :func:`wall_gaps`: the actual gap between each hole wall and the centred peg, from the compiled geoms.
* :func:`press_against_wall`: worst peg-hole penetration while the peg is pushed sideways with a force.
* :func:`slide_to_bottom`: time for a well-aligned peg pushed with a constant force to reach the bottom.
* :func:`wiggle_insertion`: a plain Python loop (no behavior tree) of approach, contact and the Lissajous
  wiggle of paper Eq. 3, returning when the peg is inserted.

* :func:`convergence_sweep`: :func:`wiggle_insertion` over substeps x contact softness (solref time
  constant) on many seeds: success rate, median time and peak forces with their per-seed spread.

Run ``python -m skillspec.backends.diagnostics skills/tasks/object_a.yaml ...`` for a report, and
``python -m skillspec.backends.diagnostics sweep TASK [TASK ...] [--seeds 20] [--substeps 1,2,4]
[--solref 0.002,0.004,0.008] [--realism ideal]`` for the convergence table of docs/backend.md, and
``python -m skillspec.backends.diagnostics grasp [TASK...]`` for the compliant grasp of each task.
"""

from __future__ import annotations

import argparse
import math
from collections.abc import Callable
from dataclasses import dataclass, field

import mujoco
import numpy as np

from skillspec.backends.base import RobotState
from skillspec.backends.grasp import ELASTIC_JOINTS, grasp_dynamics
from skillspec.backends.mujoco_franka import MujocoFrankaBackend, SimulationDiverged
from skillspec.backends.scene import build_scene_spec
from skillspec.backends.task_loader import load_task
from skillspec.control._impedance_kernel import lissajous
from skillspec.control.command import ImpedanceCommand
from skillspec.control.impedance import CartesianImpedanceController
from skillspec.model.bounds import SOLREF_TIMECONST_MAX
from skillspec.model.realism import PRESETS, with_realism
from skillspec.model.task import PhysicsSpec, TaskSpec

TABLE_I = {
    "stiffness": np.array([523.907, 523.907, 523.907, 24.984, 24.984, 24.984]),
    "amplitude": np.array([1.792, 2.360, 4.931, 0.766, 0.906, 3.228]),
    "phase": np.array([-0.078, 0.776, 0.0, -1.562, 0.610, -0.119]),
    "frequency": np.array([2.179, 1.561, 0.0, 0.718, 0.720, 0.143]),
}
"""Paper Table I (Object A, learned): K (N/m, Nm/rad), a (N, Nm), phi (rad), f (Hz); z entries: push only."""


WIGGLE_DAMPING = np.array([60.0, 60.0, 60.0, 2.0, 2.0, 2.0])
"""Damping during wiggle/push, Ns/m and Nms/rad (explicit because the axial stiffness is zero)."""


def _translate(z: float) -> np.ndarray:
    t = np.eye(4)
    t[2, 3] = z
    return t


def tcp_frame(backend: MujocoFrankaBackend) -> np.ndarray:
    """Current 4x4 TCP pose from the simulator."""
    d, site = backend.data, backend.compiled.tcp_site
    t = np.eye(4)
    t[:3, :3] = d.site_xmat[site].reshape(3, 3)
    t[:3, 3] = d.site_xpos[site]
    return t


def wall_gaps(backend: MujocoFrankaBackend, task: TaskSpec) -> np.ndarray:
    """Gap (m) between each hole wall geom and the nearest peg geom with the peg centred in the hole.

    The hole is moved so the peg sits, perfectly aligned, at half the hole depth; every wall should be
    exactly ``clearance / 2`` away. Uses mj_geomDistance on the compiled geoms (what MuJoCo collides).
    """
    backend.reset(task, seed=0)
    m, d, c = backend.model, backend.data, backend.compiled
    backend.set_hole_pose(tcp_frame(backend) @ _translate(-task.hole.depth / 2))
    mujoco.mj_forward(m, d)
    walls = [g for g in c.hole_geoms if m.geom(g).name.startswith(("hole_wall", "fixture_"))]
    gaps = np.array(
        [min(mujoco.mj_geomDistance(m, d, int(p), int(w), 0.01, None) for p in c.peg_geoms) for w in walls]
    )
    backend.reset(task, seed=0)
    return gaps


def _hold_command(state: RobotState, stiffness: np.ndarray) -> ImpedanceCommand:
    return ImpedanceCommand(
        position_d=state.ee_position.copy(),
        rotation_d=state.ee_rotation.copy(),
        stiffness=stiffness.astype(float).copy(),
        q_nullspace=state.q.copy(),
    )


def place_peg_in_hole(
    backend: MujocoFrankaBackend, task: TaskSpec, depth: float, lateral: tuple[float, float] = (0.0, 0.0)
) -> RobotState:
    """Reset and move the true hole so the aligned peg tip is at ``depth`` m (and ``lateral`` m off-axis)."""
    state = backend.reset(task, seed=0)
    offset = np.eye(4)
    offset[:3, 3] = [-lateral[0], -lateral[1], -depth]
    backend.hole_frame_true = tcp_frame(backend) @ offset
    backend.set_hole_pose(backend.hole_frame_true)
    mujoco.mj_forward(backend.model, backend.data)
    return state


@dataclass
class PressResult:
    """Outcome of :func:`press_against_wall`."""

    max_penetration: float
    """deepest contact penetration seen while pressing, m"""
    mean_penetration: float
    """mean over the last half of the push of the deepest penetration, m"""
    contact_force: float
    """ground-truth lateral contact force at the end, N"""
    estimated_force: float
    """lateral force of the Franka-like estimate wrench_ext_hat at the end, N"""


def press_against_wall(
    backend: MujocoFrankaBackend,
    task: TaskSpec,
    force: float = 20.0,
    direction: tuple[float, float] = (1.0, 0.0),
    duration: float = 1.0,
) -> PressResult:
    """Push the peg (inserted to half depth) sideways against a wall with ``force`` N; measure penetration.

    ``direction`` is a unit vector in the hole's x-y plane. The controller holds orientation and depth
    and has zero lateral stiffness; the feed-forward force ramps up over 0.1 s (torque-rate limit).
    """
    state = place_peg_in_hole(backend, task, task.hole.depth / 2)
    ctl = CartesianImpedanceController(backend.pin_model, backend.tcp_frame)
    cmd = _hold_command(state, np.array([0.0, 0.0, 500.0, 30.0, 30.0, 30.0]))
    frame = backend.hole_frame_true
    push = frame[:3, :3] @ np.array([direction[0], direction[1], 0.0])
    steps = int(duration / backend.dt)
    worst, late = 0.0, []
    for i in range(steps):
        cmd.wrench_ff[:3] = push * force * min(1.0, i * backend.dt / 0.1)
        state = backend.step(ctl.torque(state, cmd))
        pen = backend.penetration()
        worst = max(worst, pen)
        if i > steps // 2:
            late.append(pen)
    lateral = frame[:3, :3].T @ state.contact_wrench_true[:3]
    estimated = frame[:3, :3].T @ state.wrench_ext_hat[:3]
    return PressResult(
        worst, float(np.mean(late)), float(np.hypot(lateral[0], lateral[1])), float(np.hypot(*estimated[:2]))
    )


def slide_to_bottom(
    backend: MujocoFrankaBackend, task: TaskSpec, push: float = 4.931, timeout: float = 5.0
) -> float | None:
    """Time (s) for a well-aligned peg, tip 1 mm into the hole, pushed with ``push`` N to reach the bottom.

    Lateral and rotational stiffness hold the alignment ([523.9 N/m, 25 Nm/rad] as Table I); zero
    stiffness along the hole axis so only the feed-forward pushes. Returns None on timeout.
    """
    state = place_peg_in_hole(backend, task, 0.001)
    ctl = CartesianImpedanceController(backend.pin_model, backend.tcp_frame)
    cmd = _hold_command(state, np.array([523.907, 523.907, 0.0, 24.984, 24.984, 24.984]))
    axis = backend.hole_frame_true[:3, 2]
    cmd.wrench_ff[:3] = axis * push
    cmd.damping = 2.0 * np.sqrt(np.maximum(cmd.stiffness, 100.0) * 2.0)  # some z damping to limit impact
    for _ in range(int(timeout / backend.dt)):
        state = backend.step(ctl.torque(state, cmd))
        if backend.insertion_depth() >= task.hole.depth - 2e-4:
            return state.time
    return None


@dataclass
class WiggleResult:
    """Outcome of :func:`wiggle_insertion`."""

    inserted: bool
    time: float
    """sim time at success or the end, s"""
    contact_time: float
    """sim time the peg first touched, s"""
    depth: float
    """final insertion depth, m"""
    max_contact_force: float
    """largest ground-truth contact force, N"""
    violations: dict[str, int]
    max_penetration: float = 0.0
    """deepest peg-hole contact penetration of the episode, m (the step kernel's, every substep)"""


def wiggle_insertion(
    backend: MujocoFrankaBackend,
    task: TaskSpec,
    seed: int,
    params: dict[str, np.ndarray] | None = None,
    approach_speed: float = 0.02,
    contact_force: float = 3.0,
    time_limit: float | None = None,
    push_after_entry: bool = True,
) -> WiggleResult:
    """Approach, contact and Lissajous wiggle (paper Eq. 3) in a plain loop, until inserted or timeout.

    Phases: approach the nominal hole top at ``approach_speed`` m/s; on contact (estimated external
    force along the hole axis > ``contact_force`` N, tared at the start, or 2 mm below the nominal top) switch
    to the wiggle:
    K from ``params`` (default Table I), set-point at the contact pose, F_ff = Eq. 3 expressed in the
    nominal task frame, constant push a_z along the hole axis. With ``push_after_entry`` the wiggle stops
    once the TCP has descended ``chamfer + 0.5 mm`` below the contact height (what the skill can measure,
    standing in for the BT's Aligned condition): the set-point moves to the current pose and only the
    constant push a_z remains. Success: depth >= task.inserted_depth.
    """
    p = TABLE_I if params is None else params
    limit = task.time_limit if time_limit is None else time_limit
    state = backend.reset(task, seed)
    tare = state.wrench_ext_hat[:3].copy()  # the at-rest reading, zeroed as the skills do (wrench_tare)
    ctl = CartesianImpedanceController(backend.pin_model, backend.tcp_frame)
    nominal = backend.hole_frame_nominal
    rot = nominal[:3, :3]
    cmd = _hold_command(state, np.array([1000.0, 1000.0, 1000.0, 40.0, 40.0, 40.0]))
    start = state.ee_position.copy()
    target = nominal[:3, 3] + rot[:, 2] * 0.003  # aim 3 mm below the nominal top: contact makes it stop
    t_contact, wiggle_t0, max_f = -1.0, 0.0, 0.0
    z_contact, pushing = 0.0, False
    entry = task.hole.chamfer + 0.0005
    # Eq. 3 takes the five oscillating axes (x, y, rx, ry, rz); the z entry of the 6-vectors is the push
    amplitude, frequency, phase = (np.delete(p[k], 2) for k in ("amplitude", "frequency", "phase"))
    steps = int(limit / backend.dt)
    for _ in range(steps):
        t = state.time
        if t_contact < 0:
            dist = np.linalg.norm(target - start)
            s = min(1.0, approach_speed * t / dist)
            cmd.position_d = start + s * (target - start)
            f_axis = -(state.wrench_ext_hat[:3] - tare) @ rot[:, 2]  # environment pushes back against the axis
            depth_nom = (state.ee_position - nominal[:3, 3]) @ rot[:, 2]
            if f_axis > contact_force or depth_nom > 0.002:
                t_contact, wiggle_t0 = t, t
                # Table I stiffness, but none along the hole axis: the push is exactly a_z (a spring
                # to the contact height would cancel it after a_z / K = 9 mm).
                cmd.stiffness = p["stiffness"].astype(float).copy()
                # K is diagonal in the base frame: zero the base axis that carries the hole axis (exact for
                # holes whose axis is a base axis, as in all task files).
                cmd.stiffness[:3] *= np.abs(rot[:, 2]) < 0.5
                cmd.damping = WIGGLE_DAMPING.copy()
                cmd.position_d = state.ee_position.copy()
                z_contact = depth_nom
        elif (
            not pushing
            and push_after_entry
            and (state.ee_position - nominal[:3, 3]) @ rot[:, 2] - z_contact > entry
        ):
            # Entered past the chamfer: stop wiggling, hold the current position (orientation set-point
            # stays the nominal one) and keep only the constant push.
            pushing = True
            cmd.position_d = state.ee_position.copy()
            cmd.wrench_ff[:] = 0.0
            cmd.wrench_ff[:3] = rot[:, 2] * p["amplitude"][2]
        elif not pushing:
            local = np.empty(6)  # Eq. 3 (the Wiggle primitive's formula; its kernel, as backends sit upstream of primitives)
            lissajous(t - wiggle_t0, amplitude, frequency, phase, p["amplitude"][2], local)
            cmd.wrench_ff[:3] = rot @ local[:3]
            cmd.wrench_ff[3:] = rot @ local[3:]
        state = backend.step(ctl.torque(state, cmd))
        max_f = max(max_f, float(np.linalg.norm(state.contact_wrench_true[:3])))
        if backend.insertion_depth() >= task.inserted_depth:
            return WiggleResult(True, state.time, t_contact, backend.insertion_depth(), max_f,
                                dict(backend.limit_violations), backend.wall_penetration[1])
    return WiggleResult(False, state.time, t_contact, backend.insertion_depth(), max_f,
                        dict(backend.limit_violations), backend.wall_penetration[1])


def report(paths: list[str]) -> None:
    """Print clearance, penetration, slide and wiggle numbers for each task file, under the task's realism
    with the reflex off, as the sweep: the figures measure the contact simulation, and a reflex would end
    the measurement that provokes it (object C's slide reads 103 N at the 100 N threshold)."""
    backend = MujocoFrankaBackend()
    tasks = [load_task(path) for path in paths]  # every file checked before the first measurement runs
    print("each task's realism with the reflex off (the contact simulation is measured)")
    for task in tasks:
        task = with_realism(task, **{**task.realism.model_dump(), "reflex": None})
        gaps = wall_gaps(backend, task)
        if task.hole.kind == "mjcf":  # a user's fixture: its clearance is measured, not built
            print(f"{task.name}: MJCF fixture {task.hole.fixture.file}: measured clearance "
                  f"{2 * gaps.min() * 1e6:.2f} um (twice the nearest fixture geom's gap to the centred peg; "
                  f"declared {task.hole.clearance * 1e6:.2f} um); gaps per fixture geom "
                  f"{np.round(np.sort(gaps) * 1e6, 2).tolist()} um")
        press = press_against_wall(backend, task)
        slide = slide_to_bottom(backend, task)
        print(
            f"{task.name}: clearance/2 {task.hole.clearance / 2 * 1e6:.2f} um, wall gaps "
            f"[{gaps.min() * 1e6:.4f}, {gaps.max() * 1e6:.4f}] um; 20 N press: max penetration "
            f"{press.max_penetration * 1e6:.2f} um (mean {press.mean_penetration * 1e6:.2f} um, "
            f"F {press.contact_force:.1f} N); slide to bottom at 4.931 N: {slide} s"
        )
        for seed in range(3):
            w = wiggle_insertion(backend, task, seed)
            print(
                f"  seed {seed}: offset {np.round(backend.hole_offset[0] * 1e3, 3)} mm, inserted {w.inserted} "
                f"t {w.time:.2f} s (contact {w.contact_time:.2f} s) depth {w.depth * 1e3:.2f} mm "
                f"Fmax {w.max_contact_force:.1f} N {w.violations}"
            )


@dataclass
class SweepRow:
    """One (substeps, solref time constant) cell of :func:`convergence_sweep`."""

    substeps: int
    timeconst: float  # s; negative: MuJoCo's direct form, -stiffness (1/s^2), see convergence_sweep
    successes: int
    episodes: int
    times: np.ndarray  # s, of the successful episodes
    peak_forces: np.ndarray  # N, max |true contact force| per episode
    penetrations: np.ndarray = field(default_factory=lambda: np.zeros(0))  # m, deepest per finished episode
    diverged: int = 0  # episodes the simulation diverged in

    def line(self) -> str:
        t = self.times
        q = np.percentile(t, [25, 50, 75]) if len(t) else (np.nan,) * 3
        f = np.percentile(self.peak_forces, [25, 50, 75]) if len(self.peak_forces) else (np.nan,) * 3
        fmax = self.peak_forces.max() if len(self.peak_forces) else np.nan
        p = np.percentile(self.penetrations, [50, 100]) * 1e6 if len(self.penetrations) else (np.nan,) * 2
        ref = (f"{self.timeconst * 1e3:.0f}" if self.timeconst > 0
               else f"direct k = {-self.timeconst:.3g}/s^2 (= {1e3 / math.sqrt(-self.timeconst):.2f})")
        div = f" ({self.diverged} diverged)" if self.diverged else ""
        return (f"| {self.substeps} | {ref} | {self.successes}/{self.episodes}{div} | {q[1]:.2f} "
                f"({q[0]:.2f}-{q[2]:.2f}) | {f[1]:.0f} ({f[0]:.0f}-{f[2]:.0f}) | {fmax:.0f} | {p[0]:.1f} | {p[1]:.1f} |")


def convergence_sweep(task: TaskSpec, seeds: range, substeps: list[int], timeconsts: list[float],
                      realism: str = "ideal", grasp: bool = False) -> list[SweepRow]:
    """:func:`wiggle_insertion` (Table I) on ``seeds`` for every substeps x solref time constant (s).

    ``realism`` is the preset the sweep runs under, with the reflex off (the sweep measures the contact
    simulation; a reflex would end the episodes it measures); ``grasp`` adds the franka preset's compliant
    grasp to it (``ideal`` + grasp isolates the grasp's numerics: the plain loop's fixed approach target
    does not reach the hole under franka's gravity-model error).

    A negative entry ``-k`` of ``timeconsts`` runs MuJoCo's direct form ``solref = (-k, -2 sqrt(k))`` (stiffness
    k in 1/s^2, critically damped, the same mass-normalised law: k = 1/tau^2), which the task files do not
    accept: the sweep measures whether a stiffer contact than the 2 x timestep floor stays stable. An episode
    that diverges is counted, not raised.
    """
    extra = {"grasp": PRESETS["franka"]["grasp"]} if grasp else {}
    rows = []
    backend = MujocoFrankaBackend()
    for n in substeps:
        for tc in timeconsts:
            if 0 < tc < 2.0 * task.physics.control_period / n - 1e-15:
                continue  # MuJoCo's floor (2 x timestep): the task validation refuses it
            if tc > 0:  # validated (model_copy would skip the solref >= 2 x timestep check)
                physics = PhysicsSpec.model_validate({**task.physics.model_dump(), "substeps": n,
                                                      "solref": (tc, task.physics.solref[1])})
            else:  # the direct form, outside what a task file accepts (see the docstring)
                base = PhysicsSpec.model_validate({**task.physics.model_dump(), "substeps": n})
                physics = base.model_copy(update={"solref": (tc, -2.0 * math.sqrt(-tc))})
            t = with_realism(task.model_copy(update={"physics": physics}), preset=realism, reflex=None, **extra)
            results, diverged = [], 0
            for s in seeds:
                try:
                    results.append(wiggle_insertion(backend, t, s))
                except SimulationDiverged:
                    diverged += 1
            rows.append(SweepRow(n, tc, sum(r.inserted for r in results), len(results) + diverged,
                                 np.array([r.time for r in results if r.inserted]),
                                 np.array([r.max_contact_force for r in results]),
                                 np.array([r.max_penetration for r in results]), diverged))
    return rows


PROG = "python -m skillspec.backends.diagnostics"
DEFAULT_TASKS = tuple(f"skills/tasks/object_{x}.yaml" for x in "abcd")
#: largest direct stiffness k, 1/s^2, a sweep accepts (1e10: a 10 us time constant, 50x below the 0.5 ms step)
DIRECT_STIFFNESS_MAX = 1e10


def _number_list(kind: type, low: float, high: float, what: str, negative: bool = False) -> Callable[[str], list]:
    """An argparse type: comma-separated numbers of ``kind``, each finite and in [low, high] (or, with
    ``negative``, in [-DIRECT_STIFFNESS_MAX, -1]: MuJoCo's direct stiffness); bad input is a usage error (exit 2)."""
    def parse(text: str) -> list:
        try:
            values = [kind(x) for x in text.split(",")]
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r}: not a comma-separated list of {what} values") from None
        for v in values:
            direct = negative and -DIRECT_STIFFNESS_MAX <= v <= -1.0
            if not (math.isfinite(v) and (low <= v <= high or direct)):
                raise argparse.ArgumentTypeError(f"{v!r}: each {what} must be in [{low:g}, {high:g}]"
                                                 + (f" or a direct stiffness in [-{DIRECT_STIFFNESS_MAX:g}, -1]"
                                                    if negative else ""))
        return values
    return parse


def _seed_count(text: str) -> int:
    """An argparse type: the number of seeds, 1..1000 (bad input is a usage error, exit 2)."""
    try:
        n = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r}: a whole number of seeds") from None
    if not 1 <= n <= 1000:
        raise argparse.ArgumentTypeError(f"{n}: the seed count must be in 1..1000")
    return n


def _sweep_main(argv: list[str]) -> None:
    parser = argparse.ArgumentParser(prog=f"{PROG} sweep")
    parser.add_argument("tasks", nargs="+", metavar="TASK", help="task files, one table each")
    parser.add_argument("--seeds", type=_seed_count, default=20, help="seeds 0..N-1 (N in 1..1000)")
    parser.add_argument("--substeps", type=_number_list(int, 1, 20, "substep count"), default=[1, 2, 4],
                        help="physics steps per control period, comma-separated (1..20, as a task file)")
    parser.add_argument("--solref", type=_number_list(float, 1e-4, SOLREF_TIMECONST_MAX, "time constant (s)",
                                                    negative=True),
                        default=[0.002, 0.004, 0.008],
                        help="contact time constants, s (1e-4 up to a task file's bound); a negative value -k: MuJoCo's direct "
                             "stiffness k, 1/s^2")
    parser.add_argument("--realism", choices=("ideal", "franka"), default="ideal")
    parser.add_argument("--grasp", action="store_true", help="add the franka preset's compliant grasp")
    args = parser.parse_args(argv)
    seeds = args.seeds
    tasks = [load_task(path) for path in args.tasks]  # every file checked before the first sweep runs
    for task in tasks:
        rows = convergence_sweep(task, range(seeds), args.substeps, args.solref, args.realism, args.grasp)
        print(f"{task.name}, plain-loop Table I wiggle, seeds 0-{seeds - 1}, realism {args.realism}"
              f"{' + compliant grasp' if args.grasp else ''} (reflex off)")
        print("| substeps | solref [ms] | success | median time [s] (p25-p75) | peak contact force [N] median "
              "(p25-p75) | max [N] | wall penetration [um] median | max |")
        print("|---|---|---|---|---|---|---|---|")
        for r in rows:
            print(r.line(), flush=True)


def grasp_table(paths: list[str]) -> list[str]:
    """Markdown rows: per task, the compliant grasp's elastic directions and slip limits (backends/grasp.py)."""
    lines = ["| task | peg mass [g] | elastic directions | rigid (too stiff for the step) | slip x, z [N] | "
             "pivot y, turn z [Nm] |", "|---|---|---|---|---|---|"]
    for path in paths:
        task = load_task(path)
        grasp = task.realism.grasp
        if grasp is None:
            lines.append(f"| {task.name} | - | welded (realism {task.realism.preset}, no grasp) | | | |")
            continue
        rigid = build_scene_spec(task).compile()
        peg = rigid.body("peg").id
        dyn = grasp_dynamics(grasp, rigid)
        names = [n.removeprefix("grasp_") for n in ELASTIC_JOINTS]
        on = ", ".join(n for n, e in zip(names, dyn.elastic, strict=True) if e) or "none"
        off = ", ".join(n for n, e in zip(names, dyn.elastic, strict=True) if not e) or "none"
        sl = dyn.slip_limits
        lines.append(f"| {task.name} | {rigid.body_mass[peg] * 1e3:.0f} | {on} | {off} | {sl[0]:.0f}, {sl[1]:.0f} | "
                     f"{sl[2]:.2f}, {sl[3]:.2f} |")
    return lines


def _tasks_parser(prog: str, description: str) -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog=prog, description=description)
    parser.add_argument("tasks", nargs="*", metavar="TASK", default=list(DEFAULT_TASKS),
                        help="task files (default: the shipped objects A-D, relative to the current folder)")
    return parser


def main(argv: list[str]) -> int:
    """``[TASK ...]``: the report; ``sweep TASK [options]``: the convergence table; ``grasp [TASK ...]``: the
    compliant grasp per task. Returns the exit status (bad input raises a located error)."""
    if argv[:1] == ["sweep"]:
        _sweep_main(argv[1:])
    elif argv[:1] == ["grasp"]:
        args = _tasks_parser(f"{PROG} grasp", "The compliant grasp of each task.").parse_args(argv[1:])
        print("\n".join(grasp_table(args.tasks)))
    else:
        description = ("Clearance, penetration, slide and plain-loop wiggle per task. Also: "
                       f"'{PROG} sweep TASK ...' (the convergence table), '{PROG} grasp [TASK ...]'.")
        report(_tasks_parser(PROG, description).parse_args(argv).tasks)
    return 0


if __name__ == "__main__":
    # imported here: only the entry point loads the installed plugins (a task may use their peg kinds)
    from skillspec.plugins.module_main import run_module_main

    run_module_main(main, PROG)
