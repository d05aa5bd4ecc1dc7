"""Run one fuzz case online and offline and check the invariants of docs/fuzz.md after the stop.

Invariants (the names are the keys of :attr:`CaseOutcome.failures`):

``finite``
    (1) every command is finite; for the arc-length methods ``s`` is finite too.
``standstill``
    (2) standstill is reached within the cycle budget, the stop index is the first braking step
    with ``q(k) = q(k-1) = q(k-2)``, and further updates (valid, wild or invalid samples) return
    the same bits in state ``STOPPED``.
``monotone_s``
    (3) for ``ali`` and ``ali-paper``: ``s`` never decreases and never passes the newest sample.
``online_offline``
    (4) plain arrays only: a manual :meth:`~pathstop.Stopper.update` loop gives the bits of
    :func:`pathstop.simulate_stop` (commands, ``s``, statuses).
``causal``
    (5) plain arrays only: changing the samples after a random index ``k`` (at or after the
    trigger) leaves the offline commands up to ``k`` unchanged.
``follows``
    Before the stop starts, the command is the desired sample, bit for bit.
``clean_stop``
    (6) ``ali`` on clean cases (plain array, history within the limits, program ending at
    rest): status ``STOPPED``, never off the method's own curve (``StepFlags.LEFT_PATH``), no
    limit violation from the trigger on (tolerance 1e-6), no rebound. For ``ali-paper`` and
    ``dpi`` the same quantities are recorded, not failed.
``motion_range``
    Every method, online and offline: no command outside the position limits, no step faster
    than the velocity limit (tolerance 1e-6), when the case has them.
``honest_status``
    ``ali``: a step reported ``BRAKING`` or ``STOPPED`` (``StepStatus`` documents "within every
    limit") is within the limits at that step. Recorded for the other methods.
``faults_reported``
    A bad sample's step has ``StepFlags.INVALID_SAMPLE`` and no other step has it; only a late
    packet's step (or a repeat of the last row of a stream that does not end, or a repeat of the
    path's newest sample, revisions included, for which the late-packet rule holds) has
    ``LATE_SAMPLE``; a step with either reports ``INVALID_SAMPLE`` unless it is ``INFEASIBLE``;
    a bad sample while following starts the stop at once; a step whose command lies beyond the
    end of the path (the last row, :meth:`~pathstop.Stopper.end_path`) has ``PAST_PATH_END`` and
    no other step has it; a stop that ends beyond the path end has offline status ``PATH_END``
    (or ``INFEASIBLE``).
``bad_input_rejected``
    An invalid ``revise_path`` call raises :class:`pathstop.InvalidInputError`.
``no_exception``
    ``update``, a valid ``revise_path`` and ``simulate_stop`` never raise on these inputs.
``reset_replay``
    Cases with faults: after :meth:`~pathstop.Stopper.reset` the same stream gives the same bits.
"""

from __future__ import annotations

import hashlib
import math
import struct
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

import pathstop
from benchmarks.fuzz.cases import Case, CaseParams, Correction, build_case
from pathstop import StepFlags, StepStatus, StopperState, StopStatus

__all__ = ["INVARIANTS", "CaseOutcome", "run_case", "run_built", "cycle_budget"]

INVARIANTS = (
    "finite",
    "standstill",
    "monotone_s",
    "online_offline",
    "causal",
    "follows",
    "clean_stop",
    "motion_range",
    "honest_status",
    "faults_reported",
    "bad_input_rejected",
    "no_exception",
    "reset_replay",
)

STRICT_METHOD = "ali"
"""The method for which the limit invariants (``clean_stop``, ``honest_status``) fail a case."""

PATH_METHODS = ("ali", "ali-paper")
WITHIN_LIMITS = (StepStatus.BRAKING, StepStatus.STOPPED)


