"""``report.md`` from the results of the experiments in one output directory.

For every claim of the paper's Sec. III: the paper's number, ours, the difference, the sample size, a 95 %
interval (Wilson for rates, seeded percentile bootstrap for differences, means and ratios), and a verdict:

- **reproduced**: our estimate has the paper's direction and the paper's number lies in our interval;
- **direction only**: same direction, but the paper's number is outside our interval;
- **not reproduced**: the other direction (or no difference / undefined);
- **inconclusive**: our estimate has the paper's direction but our interval also holds "no difference"
  (the null), so the data do not establish the direction (small samples, e.g. 3 + 3 runs).

Deterministic: the same results give the same text (bootstrap seeded from the experiment seed; the header's
commit, machine and preset come from the caller).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from skillspec.paper.evidence import (
    curve_evidence,
    largest_failure_difference,
    method_evidence,
    phase_difference,
    select,
)
from skillspec.paper.figures import FIGURES, curves_by_method
from skillspec.paper.stats import (
    BOOTSTRAP_RESAMPLES,
    CONVERGENCE_TOLERANCE,
    bootstrap,
    convergence_update,
    relative_decrease,
    wilson,
)

RELEVANT = {"performance": ("sets", "fsm_samples", "t_max"), "learning": ("repeats", "samples", "updates", "runs", "t_max"),
            "zero_shot": ("runs", "t_max"), "fine_tuning": ("repeats", "samples", "updates", "t_max")}
ORDER = ("performance", "learning", "zero_shot", "fine_tuning")
TITLES = {"performance": "III-A performance", "learning": "III-B learning", "zero_shot": "III-C1 zero-shot transfer",
          "fine_tuning": "III-C2 fine-tuning"}


@dataclass(frozen=True)
class Claim:
    """One paper claim against our data. ``higher_is_claim``: the paper's direction is ``ours > null``."""

    section: str
    text: str
    unit: str
    paper: float
    ours: float
    interval: tuple[float, float]
    n: str
    null: float = 0.0

    @property
    def verdict(self) -> str:
        if not math.isfinite(self.ours):
            return "not reproduced (undefined)"
        same = (self.ours - self.null) * (self.paper - self.null) > 0
        if not same:
            return "not reproduced"
        lo, hi = self.interval
        if lo <= self.null <= hi:
            return "inconclusive"
        return "reproduced" if lo <= self.paper <= hi else "direction only"


def _fmt(v: float, unit: str) -> str:
    if not math.isfinite(v):
        return "n/a"
    if unit == "%":
        if abs(v) > 10.0:  # a ratio whose denominator is near 0 in some bootstrap resamples
            return "< -1000 %" if v < 0 else "> +1000 %"
        return f"{100 * v:+.1f} %"
    if unit == "pp":
        return f"{100 * v:+.1f} pp"
    if unit == "x":
        return f"{v:.2f}x"
    return f"{v:.3f}"


def _succ(episodes: list[dict[str, Any]], method: str, obj: str | None = None) -> np.ndarray:
    return np.array([float(e["success"]) for e in select(episodes, method, obj)])


def _field(episodes: list[dict[str, Any]], method: str, field: str, obj: str | None = None) -> np.ndarray:
    return np.array([e[field] for e in select(episodes, method, obj) if e["success"] and e[field] is not None],
                    dtype=float)


def _diff(a: np.ndarray, b: np.ndarray) -> float:
    return float(a.mean() - b.mean()) if len(a) and len(b) else math.nan


def _ratio_minus_one(a: np.ndarray, b: np.ndarray) -> float:
    return float(a.mean() / b.mean() - 1) if len(a) and len(b) and b.mean() != 0 else math.nan


def _faster(a: np.ndarray, b: np.ndarray) -> float:
    return relative_decrease(float(a.mean()), float(b.mean())) if len(a) and len(b) else math.nan


def _claim(section: str, text: str, unit: str, paper: float, stat: Callable[..., float],
           groups: Sequence[np.ndarray], seed: int, n: str, null: float = 0.0) -> Claim:
    return Claim(section, text, unit, paper, stat(*groups), bootstrap(stat, groups, seed), n, null)


