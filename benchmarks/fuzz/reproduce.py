"""Shrink a failing plain case and print it as a self-contained snippet for a bug report.

The snippet needs only numpy and pathstop: the desired rows around the stop (bit-exact
``repr`` floats), the limits in SI, the trigger and the method, and the check that fails. A case
with invalid samples or corrections is printed as the fuzz call that replays it.
"""

from __future__ import annotations

import dataclasses

import numpy as np

import pathstop
from benchmarks.fuzz.cases import Case
from benchmarks.fuzz.invariants import CaseOutcome, run_built

__all__ = ["shrink", "reproducer"]

HISTORY = 8
"""Rows kept before the trigger: more than the stopper ever looks back (KEEP_BEHIND + 3)."""


def _variant(case: Case, q: np.ndarray, axes: list[int], trigger: int, trimmed: bool) -> Case:
    limits = pathstop.Limits(
        case.limits.max_acceleration[axes], case.limits.max_jerk[axes], case.limits.cycle_time
    )
    q = np.array(q[:, axes])
    q.setflags(write=False)
    check_from = 3 if trimmed else case.check_from
    return dataclasses.replace(
        case, q_desired=q, limits=limits, trigger=trigger, check_from=check_from
    )


def _reproduces(case: Case, wanted: set[str]) -> bool:
    outcome = run_built(case)
    return wanted <= set(outcome.failures)


def shrink(case: Case, outcome: CaseOutcome | None = None) -> Case:
    """A smaller plain case with the same failed invariants: fewer rows, then fewer axes."""
    if not case.plain:
        return case
    outcome = outcome or run_built(case)
    wanted = set(outcome.failures) - {"online_offline", "causal"} or set(outcome.failures)
    if not wanted:
        return case
    best = case
    stop = outcome.stop_steps + case.trigger
    n = case.q_desired.shape[0]
    all_axes = list(range(case.q_desired.shape[1]))
    for keep_after in (stop + 3, n):
        end = min(n, keep_after)
        for history in (3, 4, 6, HISTORY):
            first = max(0, case.trigger - history)
            if first == 0 and end == n:
                continue
            candidate = _variant(
                case, case.q_desired[first:end], all_axes, case.trigger - first, first > 0
            )
            if _reproduces(candidate, wanted):
                best = candidate
                break
        if best is not case:
            break
    axes = list(range(best.q_desired.shape[1]))
    for axis in list(axes):
        if len(axes) == 1:
            break
        trial = [a for a in axes if a != axis]
        index = [axes.index(a) for a in trial]
        candidate = _variant(best, best.q_desired, index, best.trigger, best.check_from == 3)
        if _reproduces(candidate, wanted):
            best, axes = candidate, trial
    return best


def _rows(q: np.ndarray) -> str:
    return "[\n" + "".join(f"    [{', '.join(repr(float(x)) for x in row)}],\n" for row in q) + "]"


def reproducer(case: Case) -> str:
    """Python source that reproduces the failure of ``case`` (shrunk first if plain)."""
    params = case.params
    if not case.plain:
        return (
            "from benchmarks.fuzz.cases import draw_case\n"
            "from benchmarks.fuzz.invariants import run_case\n"
            f"print(run_case(draw_case({params.seed}, {params.profile!r})).failures)\n"
        )
    small = shrink(case)
    limits = small.limits
    lines = [
        "import numpy as np",
        "import pathstop",
        "",
        f"q_desired = np.array({_rows(small.q_desired)})",
        "limits = pathstop.Limits(",
        f"    {[float(x) for x in limits.max_acceleration]!r},",
        f"    {[float(x) for x in limits.max_jerk]!r},",
        f"    cycle_time={limits.cycle_time!r},",
        ")",
        "# within the limits itself (from sample 3):",
        "assert pathstop.check_limits(q_desired, limits, start=3).ok",
        f"result = pathstop.simulate_stop(q_desired, {small.trigger}, limits, "
        f"method={params.method!r})",
        "report = result.check()",
        "print(result.status, result.stop_steps, report.limits.worst_ratio,",
        "      report.limits.violating_steps, report.rebound)",
        "print([(step.k, step.status.value, step.s) for step in result.steps])",
        f"# fuzz case {params.seed} (profile {params.profile!r}), shrunk: "
        f"{small.q_desired.shape[0]} of {case.q_desired.shape[0]} rows, "
        f"{small.q_desired.shape[1]} of {case.q_desired.shape[1]} axes; failed: "
        + ", ".join(sorted(run_built(small).failures)),
    ]
    return "\n".join(lines) + "\n"