@dataclass
class CaseOutcome:
    """What one case showed: failures by invariant, and the recorded measures."""

    seed: int
    method: str
    kind: str
    """:attr:`Case.kind`: ``"clean"``, ``"cut"``, ``"history"`` or ``"faults"``."""
    failures: dict[str, str] = field(default_factory=dict)
    """Invariant name -> first message."""
    status: str = ""
    """How the stop ended: a :class:`pathstop.StopStatus` value."""
    limits_ok: bool = True
    worst_ratio: float = 0.0
    infeasible_steps: int = 0
    rebound: bool = False
    left_path: bool = False
    """A braking step left the method's own curve (``StepFlags.LEFT_PATH``)."""
    dishonest_steps: int = 0
    stop_steps: int = 0
    digest: bytes = b""

    def fail(self, invariant: str, message: str) -> None:
        """Record a failure (the first message per invariant is kept)."""
        self.failures.setdefault(invariant, message)


@dataclass
class _Trace:
    """The online run: commands, diagnostics, where it stopped, what the held updates gave."""

    q: list[np.ndarray] = field(default_factory=list)
    infos: list[pathstop.StepInfo] = field(default_factory=list)
    samples: list[Any] = field(default_factory=list)
    braking_from: int | None = None
    stopped_at: int | None = None
    ended: list[bool] = field(default_factory=list)
    """Per cycle: the path had ended before the sample arrived (its samples are ignored)."""
    late_by_rule: list[bool] = field(default_factory=list)
    """Per cycle: the sample repeats the newest sample of the path as it stood (received and
    revised), and stopping there would exceed a limit (docs/stream-contract.md)."""


Simulate = Callable[..., pathstop.StopResult]


def cycle_budget(case: Case) -> int:
    """Cycles allowed past the desired array for standstill: 20 times a per-axis stop bound."""
    v, _, _ = pathstop.backward_differences(case.q_desired)
    speed = np.abs(v[case.check_from :]).max(axis=0) if v.shape[0] > case.check_from else 0.0
    abar, jbar = case.limits.abar, case.limits.jbar
    steps = speed / abar + 2.0 * abar / jbar + 2.0 * np.sqrt(speed / jbar)
    return int(20.0 * float(np.max(steps)) + 500.0)


def run_case(
    params: CaseParams,
    stopper_class: type[pathstop.Stopper] = pathstop.Stopper,
    simulate: Simulate = pathstop.simulate_stop,
) -> CaseOutcome:
    """Build the case of ``params``, run it, and check every invariant that applies.

    ``stopper_class`` and ``simulate`` are injectable so that the tests can check that a broken
    stopper is caught.
    """
    return run_built(build_case(params), stopper_class, simulate)


def run_built(
    case: Case,
    stopper_class: type[pathstop.Stopper] = pathstop.Stopper,
    simulate: Simulate = pathstop.simulate_stop,
) -> CaseOutcome:
    """As :func:`run_case`, for a built case (possibly with its arrays changed)."""
    params = case.params
    kind = case.kind
    outcome = CaseOutcome(params.seed, params.method, kind)
    try:
        if case.plain:
            _run_plain(case, outcome, stopper_class, simulate)
        else:
            _run_faults(case, outcome, stopper_class)
    except Exception as error:  # noqa: BLE001 - any exception is the finding
        outcome.fail("no_exception", f"{type(error).__name__}: {error}")
    return outcome


# ----------------------------------------------------------------------------------------------
# streams


def _base_sample(case: Case, m: int) -> list[float]:
    q = case.q_desired
    return [float(x) for x in q[min(m, q.shape[0] - 1)]]


def _delta(case: Case, correction: Correction, t: int, m: int) -> list[float]:
    """Shift of sample ``m``, ``t = m - start`` samples into the correction [rad]."""
    length = max(correction.length, 1)
    if correction.shape == "offset":
        w = 1.0
    elif correction.shape == "ramp":
        w = min(t, length) / length
    elif correction.shape == "smooth":
        x = min(t / length, 1.0)
        w = x * x * x * (10.0 + x * (-15.0 + 6.0 * x))
    else:
        noise = np.random.default_rng([correction.noise_seed, m]).normal(0.0, 1.0)
        w = float(noise)
    scale = case.limits.jbar if correction.shape == "noise" else case.limits.abar
    return [w * correction.magnitude * float(s) * d for s, d in zip(scale, correction.direction)]