def performance_claims(r: dict[str, Any]) -> list[Claim]:
    e, seed = r["episodes"], r["seed"]
    sb, sf = _succ(e, "bt"), _succ(e, "fsm")
    tb, tf = _field(e, "bt", "t_exe"), _field(e, "fsm", "t_exe")
    return [
        _claim("III-A", "success rate BT - FSM (paper 30 % vs 21 %)", "pp", 0.09, _diff, [sb, sf], seed,
               f"{len(sb)} + {len(sf)} episodes"),
        _claim("III-A", "execution time of completed trials, BT / FSM - 1", "%", -0.089, _ratio_minus_one, [tb, tf],
               seed + 1, f"{len(tb)} + {len(tf)} successes"),
    ]


def learning_claims(r: dict[str, Any]) -> list[Claim]:
    out = []
    paper = {"object_a": 0.529, "object_c": 0.456}
    for i, obj in enumerate(r["objects"]):
        if obj not in paper:
            continue
        a, b = _field(r["episodes"], "bt", "t_insertion", obj), _field(r["episodes"], "fsm", "t_insertion", obj)
        out.append(_claim("III-B", f"insertion phase of the learned BT faster than the learned FSM on {obj}", "%",
                          paper[obj], _faster, [a, b], r["seed"] + 10 + i,
                          f"{len(a)} + {len(b)} successful evaluation runs"))
    return out


def zero_shot_claims(r: dict[str, Any]) -> list[Claim]:
    sb, sf = _succ(r["episodes"], "bt"), _succ(r["episodes"], "fsm")
    return [_claim("III-C1", f"overall zero-shot success BT - FSM on {', '.join(r['objects'])} (read as "
                   "percentage points)", "pp", 0.227, _diff, [sb, sf], r["seed"] + 20,
                   f"{len(sb)} + {len(sf)} episodes")]


def _conv(c: np.ndarray) -> float:
    return float(convergence_update(c.mean(axis=0)))


def _faster_convergence(b: np.ndarray, f: np.ndarray) -> float:
    return relative_decrease(_conv(b), _conv(f))


def _times_faster(b: np.ndarray, f: np.ndarray) -> float:
    ub = _conv(b)
    return _conv(f) / ub if ub > 0 else math.nan


def _less_variance(b: np.ndarray, f: np.ndarray) -> float:
    return relative_decrease(float(b.var(axis=0).mean()), float(f.var(axis=0).mean())) if len(b) > 1 and len(f) > 1 \
        else math.nan


def _better_throughout(b: np.ndarray, f: np.ndarray) -> float:
    return float(np.mean(b.mean(axis=0) < f.mean(axis=0)))


def fine_tuning_claims(r: dict[str, Any]) -> list[Claim]:
    out, seed = [], r["seed"] + 30
    for obj in r["objects"]:
        c = curves_by_method(r["trainings"], obj)
        if set(c) != {"bt", "fsm"}:
            continue
        n = f"{len(c['bt'])} + {len(c['fsm'])} runs, {c['bt'].shape[1]} points each"
        g = [c["bt"], c["fsm"]]
        if obj == "object_b":
            out += [_claim("III-C2", "B: BT converges faster, 1 - u_BT / u_FSM", "%", 0.333, _faster_convergence, g,
                           seed, n),
                    _claim("III-C2", "B: less variance across runs, 1 - var_BT / var_FSM", "%", 0.494, _less_variance,
                           g, seed + 1, n)]
        elif obj == "object_c":
            out.append(_claim("III-C2", "C: BT better throughout (fraction of updates with lower mean cost)", "%",
                              1.0, _better_throughout, g, seed + 2, n, null=0.5))
        elif obj == "object_d":
            out += [_claim("III-C2", "D: BT converges faster, u_FSM / u_BT", "x", 1.7, _times_faster, g, seed + 3, n,
                           null=1.0),
                    _claim("III-C2", "D: less variance across runs, 1 - var_BT / var_FSM", "%", 0.662, _less_variance,
                           g, seed + 4, n)]
    return out


CLAIMS = {"performance": performance_claims, "learning": learning_claims, "zero_shot": zero_shot_claims,
          "fine_tuning": fine_tuning_claims}


def _outcomes(episodes: list[dict[str, Any]], method: str, obj: str | None = None) -> str:
    """Outcome counts, and how deep the failures got (median final depth, mm): the evidence for a miss."""
    counts: dict[str, int] = {}
    depths = []
    for e in select(episodes, method, obj):
        counts[e["outcome"]] = counts.get(e["outcome"], 0) + 1
        if not e["success"] and e.get("final_depth") is not None:
            depths.append(1000 * e["final_depth"])
    text = ", ".join(f"{k} {v}" for k, v in sorted(counts.items())) or "none"
    return text + (f"; failures' median final depth {np.median(depths):.1f} mm" if depths else "")


