"""Record the contact-state estimator's inputs at rest and derive its detection settings from their noise.

``python -m skillspec.episode.estimator_noise TASK [TASK ...] [--seeds 3] [--realism franka]
[--skill skills/estimator_calibration.yaml] [--compare skills/insertion_bt.yaml] [--keep-reflex]``

Runs the calibration skill (``skills/estimator_calibration.yaml``: a 5 s free-space hold with the Table I
impedance, contact, a 5 s steady axial push with a_z) on each task and seed through the ordinary episode
runner, takes the last ``--tail`` seconds of the hold (``HoldFree``) and of the push (``PushSteady``) from
the trace (a phase cut short or not at rest, e.g. the peg sliding in during the push, is skipped and
named), and prints for x_z, v_z and f_res_z (the exact values the estimator is fed, trace columns
``x_task[:, 2]``, ``v_task[:, 2]``, ``f_res_z``) the noise statistics of
:mod:`skillspec.estimation.noise_stats` in the units of the estimator's settings, then the settings the
noise rule derives from the worst case, next to those of ``--compare`` (the shipped skill).

The reflex is off by default (``--keep-reflex`` keeps the task's): it changes no signal before it
fires, and an impact that trips it would end the recording before the push.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from skillspec.backends.task_loader import load_task
from skillspec.compiler import load_skill
from skillspec.episode.episode import Episode
from skillspec.episode.trace import Trace
from skillspec.estimation.noise_stats import (
    REST_TRAVEL,
    SignalStats,
    derived_settings,
    filtered,
    signal_stats,
    travel,
    worst,
)
from skillspec.io.errors import SpecErrors
from skillspec.model.realism import with_realism
from skillspec.model.skill import EstimatorSpec
from skillspec.model.task import TaskSpec

ROOT = Path(__file__).resolve().parents[2]
CALIBRATION_SKILL = ROOT / "skills" / "estimator_calibration.yaml"

#: rest segments of the calibration skill: trace leaf name -> what it is
SEGMENTS = {"HoldFree": "free space", "PushSteady": "steady push"}
#: the estimator's inputs: name -> (trace column, component or None), unit for printing, its scale
SIGNALS = {"x_z": ("x_task", 2, "um", 1e6), "v_z": ("v_task", 2, "um/s", 1e6), "f_res_z": ("f_res_z", None, "mN", 1e3)}


@dataclass(frozen=True)
class SegmentNoise:
    """The noise of the three inputs over the tail of one rest segment of one episode."""

    task: str
    seed: int
    segment: str
    signals: dict[str, SignalStats]


def calibration_task(task: TaskSpec, realism: str | None = None, keep_reflex: bool = False) -> TaskSpec:
    """The task with its realism section (or ``realism`` preset) and, unless ``keep_reflex``, no reflex."""
    section = task.realism.model_dump(exclude_unset=True)
    if realism is not None:
        section = {"preset": realism}
    if not keep_reflex:
        section["reflex"] = None
    return with_realism(task, **section)


def signal(trace: Trace, name: str) -> np.ndarray:
    """One estimator input over the whole trace, one sample per tick (SI units)."""
    column, component, _unit, _scale = SIGNALS[name]
    data = trace[column]
    return np.asarray(data if component is None else data[:, component], dtype=float)


def segment_noise(trace: Trace, leaf: str, estimator: EstimatorSpec, dt: float,
                  tail_s: float) -> dict[str, SignalStats]:
    """Noise statistics of the last ``tail_s`` seconds of the ticks on which ``leaf`` was active.

    The signals are filtered over the whole trace first (as the estimator's streaming filter would be),
    then cut, so the segment's first filtered samples have their true history.

    Raises:
        ValueError: the leaf ran for less than ``tail_s`` (e.g. a reflex ended the episode), or the peg was
            not at rest: the filtered x_z travelled REST_TRAVEL or more over the tail (it slid in).
    """
    names = list(trace.meta["leaf_names"])
    if leaf not in names:
        raise ValueError(f"the trace has no leaf '{leaf}' (leaves: {', '.join(names)})")
    ticks = np.flatnonzero(trace["leaf"] == names.index(leaf))
    n = round(tail_s / dt)
    if len(ticks) < n or n < 3 or ticks[-1] - ticks[-n] != n - 1:
        raise ValueError(f"'{leaf}' ran for {len(ticks) * dt:.3f} s, less than the {tail_s:g} s analysed "
                         f"(episode outcome: {trace.meta['result'].get('outcome')})")
    cut = ticks[-n:]
    window = max(2, round(estimator.window / dt))
    out = {}
    for name in SIGNALS:
        raw = signal(trace, name)
        filt = filtered(raw, estimator.filter_length)
        if name == "x_z" and travel(filt[cut]) >= REST_TRAVEL:
            raise ValueError(f"not at rest: x_z travelled {travel(filt[cut]) * 1e3:.3f} mm over the last "
                             f"{tail_s:g} s of '{leaf}' (limit {REST_TRAVEL * 1e3:g} mm)")
        out[name] = signal_stats(raw[cut], filt[cut], dt, window)
    return out


def measure(tasks: Sequence[TaskSpec], seeds: Sequence[int], skill_path: str | Path = CALIBRATION_SKILL,
            tail_s: float = 2.0) -> tuple[list[SegmentNoise], list[str]]:
    """Run the calibration skill on every task and seed: the noise of each rest segment's tail, and why
    a segment was skipped (too short, or the peg was moving: e.g. it slid in during the push).

    Raises:
        ValueError: a kind of segment is missing from every episode.
    """
    skill = load_skill(skill_path)
    rows, skipped = [], []
    for task in tasks:
        episode = Episode.assemble(skill, task)  # once per task: every seed runs on it
        for seed in seeds:
            result = episode.run(seed)
            dt = task.physics.control_period
            for leaf, what in SEGMENTS.items():
                try:
                    noise = segment_noise(result.trace, leaf, skill.estimator, dt, tail_s)
                except ValueError as exc:
                    skipped.append(f"{task.name} seed {seed} {what}: {exc}")
                    continue
                rows.append(SegmentNoise(task.name, seed, leaf, noise))
    missing = [what for leaf, what in SEGMENTS.items() if not any(r.segment == leaf for r in rows)]
    if missing:
        raise ValueError(f"no {' and no '.join(missing)} segment in any episode: " + "; ".join(skipped))
    return rows, skipped


def worst_case(rows: Sequence[SegmentNoise]) -> dict[str, SignalStats]:
    """Per input, the worst case over every segment and seed (:func:`noise_stats.worst`)."""
    return {name: worst(r.signals[name] for r in rows) for name in SIGNALS}


def _line(label: str, stats: dict[str, SignalStats]) -> str:
    x, v, f = stats["x_z"], stats["v_z"], stats["f_res_z"]
    return (f"| {label} | {f.std * 1e3:.3f} | {f.peak_to_peak * 1e3:.3f} | {f.spectrum_peak:.0f} | "
            f"{f.maxima_interval * 1e3:.1f} | {x.std * 1e6:.4f} | {x.window_std_max * 1e6:.4f} | "
            f"{v.std * 1e6:.3f} | {v.peak_to_peak * 1e6:.3f} | {v.spectrum_peak:.0f} |")


def report(rows: Sequence[SegmentNoise], estimator: EstimatorSpec, dt: float, title: str,
           skipped: Sequence[str] = ()) -> str:
    """The markdown tables: noise per segment, the worst case, the derived vs the compared settings."""
    lines = [title, "",
             "| segment | f_res_z std [mN] | f_res_z p-p [mN] | f_res_z spectrum peak [Hz] | f_res_z maxima "
             "interval [ms] | x_z std [um] | x_z max 1-window std [um] | v_z std [um/s] | v_z p-p [um/s] | "
             "v_z spectrum peak [Hz] |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(_line(f"{r.task} seed {r.seed} {SEGMENTS[r.segment]}", r.signals))
    for leaf, what in SEGMENTS.items():
        lines.append(_line(f"**worst, {what}**", worst_case([r for r in rows if r.segment == leaf])))
    overall = worst_case(rows)
    lines.append(_line("**worst, all**", overall))
    lines.append("")
    lines.append("(filtered signals except the spectrum peak, which is of the raw samples above 1 Hz)")
    lines += [f"skipped: {why}" for why in skipped]
    derived = derived_settings(overall["f_res_z"], overall["x_z"], overall["v_z"], estimator.z_threshold, dt)
    units = {"local_max_window": "s", "local_max_prominence": "N", "z_min_std": "m", "v_ref_unstuck": "m/s"}
    lines += ["", "| setting | noise rule | compared skill |", "|---|---|---|"]
    for name, value in derived.items():
        lines.append(f"| `{name}` [{units[name]}] | {value:.3g} | {getattr(estimator, name):.3g} |")
    return "\n".join(lines)


def main(argv: Sequence[str] | None = None) -> int:
    """The command line; returns the exit status (1 on bad input, with a one-line message)."""
    parser = argparse.ArgumentParser(prog="python -m skillspec.episode.estimator_noise",
                                     description=__doc__.splitlines()[0])
    parser.add_argument("tasks", nargs="+", help="task files")
    parser.add_argument("--seeds", type=int, default=3, help="seeds 0..N-1 (default 3)")
    parser.add_argument("--realism", choices=("ideal", "franka"), help="use this preset instead of the task's")
    parser.add_argument("--skill", default=str(CALIBRATION_SKILL), help="calibration skill")
    parser.add_argument("--compare", default=str(ROOT / "skills" / "insertion_bt.yaml"),
                        help="skill whose estimator settings are shown beside the derived ones")
    parser.add_argument("--tail", type=float, default=2.0, help="seconds analysed at the end of each segment")
    parser.add_argument("--keep-reflex", action="store_true", help="keep the task's reflex")
    args = parser.parse_args(argv)
    try:
        if not 1 <= args.seeds <= 1000 or not 0.1 <= args.tail <= 10.0:
            raise ValueError("--seeds must be in 1..1000 and --tail in 0.1..10 s")
        tasks = [calibration_task(load_task(t), args.realism, args.keep_reflex) for t in args.tasks]
        compare = load_skill(args.compare).estimator
        rows, skipped = measure(tasks, range(args.seeds), args.skill, args.tail)
    except (SpecErrors, OSError, ValueError) as exc:
        print(f"skillspec: {exc}", file=sys.stderr)
        return 1
    presets = ", ".join(sorted({t.realism.preset for t in tasks}))
    print(report(rows, compare, tasks[0].physics.control_period,
                 f"Estimator input noise at rest: {', '.join(t.name for t in tasks)}, seeds 0-{args.seeds - 1}, "
                 f"realism {presets}{'' if args.keep_reflex else ' (reflex off)'}, last {args.tail:g} s of "
                 "each segment", skipped))
    return 0


if __name__ == "__main__":
    # imported here: only the entry point loads the installed plugins (a task may use their peg kinds)
    from skillspec.plugins.module_main import run_module_main

    run_module_main(main, "skillspec")