class _Stream:
    """The desired samples as the robot controller would send them, corrections included."""

    def __init__(self, case: Case) -> None:
        self.case = case
        self.active: list[tuple[int, Correction]] = []

    def value(self, m: int, active: list[tuple[int, Correction]] | None = None) -> list[float]:
        sample = _base_sample(self.case, m)
        for start, correction in self.active if active is None else active:
            if m >= start:
                shift = _delta(self.case, correction, m - start, m)
                sample = [a + b for a, b in zip(sample, shift)]
        return sample


def _bad_sample(kind: str, sample: list[float], index: int, as_list: bool) -> Any:
    n = len(sample)
    axis = index % n
    values = list(sample)
    if kind in ("nan", "inf", "-inf"):
        values[axis] = float(kind)
    elif kind == "short":
        values = values[:-1]
    elif kind == "long":
        values = values + [0.0]
    elif kind == "none":
        return None
    if kind == "2d":
        return [values] if as_list else np.array([values])
    return values if as_list else np.array(values)


# ----------------------------------------------------------------------------------------------
# the online loop


def _online(
    case: Case,
    stopper: pathstop.Stopper,
    outcome: CaseOutcome,
    stream: _Stream,
    max_cycles: int,
    with_faults: bool,
) -> _Trace:
    params = case.params
    as_list = params.sample_type == "list"
    bad = {x.index: x.kind for x in params.invalid} if with_faults else {}
    late = set(params.late) if with_faults else set()
    n_rows = case.q_desired.shape[0]
    ends = ends_stream(case)
    due: dict[int, list[Correction]] = {}
    if with_faults:
        for correction in params.corrections:
            due.setdefault(case.trigger + correction.after, []).append(correction)
    trace = _Trace()
    held_left = params.held_steps
    path_end_status = StepStatus.STOPPED
    for k in range(max_cycles):
        for correction in due.get(k, ()):
            if stopper.state is StopperState.BRAKING:
                _apply_correction(case, stopper, outcome, stream, correction, k)
        if k == n_rows and ends:
            stopper.end_path()
        sample = stream.value(_sent_index(case, k) if with_faults else k)
        if k in late and k >= 1 and k - 1 not in bad:
            sample = trace.samples[k - 1]  # the sample before, sent again: a late packet
        fed: Any = sample if as_list else np.array(sample)
        if k in bad:
            fed = _bad_sample(bad[k], sample, k, as_list)
        if trace.stopped_at is not None and k == trace.stopped_at + 2 and k not in bad:
            fed = [x + 1.0 for x in sample] if as_list else np.array(sample) + 1.0  # a wild one
        if k == case.trigger:
            stopper.trigger()
        before = stopper.state
        trace.ended.append(stopper.path_ended)
        trace.late_by_rule.append(_late_by_rule(fed, stopper))
        out = stopper.update(fed)
        info = stopper.last_step
        assert info is not None
        trace.q.append(out)
        trace.infos.append(info)
        trace.samples.append(fed if k in bad else sample)
        if before is StopperState.FOLLOWING and stopper.state is not StopperState.FOLLOWING:
            trace.braking_from = k
        if trace.stopped_at is not None:
            # held: the same bits; status STOPPED, or PATH_END once the stop has reported
            # it (a stop that ended beyond the path), INVALID_SAMPLE for a bad or late sample
            held_statuses = (StepStatus.STOPPED, StepStatus.INVALID_SAMPLE, path_end_status)
            if not (
                out.tobytes() == trace.q[trace.stopped_at].tobytes()
                and stopper.state is StopperState.STOPPED
                and info.status in held_statuses
            ):
                outcome.fail(
                    "standstill",
                    f"update {k} after standstill at {trace.stopped_at} returned {out.tolist()} "
                    f"(held {trace.q[trace.stopped_at].tolist()}), state {stopper.state.value}, "
                    f"status {info.status.value}",
                )
            held_left -= 1
            if held_left <= 0:
                break
        elif stopper.state is StopperState.STOPPED:
            trace.stopped_at = k
            reported = any(i.status is StepStatus.PATH_END for i in trace.infos)
            path_end_status = StepStatus.PATH_END if reported else StepStatus.STOPPED
    return trace