def _rate_table(episodes: list[dict[str, Any]], objects: list[str]) -> list[str]:
    lines = ["| object | method | n | successes | rate | 95 % Wilson | mean t_exe of successes, s | outcomes |",
             "| --- | --- | --- | --- | --- | --- | --- | --- |"]
    for obj in objects:
        for m in ("bt", "fsm"):
            s = _succ(episodes, m, obj)
            k, n = int(s.sum()), len(s)
            lo, hi = wilson(k, n)
            t = _field(episodes, m, "t_exe", obj)
            lines.append(f"| {obj} | {m.upper()} | {n} | {k} | {100 * k / max(n, 1):.1f} % | "
                         f"{100 * lo:.1f}-{100 * hi:.1f} % | {t.mean():.2f} |" if len(t) else
                         f"| {obj} | {m.upper()} | {n} | {k} | {100 * k / max(n, 1):.1f} % | "
                         f"{100 * lo:.1f}-{100 * hi:.1f} % | - |")
            lines[-1] += f" {_outcomes(episodes, m, obj)} |"
    return lines


def _section(r: dict[str, Any], claims: list[Claim]) -> list[str]:
    kind = r["experiment"]
    # in RELEVANT's order, not the dict's: results re-read from results.json have sorted keys
    sizes = ", ".join(f"{k} {r['profile_sizes'][k]}" for k in RELEVANT[kind] if k in r["profile_sizes"])
    lines = [f"## {TITLES[kind]} (`{r['name']}`)", "",
             f"Profile `{r['profile']}` ({sizes}); seed {r['seed']}; optimiser `{r['optimizer']['name']}` "
             f"(initial std {r['optimizer']['sigma']:g} of each box); skills {r['skills']['bt']} vs {r['skills']['fsm']}.",
             ""]
    if kind == "performance":
        g = r["gaussian"]
        lines += [f"Sampling: {len(r['fsm_draws'])} FSM draws around the skill's values (Gaussian, std "
                  "`sampling.fsm_spread` of each box width, clipped to the box); "
                  + (f"a diagonal Gaussian fitted to the {g['fitted_to']} successful draws"
                     if g["fitted"] else "**no FSM draw succeeded, so the shared sets come from the draw "
                     "distribution itself (no fit possible)**")
                  + f"; {len(r['episodes']) // 2} shared sets drawn from it, each run by both skills with the same seed.", ""]
        lines += _rate_table(r["episodes"], r["objects"])
    elif kind in ("learning", "fine_tuning"):
        lines += ["| object | method | runs | final mean cost (mean +- std) | final mean successes | "
                  f"converges at update (mean curve, tol {CONVERGENCE_TOLERANCE:g}) |", "| --- | --- | --- | --- | --- | --- |"]
        for obj in r["objects"]:
            c = curves_by_method(r["trainings"], obj)
            wins = _final_successes(r["trainings"], obj)
            for m, arr in c.items():
                lines.append(f"| {obj} | {m.upper()} | {arr.shape[0]} | {arr[:, -1].mean():.3f} +- "
                             f"{arr[:, -1].std():.3f} | {wins.get(m, 0)}/{arr.shape[0]} | "
                             f"{convergence_update(arr.mean(axis=0))} of {arr.shape[1] - 1} |")
        if kind == "learning":
            lines += ["", "Final policies (the last distribution means), evaluated on held-out seeds:", ""]
            lines += _rate_table(r["episodes"], r["objects"])
    else:
        lines += [f"Policies learned on {r['policy_object']} ({len(r['policies'])} runs, both methods).", ""]
        lines += _rate_table(r["episodes"], r["objects"])
    if kind in FIGURES:
        lines += ["", f"![{FIGURES[kind][0]}]({r['name']}/{FIGURES[kind][0]})"]
    if claims:
        lines += ["", "| claim | paper | ours | difference | 95 % interval | n | verdict |",
                  "| --- | --- | --- | --- | --- | --- | --- |"]
        for c in claims:
            lo, hi = c.interval
            diff = c.ours - c.paper
            lines.append(f"| {c.text} | {_fmt(c.paper, c.unit)} | {_fmt(c.ours, c.unit)} | "
                         f"{_fmt(diff, 'x' if c.unit == 'x' else c.unit).replace('x', '')} | "
                         f"[{_fmt(lo, c.unit)}, {_fmt(hi, c.unit)}] | {c.n} | **{c.verdict}** |")
    evidence = _evidence(r)
    if evidence:
        lines += ["", "Evidence, written from the rows (what the traces say about each episode: phase times, the "
                  "tip's final depth on the ground truth, the outcome; failure classes as in "
                  f"`skillspec/paper/evidence.py`; every episode is a row of `{r['name']}/rows.csv`):", ""]
        lines += evidence
    return lines + [""]


