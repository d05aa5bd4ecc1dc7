"""Shrink a failing plain case and print it as a self-contained snippet for a bug report.

The snippet needs only numpy and pathstop: the desired rows around the stop (bit-exact
``repr`` floats), the limits in SI, the trigger and the method, and the check that fails. A case
with invalid samples or corrections is printed as the fuzz call that replays it.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import numpy as np

import pathstop
from benchmarks.fuzz.cases import Case
from benchmarks.fuzz.invariants import CaseOutcome, _online, _Stream, cycle_budget, run_built

__all__ = ["shrink", "reproducer", "online_reproducer"]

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


class _RecordingStopper(pathstop.Stopper):
    """A stopper that records the calls that succeeded, for an online reproducer."""

    def reset(self) -> None:
        self.calls: list[tuple[Any, ...]] = []
        super().reset()

    def trigger(self) -> None:
        self.calls.append(("trigger",))
        super().trigger()

    def end_path(self) -> None:
        self.calls.append(("end_path",))
        super().end_path()

    def revise_path(self, start_index: int, samples: Any) -> None:
        super().revise_path(start_index, samples)
        self.calls.append(("revise", int(start_index), np.array(samples).tolist()))

    def update(self, q_d_k: Any) -> np.ndarray:
        self.calls.append(("update", q_d_k))
        return super().update(q_d_k)


def _literal(value: Any) -> str:
    if value is None:
        return "None"
    if isinstance(value, np.ndarray):
        return f"np.array({_literal(value.tolist())})"
    if isinstance(value, list):
        return "[" + ", ".join(_literal(x) for x in value) + "]"
    x = float(value)
    return repr(x) if math.isfinite(x) else f"float('{x}')"


def online_reproducer(case: Case, extra_steps: int = 3) -> str:
    """Python source replaying the online calls of a case with faults, history trimmed.

    The calls (``follow`` of the last rows before the stop, ``trigger``, ``revise_path``,
    ``update``) are those of the fuzz run up to a few steps after the first failing step (or
    standstill); the snippet is checked to give the same command bits.
    """
    params = case.params
    stopper = _RecordingStopper(case.limits, method=params.method)
    outcome = CaseOutcome(params.seed, params.method, case.kind)
    budget = cycle_budget(case)
    trace = _online(case, stopper, outcome, _Stream(case), case.q_desired.shape[0] + budget, True)
    first = trace.braking_from if trace.braking_from is not None else len(trace.q) - 1
    last = _first_bad_step(case, trace, first) + extra_steps
    last = min(last, len(trace.q) - 1)
    failed = ", ".join(sorted(run_built(case).failures))
    want = np.array(trace.q[first : last + 1])
    # positions are indexed by absolute sample numbers, so dropping rows changes the rounding
    # of s; keep the fewest rows that still give the same bits
    # (with velocity or position limits the history decides when a stop starts: keep it all)
    drops = sorted({max(0, first - HISTORY * 2**e) for e in range(12)}, reverse=True)
    if case.limits.has_motion_range:
        drops = [0]
    for dropped in drops:
        source = _online_source(case, stopper.calls, first, last, dropped, failed)
        namespace: dict[str, Any] = {}
        try:
            exec(compile(source, "<reproducer>", "exec"), namespace)  # noqa: S102 - our own
        except pathstop.InvalidInputError:
            continue  # a call the shorter history does not allow
        if np.array(namespace["commands"]).tobytes() == want.tobytes():
            return source
    return source + "# WARNING: the replay differs from the fuzz run\n"


def _online_source(
    case: Case,
    calls: list[tuple[Any, ...]],
    first: int,
    last: int,
    dropped: int,
    failed: str,
) -> str:
    params = case.params
    updates = [i for i, call in enumerate(calls) if call[0] == "update"]
    history = [calls[updates[k]][1] for k in range(dropped, first)]
    lines = [
        "import numpy as np",
        "import pathstop",
        "",
        *_limits_source(case.limits),
        f"stopper = pathstop.Stopper(limits, method={params.method!r})",
        f"history = np.array({_literal([list(map(float, h)) for h in history])})",
        "stopper.follow(history)",
        "commands, statuses = [], []",
    ]
    for call in calls[updates[first - 1] + 1 if first > 0 else 0 : updates[last] + 1]:
        if call[0] == "trigger":
            lines.append("stopper.trigger()")
        elif call[0] == "end_path":
            lines.append("stopper.end_path()")
        elif call[0] == "revise":
            lines.append(f"stopper.revise_path({call[1] - dropped}, {_literal(call[2])})")
        else:
            lines.append(f"commands.append(stopper.update({_literal(call[1])}))")
            lines.append("statuses.append(stopper.last_step.status.value)")
    lines += [
        "q = np.concatenate([history[-3:], np.array(commands)])",
        "h = len(history[-3:])",
        "_, a, j = pathstop.backward_differences(q)",
        "for k, status in enumerate(statuses):",
        f"    print({first} + k, status,",
        "          (np.abs(a[k + h]) / limits.abar).max(), (np.abs(j[k + h]) / limits.jbar).max())",
        f"# fuzz case {params.seed} (profile {params.profile!r}), the calls of the fuzz run "
        f"from cycle {first} to {last} (bit for bit); failed: {failed}",
    ]
    return "\n".join(lines) + "\n"


def _limits_source(limits: pathstop.Limits) -> list[str]:
    """Lines that build ``limits`` (velocity and position limits included)."""
    lines = [
        "limits = pathstop.Limits(",
        f"    {[float(x) for x in limits.max_acceleration]!r},",
        f"    {[float(x) for x in limits.max_jerk]!r},",
        f"    cycle_time={limits.cycle_time!r},",
    ]
    if limits.max_velocity is not None:
        lines.append(f"    max_velocity={[float(x) for x in limits.max_velocity]!r},")
    if limits.position_limits is not None:
        lines.append(f"    position_limits={limits.position_limits.tolist()!r},")
    return [*lines, ")"]


def _first_bad_step(case: Case, trace: Any, first: int) -> int:
    """First step at or after ``first`` that exceeds a limit while reported within them."""
    q = np.array(trace.q)
    _, a, j = pathstop.backward_differences(q)
    for k in range(first, len(trace.q)):
        info = trace.infos[k]
        over = bool(
            np.any(np.abs(a[k]) > case.limits.abar * (1 + 1e-6))
            or np.any(np.abs(j[k]) > case.limits.jbar * (1 + 1e-6))
        )
        if over and info.status in (pathstop.StepStatus.BRAKING, pathstop.StepStatus.STOPPED):
            return k
    return trace.stopped_at if trace.stopped_at is not None else len(trace.q) - 1


def reproducer(case: Case) -> str:
    """Python source that reproduces the failure of ``case`` (shrunk first if plain)."""
    params = case.params
    if not case.plain:
        return online_reproducer(case)
    small = shrink(case)
    limits = small.limits
    lines = [
        "import numpy as np",
        "import pathstop",
        "",
        f"q_desired = np.array({_rows(small.q_desired)})",
        *_limits_source(limits),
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