def _late_by_rule(fed: Any, stopper: pathstop.Stopper) -> bool:
    """The late-packet rule on the path as it stands: ``fed`` equals its newest sample bit for
    bit, and from its last three samples ``|v(k-1)| > min(abar, jbar)`` or ``|v(k-1) + a(k-1)| >
    jbar`` on some axis (tolerance 1e-6).

    The path includes the samples ``revise_path`` replaced: a jump made by a revision is a jump
    of the desired, though no step's ``desired_ratio`` (that of the path at its own cycle)
    reports it.
    """
    samples = stopper.path.samples
    try:
        sample = [float(x) for x in fed]
    except (TypeError, ValueError):
        return False
    if not samples or sample != samples[-1]:
        return False
    d1 = samples[-1]
    d2 = samples[-2] if len(samples) >= 2 else d1
    d3 = samples[-3] if len(samples) >= 3 else d2
    tolerance = 1.0 + 1e-6
    limits = stopper.limits
    for x1, x2, x3, abar, jbar in zip(d1, d2, d3, limits.abar, limits.jbar):
        v = x1 - x2
        a = v - (x2 - x3)
        if abs(v) > min(abar, jbar) * tolerance or abs(v + a) > jbar * tolerance:
            return True
    return False


def _sent_index(case: Case, k: int) -> int:
    """The sample sent at cycle ``k``: one cycle late after the first late packet if it stays."""
    late = case.params.late
    return k - 1 if case.params.late_stays and late and k > min(late) else k


def ends_stream(case: Case) -> bool:
    """True if the online stream calls :meth:`~pathstop.Stopper.end_path` after the last row."""
    return case.plain or case.params.ends_stream


def _check_motion_range(case: Case, outcome: CaseOutcome, q: np.ndarray, where: str) -> None:
    """No command outside the position limits nor faster than the velocity limit."""
    limits = case.limits
    if limits.position_limits is not None:
        low, high = limits.position_limits[:, 0], limits.position_limits[:, 1]
        outside = np.flatnonzero(np.any((q < low) | (q > high), axis=1))
        if outside.size:
            k = int(outside[0])
            outcome.fail("motion_range", f"{where} command {k} outside the position limits")
            return
    if limits.vbar is not None:
        v, _, _ = pathstop.backward_differences(q)
        ratio = np.abs(v) / limits.vbar
        fast = np.flatnonzero(np.any(ratio > 1.0 + 1e-6, axis=1))
        if fast.size:
            k = int(fast[0])
            outcome.fail(
                "motion_range",
                f"{where} step {k} at {float(ratio[k].max()):.9g} x the velocity limit",
            )


def _apply_correction(
    case: Case,
    stopper: pathstop.Stopper,
    outcome: CaseOutcome,
    stream: _Stream,
    correction: Correction,
    k: int,
) -> None:
    """Before update ``k``: try the bad call, then revise the received samples ahead of ``s``."""
    n = case.params.n_axes
    s = stopper.s
    has_s = not math.isnan(s)
    start = math.floor(s) + correction.lead if has_s else k
    if correction.bad is not None or not has_s:
        attempts = {
            "behind": lambda: stopper.revise_path(math.floor(s) if has_s else k - 1, [[0.0] * n]),
            "ahead": lambda: stopper.revise_path(k - 1, [[0.0] * n, [0.0] * n]),
            "nonfinite": lambda: stopper.revise_path(k - 1, [[math.nan] * n]),
            "shape": lambda: stopper.revise_path(k - 1, [[0.0] * (n + 1)]),
        }
        name = correction.bad or "behind"
        try:
            attempts[name]()
        except pathstop.InvalidInputError:
            pass
        else:
            outcome.fail(
                "bad_input_rejected",
                f"revise_path ({name}) at cycle {k}, s = {s!r}, was accepted",
            )
    stream.active.append((start, correction))
    if has_s and start <= k - 1:
        rows = [stream.value(_sent_index(case, m)) for m in range(start, k)]
        stopper.revise_path(start, rows)