def _final_successes(trainings: list[dict[str, Any]], obj: str) -> dict[str, int]:
    """``{method: runs whose final distribution mean succeeded}`` on ``obj``."""
    out: dict[str, int] = {}
    for t in trainings:
        if t["object"] == obj:
            out[t["method"]] = out.get(t["method"], 0) + int(bool(t["curve_success"][-1]))
    return out


def _evidence(r: dict[str, Any]) -> list[str]:
    """Bullets under a section's claims: learning curves' spread and settling, then each object's and
    method's episodes, then the largest difference between the methods (failure class, phase time)."""
    kind, lines = r["experiment"], []
    if kind in ("learning", "fine_tuning"):
        for obj in r["objects"]:
            lines += curve_evidence(curves_by_method(r["trainings"], obj), obj, _final_successes(r["trainings"], obj))
    if r.get("episodes"):
        episodes = r["episodes"]
        lines += method_evidence(episodes, r["objects"])
        for obj in ([None] if kind == "performance" else r["objects"]):
            text = " ".join(s for s in (largest_failure_difference(episodes, obj), phase_difference(episodes, obj)) if s)
            if text:
                lines.append(f"- {obj or 'all objects'}: {text}")
    return lines


def render(results: list[dict[str, Any]], header: dict[str, str]) -> str:
    """The report text; ``header``: commit, machine, realism preset, command (shown as given)."""
    results = sorted(results, key=lambda r: (ORDER.index(r["experiment"]), r["name"]))
    claims = {r["name"]: CLAIMS[r["experiment"]](r) for r in results}
    scales = ", ".join(sorted({f"{r['distance_scale']:g}" for r in results}))
    lines = ["# The paper's experiments (Sec. III): BT skill vs FSM baseline", "",
             "Generated by `skillspec experiment` from the data in this directory; do not edit by hand.", ""]
    lines += [f"- {k}: {v}" for k, v in header.items()]
    lines += ["", "## Definitions", "",
              "- Cost: Eq. 11, J = t_exe / t_max + Phi * exp(s * d), d the mean TCP-goal distance over the episode "
              f"in m, s = `cost.distance_scale` ({scales}; "
              "100 = d in cm), the same for both methods. Successes cost <= 1 (the success boundary).",
              f"- Converges: the first update u from which every later point of the mean learning curve (mean over "
              f"the runs of the distribution mean's cost) stays within {CONVERGENCE_TOLERANCE:g} x |c_0 - c_final| "
              "of its final value c_final.",
              "- Variance: the variance across runs of the cost at each update, averaged over updates.",
              f"- Intervals: 95 %; rates Wilson; differences, means and ratios percentile bootstrap ({BOOTSTRAP_RESAMPLES} "
              "resamples, each method's episodes or runs resampled on their own, seeded from the experiment seed).",
              "- Verdict: reproduced = the paper's direction and the paper's number inside our interval; "
              "direction only = same direction, number outside; not reproduced = other direction or undefined; "
              "inconclusive = same direction but the interval holds no difference.",
              "", "## Claims", "", "| section | claim | paper | ours | 95 % interval | n | verdict |",
              "| --- | --- | --- | --- | --- | --- | --- |"]
    for r in results:
        for c in claims[r["name"]]:
            lo, hi = c.interval
            lines.append(f"| {c.section} | {c.text} | {_fmt(c.paper, c.unit)} | {_fmt(c.ours, c.unit)} | "
                         f"[{_fmt(lo, c.unit)}, {_fmt(hi, c.unit)}] | {c.n} | **{c.verdict}** |")
    lines.append("")
    for r in results:
        lines += _section(r, claims[r["name"]])
    return "\n".join(lines)
