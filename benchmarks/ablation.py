"""Ablation of the robust ALI: each change of `pathstop.methods.ali` switched off on its own.

Run: ``python -m benchmarks.ablation [--cases N] [--seed S]``; writes
``benchmarks/results/ablation.md``. Every variant runs the same corpus cases, one process.
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Callable
from contextlib import AbstractContextManager, nullcontext
from pathlib import Path
from unittest.mock import patch

import numpy as np

import pathstop
import pathstop.curve
import pathstop.methods
import pathstop.methods.ali
from pathstop import corpus
from pathstop.bounds import lower_bound_steps
from pathstop.methods.ali import Ali

OUT = Path(__file__).parent / "results" / "ablation.md"


def _linear_segment(path: pathstop.path.DesiredPath, m: int) -> pathstop.curve.Segment:
    p0, p1 = path.sample(m), path.sample(m + 1)
    zero = [0.0] * len(p0)
    return (p0, [b - a for a, b in zip(p0, p1)], zero, zero, zero, zero)


def _tunables(**changes: object) -> Callable[[], AbstractContextManager[object]]:
    """A variant that sets these tunables of ``Ali``."""
    return lambda: patch.multiple(Ali, **changes)


VARIANTS: dict[str, Callable[[], AbstractContextManager[object]]] = {
    "ali (all changes)": nullcontext,
    "straight segments instead of the C2 curve": lambda: patch.object(
        pathstop.curve, "segment", _linear_segment
    ),
    "no look-ahead plan": _tunables(plan_jerk_factors=()),
    "no Newton/search fallback": _tunables(newton_steps=0, search_points=0),
    "final ramp without margin or capacity window": _tunables(final_share=1.0, capacity_window=1),
    "no reserve for the unreceived path (reach_margin 1)": _tunables(reach_margin=1.0),
    "a smaller reserve (reach_margin 2)": _tunables(reach_margin=2.0),
    "geometry read at 4 points, reach_margin 1.5": _tunables(
        geometry_fractions=(0.25, 0.5, 0.75, 1.0), reach_margin=1.5
    ),
    "no credit for samples arriving during the stop (arrival_credit 0, reach_floor 2, "
    "before session 11)": _tunables(arrival_credit=0.0, reach_floor=2.0),
    "the credit and floor of curves also on paths straight at the trigger "
    "(straight_reach_floor 1, straight_arrival_credit 0.5)": (
        _tunables(straight_reach_floor=1.0, straight_arrival_credit=0.5)
    ),
    "unreceived path bounded by its jerk limit alone (beyond_reserve inf, as before)": (
        _tunables(beyond_reserve=float("inf"))
    ),
    "the bare acceleration bound A (d + 1) for the unreceived path (beyond_reserve 1)": (
        _tunables(beyond_reserve=1.0)
    ),
    "twice the acceleration bound (beyond_reserve 2)": _tunables(beyond_reserve=2.0),
    "capacity window of 10 steps (as before)": _tunables(capacity_window=10),
    "no check of the next step (and no rescue)": lambda: patch.object(
        Ali, "_viable", lambda *args: True
    ),
    "the check looks one step ahead (viable_depth 1, before session 9)": (
        _tunables(viable_depth=1)
    ),
    "no margin in the steps the check looks ahead (viable_margin 0)": (
        _tunables(viable_margin=0.0)
    ),
    "no halvings in the rescue (rescue_halvings 0, before session 9)": (
        _tunables(rescue_halvings=0)
    ),
    "all three as before session 9 (viable_depth 1, viable_margin 0, rescue_halvings 0)": (
        _tunables(viable_depth=1, viable_margin=0.0, rescue_halvings=0)
    ),
    "no search beyond both sides of the plan (wide_search False, before session 10)": (
        _tunables(wide_search=False)
    ),
    "the check looks two steps ahead (viable_depth 2, before session 11)": (
        _tunables(viable_depth=2)
    ),
    "no step checked on the cubic extrapolation (viable_cubic_depth 0)": (
        _tunables(viable_cubic_depth=0)
    ),
    "two steps checked on the cubic extrapolation (viable_cubic_depth 2, before session 14)": (
        _tunables(viable_cubic_depth=2)
    ),
    "the defaults of session 10 (arrival_credit 0, reach_floor 2, viable_depth 2, "
    "viable_cubic_depth 0)": (
        _tunables(arrival_credit=0.0, reach_floor=2.0, viable_depth=2, viable_cubic_depth=0)
    ),
    "no final ramp per axis in joint space on straight paths (straight_tolerance -1)": (
        _tunables(straight_tolerance=-1.0)
    ),
    "no exact line stop (line_share 0, before session 8)": _tunables(line_share=0.0),
    "joint-space ramp linearised once (joint_newton_steps 0)": _tunables(joint_newton_steps=0),
    "joint-space ramp also where the desired may turn back (rest_margin 0)": (
        _tunables(rest_margin=0.0)
    ),
    "the line stop waits for one more sample (line_samples_after 1, before session 12)": (
        _tunables(line_samples_after=1)
    ),
    "no line stop where the desired comes to rest (line_stop_at_rest False, before session 12)": (
        _tunables(line_stop_at_rest=False)
    ),
    "joint-space ramp with final_share (joint_final_share 0.9, before session 12)": (
        _tunables(joint_final_share=0.9)
    ),
    "no joint-space ramp where the desired comes to rest (rest_stop_share 0, before session 13)": (
        _tunables(rest_stop_share=0.0)
    ),
    "no onset steps of that ramp (rest_onset_ramp False, before session 14)": (
        _tunables(rest_onset_ramp=False)
    ),
    "joint-space ramp's range linearised once (joint_range_newton_steps 0, before session 14)": (
        _tunables(joint_range_newton_steps=0)
    ),
    "joint ramp with 0.99 of the jerk on lines (joint_straight_share 0.99, before session 15)": (
        _tunables(joint_straight_share=0.99)
    ),
    "a better checked plan sought every second step (replan_every 2, as before)": (
        _tunables(replan_every=2)
    ),
    "no per-axis fallback (least-violating s instead)": lambda: patch.object(
        pathstop.methods.ali, "can_keep_limits", lambda *args: False
    ),
}


def run(n_cases: int, seed: int) -> str:
    cases = corpus.generate(n_cases, seed=seed)
    bounds = [lower_bound_steps(c.q_desired, c.trigger, c.limits) for c in cases]
    # the paper's ALI on the straight lines, stop by stop (issue 4: ali no slower there)
    paper = {
        i: pathstop.simulate_stop(c.q_desired, c.trigger, c.limits, method="ali-paper").stop_steps
        for i, c in enumerate(cases)
        if c.family == "line"
    }
    rows = []
    for name, make in VARIANTS.items():
        with make():
            violating, worst, ratios, infeasible, off_path = 0, 1.0, [], 0, 0
            lines: list[float] = []
            curved: list[float] = []
            slower_lines = 0
            compiled = pathstop.methods.make_method("ali")
            implementation = "C" if getattr(compiled, "compiled", False) else "Python"
            start = time.perf_counter()
            for i, (case, bound) in enumerate(zip(cases, bounds)):
                result = pathstop.simulate_stop(
                    case.q_desired, case.trigger, case.limits, method="ali"
                )
                slower_lines += i in paper and result.stop_steps > paper[i]
                report = result.check().limits
                violating += not report.ok
                worst = max(worst, report.worst_ratio)
                infeasible += result.infeasible_steps
                off_path += result.status is pathstop.StopStatus.OFF_PATH
                if bound > 0:
                    ratios.append(result.stop_steps / bound)
                    (lines if case.family == "line" else curved).append(result.stop_steps / bound)
            seconds = time.perf_counter() - start
        r = np.array(ratios)
        rows.append(
            f"| {name} | {violating} | {worst:.3g} | {infeasible} | {off_path} | "
            f"{np.median(r):.3f} | {np.percentile(r, 95):.3f} | {np.percentile(curved, 95):.3f} | "
            f"{np.median(lines):.3f} | {slower_lines} of {len(paper)} | "
            f"{1e3 * seconds / len(cases):.2f} ({implementation}) |"
        )
    header = (
        f"# Ablation of the robust ALI\n\n"
        f"`python -m benchmarks.ablation --cases {n_cases} --seed {seed}`: "
        f"`pathstop.corpus.generate({n_cases}, seed={seed})`, one process, on a machine shared "
        f"with other work (times are indicative; C: the compiled core, Python: the reference, "
        f"which runs where a variant replaces one of its functions).\n\n"
        "| variant | violating stops | worst ratio | infeasible steps | stops off the path "
        "| stop-time ratio median | p95 | p95 on curves | median on lines "
        "| lines slower than `ali-paper` | ms per stop |\n"
        "|---|---|---|---|---|---|---|---|---|---|---|\n"
    )
    return header + "\n".join(rows) + "\n"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--cases", type=int, default=1000)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    text = run(args.cases, args.seed)
    OUT.parent.mkdir(parents=True, exist_ok=True)
    OUT.write_text(text)
    print(text)


if __name__ == "__main__":
    main()