# ----------------------------------------------------------------------------------------------
# checks shared by plain and faulty runs


def _check_trace(case: Case, outcome: CaseOutcome, trace: _Trace, budget: int) -> None:
    method = case.params.method
    q = np.array(trace.q)
    if not np.all(np.isfinite(q)):
        bad = int(np.flatnonzero(~np.all(np.isfinite(q), axis=1))[0])
        outcome.fail("finite", f"command {bad} is {q[bad].tolist()}")
    if trace.stopped_at is None:
        outcome.fail("standstill", f"no standstill within {len(trace.q)} cycles (budget {budget})")
    else:
        stop = trace.stopped_at
        first = trace.braking_from if trace.braking_from is not None else case.trigger
        index = pathstop.standstill_index(q[: stop + 1], start=first)
        if index != stop:
            outcome.fail(
                "standstill", f"stopper stopped at {stop}, standstill by definition {index}"
            )
    s = np.array([info.s for info in trace.infos])
    if method in PATH_METHODS:
        k = np.arange(s.size)
        if not np.all(np.isfinite(s)):
            outcome.fail("finite", f"s is not finite at {int(np.flatnonzero(~np.isfinite(s))[0])}")
        elif not np.all(np.diff(s) >= 0.0):
            at = int(np.flatnonzero(np.diff(s) < 0.0)[0]) + 1
            outcome.fail("monotone_s", f"s decreases at cycle {at}: {s[at - 1]!r} -> {s[at]!r}")
        elif not np.all(s <= k):
            at = int(np.flatnonzero(s > k)[0])
            outcome.fail("monotone_s", f"s = {s[at]!r} passes the newest sample at cycle {at}")
    start = trace.braking_from if trace.braking_from is not None else len(trace.q)
    for k in range(start):
        info = trace.infos[k]
        expected = np.array(trace.samples[k], dtype=np.float64)
        if info.status is not StepStatus.FOLLOWING or q[k].tobytes() != expected.tobytes():
            outcome.fail(
                "follows",
                f"cycle {k} before the stop: status {info.status.value}, command {q[k].tolist()} "
                f"for sample {expected.tolist()}",
            )
            break


def _record_limits(
    case: Case, outcome: CaseOutcome, q: np.ndarray, statuses: list[Any], start: int
) -> None:
    """Limit use from the start of the stop; dishonest statuses; rebound."""
    report = pathstop.check_limits(q, case.limits, start=start)
    outcome.limits_ok = report.ok
    outcome.worst_ratio = report.worst_ratio
    outcome.rebound = pathstop.has_rebound(q, start=start)
    dishonest = [int(k) for k in report.violating_steps if statuses[k] in WITHIN_LIMITS]
    outcome.dishonest_steps = len(dishonest)
    if dishonest and case.params.method == STRICT_METHOD:
        k = dishonest[0]
        outcome.fail(
            "honest_status",
            f"step {k} reported {statuses[k].value} but exceeds a limit "
            f"(worst ratio of the stop {report.worst_ratio:.6g})",
        )


def _digest(*parts: Any) -> bytes:
    h = hashlib.sha256()
    for part in parts:
        if isinstance(part, np.ndarray):
            h.update(np.ascontiguousarray(part, dtype=np.float64).tobytes())
        elif isinstance(part, float):
            h.update(struct.pack("<d", part))
        else:
            h.update(repr(part).encode())
    return h.digest()


# ----------------------------------------------------------------------------------------------
# plain arrays: offline, online, causality, path end


def _run_plain(
    case: Case,
    outcome: CaseOutcome,
    stopper_class: type[pathstop.Stopper],
    simulate: Simulate,
) -> None:
    params = case.params
    q_d = case.q_desired
    budget = cycle_budget(case)
    result = simulate(q_d, case.trigger, case.limits, method=params.method, extra_steps=budget)
    stopper = stopper_class(case.limits, method=params.method)
    trace = _online(case, stopper, outcome, _Stream(case), q_d.shape[0] + budget, False)
    _check_trace(case, outcome, trace, budget)
    outcome.status = result.status.value
    outcome.stop_steps = result.stop_steps
    outcome.infeasible_steps = result.infeasible_steps
    if result.status is StopStatus.NOT_STOPPED:
        outcome.fail("standstill", f"offline status not_stopped after {budget} extra cycles")
    if not np.all(np.isfinite(result.q)):
        outcome.fail("finite", "offline commands are not finite")
    stop = result.stop_index
    if pathstop.standstill_index(result.q, start=result.trigger) != stop:
        outcome.fail("standstill", f"offline stop index {stop} is not the first standstill")

    # (4) online equals offline, bit for bit
    online_q = np.array(trace.q[: stop + 1])
    online_s = np.array([info.s for info in trace.infos[: stop + 1]])
    online_status = [info.status for info in trace.infos[result.trigger : stop + 1]]
    if (
        online_q.shape != result.q.shape
        or online_q.tobytes() != result.q.tobytes()
        or online_s.tobytes() != np.asarray(result.s).tobytes()
        or online_status != [step.status for step in result.steps]
        or trace.stopped_at != stop
    ):
        outcome.fail(
            "online_offline", _first_difference(online_q, result.q, trace.stopped_at, stop)
        )

    # (5) causality: change the samples after k, then compare up to k
    first = result.trigger  # the stop may start before the trigger asked for
    last = max(min(stop, q_d.shape[0] - 2), first - 1)
    choices = last - first + 2  # k in [first - 1, last]
    k_c = first - 1 + min(int(params.causality_draw * choices), choices - 1)
    changed = np.array(q_d[: k_c + 2])
    n_axes = q_d.shape[1]
    changed[k_c + 1] += params.causality_shift * (1.0 + np.arange(n_axes) / n_axes)
    # a stop that started by itself before the trigger starts there again
    trigger = min(case.trigger, changed.shape[0] - 1)
    again = simulate(
        changed, trigger, case.limits, method=params.method, extra_steps=params.causality_tail
    )
    n_same = k_c + 1
    if (
        again.q[:n_same].tobytes() != result.q[:n_same].tobytes()
        or np.asarray(again.s[:n_same]).tobytes() != np.asarray(result.s[:n_same]).tobytes()
    ):
        outcome.fail(
            "causal",
            f"changing samples after {k_c} changed commands up to it "
            f"({_first_difference(again.q[:n_same], result.q[:n_same], None, None)})",
        )

    statuses = [StepStatus.FOLLOWING] * result.trigger + [step.status for step in result.steps]
    _record_limits(case, outcome, np.asarray(result.q), statuses, result.trigger)
    _check_path_end(case, outcome, result)
    _check_motion_range(case, outcome, np.asarray(result.q), "offline")
    _check_motion_range(case, outcome, np.array(trace.q), "online")
    outcome.left_path = result.left_path
    if case.clean and params.method == STRICT_METHOD:
        problems = []
        if result.status is not StopStatus.STOPPED:
            problems.append(f"status {result.status.value}")
        if result.left_path:
            problems.append("left the path")
        if not outcome.limits_ok:
            problems.append(f"worst limit ratio {outcome.worst_ratio:.6g}")
        if outcome.rebound:
            problems.append("rebound")
        if problems:
            outcome.fail("clean_stop", ", ".join(problems))
    outcome.digest = _digest(
        params.seed,
        params.method,
        result.q,
        np.asarray(result.s),
        result.status.value,
        online_q,
        [str(info.status.value) for info in trace.infos],
        again.q,
    )


def _first_difference(a: np.ndarray, b: np.ndarray, stop_a: int | None, stop_b: int | None) -> str:
    if a.shape != b.shape:
        return f"shapes {a.shape} and {b.shape}, stops {stop_a} and {stop_b}"
    rows = np.flatnonzero(np.any(a != b, axis=1)) if a.ndim == 2 else []
    if len(rows):
        r = int(rows[0])
        return f"first different command {r}: {a[r].tolist()} vs {b[r].tolist()}"
    return "same commands; path parameter or statuses differ"


def _check_path_end(case: Case, outcome: CaseOutcome, result: pathstop.StopResult) -> None:
    """``PAST_PATH_END`` is flagged exactly for the steps whose command lies beyond the path's end.

    The path ends at the last row (:func:`pathstop.simulate_stop` calls
    :meth:`~pathstop.Stopper.end_path` after it); past it the path continues along its last
    segment. ``PATH_END`` is the status of those steps unless one of them is ``INFEASIBLE``.
    """
    q_d = case.q_desired
    end = q_d.shape[0]
    end_q = [float(x) for x in q_d[end - 1]]
    before = [float(x) for x in q_d[max(end - 2, 0)]]
    direction = [a - b for a, b in zip(end_q, before)]
    beyond_final = False
    for offset, step in enumerate(result.steps):
        k = result.trigger + offset
        command = [float(x) for x in result.q[k]]
        beyond = k >= end and sum((a - b) * d for a, b, d in zip(command, end_q, direction)) > 0.0
        beyond_final = beyond
        flagged = bool(step.flags & StepFlags.PAST_PATH_END)
        expected = StepStatus.INFEASIBLE if not step.feasible else StepStatus.PATH_END
        if flagged != beyond or (beyond and step.status is not expected):
            outcome.fail(
                "faults_reported",
                f"step {k}: status {step.status.value}, flags {step.flags}, command "
                f"{'beyond' if beyond else 'not beyond'} the path end at sample {end - 1}",
            )
            return
    if beyond_final and result.status not in (StopStatus.PATH_END, StopStatus.INFEASIBLE):
        outcome.fail("faults_reported", f"stop ends beyond the path, status {result.status.value}")


# ----------------------------------------------------------------------------------------------
# invalid samples and corrections: online only


def _run_faults(case: Case, outcome: CaseOutcome, stopper_class: type[pathstop.Stopper]) -> None:
    params = case.params
    budget = cycle_budget(case)
    max_cycles = case.q_desired.shape[0] + budget
    stopper = stopper_class(case.limits, method=params.method)
    trace = _online(case, stopper, outcome, _Stream(case), max_cycles, True)
    _check_trace(case, outcome, trace, budget)
    infos = trace.infos
    statuses = [info.status for info in infos]
    n_rows = case.q_desired.shape[0]
    ends = ends_stream(case)
    # after the end of the path (the stream's, or a stalled one's) every sample is ignored,
    # bad ones too
    bad = {
        x.index for x in params.invalid if not (x.index < len(trace.ended) and trace.ended[x.index])
    }
    late = set(params.late)
    ignored_at: set[int] = set()
    for k, info in enumerate(infos):
        invalid = bool(info.flags & StepFlags.INVALID_SAMPLE)
        is_late = bool(info.flags & StepFlags.LATE_SAMPLE)
        # a repeat is late after a moving desired: a late packet, the repeated last row of a
        # stream that does not end, or a sample back after the wild one held steps get
        # (or one whose path an ignored sample's extrapolation or a jump continued); and any
        # repeat of the path's newest sample for which the rule holds on the path as it stood,
        # revisions included (a revision's jump is reported by no step before)
        wild = trace.stopped_at is not None and k > trace.stopped_at + 2
        extrapolated = any(
            m in ignored_at or infos[m].flags & StepFlags.DESIRED_OVER_LIMITS
            for m in range(max(k - 3, 0), k)
        )
        late_allowed = (
            (k in late and k - 1 not in bad)
            or (not ends and k >= n_rows)
            or wild
            or extrapolated
            or trace.late_by_rule[k]
        )
        ignored = invalid or is_late
        if ignored:
            ignored_at.add(k)
        expected = (
            StepStatus.INFEASIBLE
            if not info.feasible
            else StepStatus.INVALID_SAMPLE
            if ignored
            else None
        )
        if (
            invalid != (k in bad)
            or (is_late and not late_allowed)
            or (expected is not None and info.status is not expected)
            or (not ignored and info.status is StepStatus.INVALID_SAMPLE)
        ):
            outcome.fail(
                "faults_reported",
                f"cycle {k}: status {info.status.value}, flags {info.flags}, sample "
                f"{'invalid' if k in bad else 'late' if k in late else 'valid'}",
            )
            break
    first_bad = min((k for k in bad if k < len(infos)), default=None)
    if (
        first_bad is not None
        and first_bad < case.trigger
        and (trace.braking_from is None or trace.braking_from > first_bad)
    ):
        outcome.fail(
            "faults_reported",
            f"invalid sample {first_bad} while following did not start the stop "
            f"(it started at {trace.braking_from})",
        )
    stop = trace.stopped_at if trace.stopped_at is not None else len(trace.q) - 1
    q = np.array(trace.q[: stop + 1])
    start = trace.braking_from if trace.braking_from is not None else case.trigger
    steps = infos[start : stop + 1]
    outcome.stop_steps = stop - start
    outcome.infeasible_steps = sum(1 for info in steps if not info.feasible)
    if trace.stopped_at is None:
        outcome.status = StopStatus.NOT_STOPPED.value
    elif outcome.infeasible_steps:
        outcome.status = StopStatus.INFEASIBLE.value
    elif any(info.status is StepStatus.PATH_END for info in steps):
        outcome.status = StopStatus.PATH_END.value
    elif any(info.status is StepStatus.OFF_PATH for info in steps):
        outcome.status = StopStatus.OFF_PATH.value
    else:
        outcome.status = StopStatus.STOPPED.value
    outcome.left_path = any(info.flags & StepFlags.LEFT_PATH for info in steps)
    _check_motion_range(case, outcome, np.array(trace.q), "online")
    if q.shape[0] > start:
        report = pathstop.check_limits(q, case.limits, start=start)
        outcome.limits_ok = report.ok
        outcome.worst_ratio = report.worst_ratio
        outcome.rebound = pathstop.has_rebound(q, start=start)
        dishonest = [
            int(k) for k in report.violating_steps if statuses[k] in WITHIN_LIMITS and k not in bad
        ]
        outcome.dishonest_steps = len(dishonest)
        if dishonest and params.method == STRICT_METHOD:
            outcome.fail(
                "honest_status",
                f"step {dishonest[0]} reported {statuses[dishonest[0]].value} but exceeds a limit",
            )
    # the same stream again after reset(): the same bits
    stopper.reset()
    replay_outcome = CaseOutcome(params.seed, params.method, outcome.kind)
    replay = _online(case, stopper, replay_outcome, _Stream(case), max_cycles, True)
    first = np.array(trace.q)
    second = np.array(replay.q)
    if first.tobytes() != second.tobytes() or [i.status for i in replay.infos] != statuses:
        outcome.fail("reset_replay", _first_difference(second, first, None, None))
    outcome.digest = _digest(
        params.seed,
        params.method,
        first,
        np.array([info.s for info in infos]),
        [str(status.value) for status in statuses],
    )
