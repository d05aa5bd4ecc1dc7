"""Speed and separation monitoring on the KR 16-2: full speed, 30 %, stop, resume, program end.

The scenario of ISO/TS 15066: a person enters the warning zone and the robot slows to 30 % of
its programmed speed, enters the protective zone and it stops, leaves and it resumes; the
program runs to its end. The program is the paper's blended LIN move
(:func:`pathstop.scenarios.blended_lin`). Three ways to follow the events:

* ``ali``: :meth:`Stopper.set_speed` (:func:`pathstop.simulate_speed`), on the path;
* ``time-scaling``: the program's time scaled by a rate-limited factor
  (:class:`pathstop.baselines.TimeScaling`), on the path, blind to the jerk and the bends;
* ``ruckig-sync``: Ruckig's velocity interface, time-synchronised, which can only stop (it has
  no path to go back to): the stop event, from the program at full speed.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from pathstop._validation import FloatArray
from pathstop.checks import check_limits
from pathstop.kinematics import tcp_deviation
from pathstop.scenarios import Scenario, blended_lin
from pathstop.simulate_speed import SpeedEvent, cycles_to_target, simulate_speed

__all__ = ["SeparationRun", "separation_events", "run_separation", "separation_metrics"]

SLOW_SPEED = 0.3
"""Fraction of the programmed speed in the warning zone."""


@dataclass(frozen=True)
class SeparationRun:
    """The scenario and the commands of each method.

    Attributes
    ----------
    scenario
        The program (KR 16-2 blended LIN) and its limits.
    events
        ``(k, fraction)``: 30 % at the scenario's trigger, stop, resume.
    q
        Commands per method [rad], shape ``(M, 6)`` each.
    speed
        Speed along the path per method, as a fraction of the program's [-] (``nan`` where a
        method has none).
    """

    scenario: Scenario
    events: tuple[SpeedEvent, ...]
    q: dict[str, FloatArray]
    speed: dict[str, FloatArray]


def separation_events(scenario: Scenario) -> tuple[SpeedEvent, ...]:
    """30 % at the trigger, a stop 0.4 s later, a resume 0.6 s after the stop."""
    slow = scenario.trigger
    stop = slow + round(0.4 / scenario.cycle_time)
    return ((slow, SLOW_SPEED), (stop, 0.0), (stop + round(0.6 / scenario.cycle_time), 1.0))


def _time_scaling(scenario: Scenario, events: tuple[SpeedEvent, ...], rows: int) -> Any:
    """The events through TimeScaling, to its standstill at the program's end."""
    from pathstop.baselines import TimeScaling
    from pathstop.status import StopperState

    baseline = TimeScaling(scenario.limits)
    todo = dict(events)
    q, speed = [], []
    n = scenario.q.shape[0]
    for k in range(rows + 10 * n):
        if k in todo:
            baseline.set_speed(todo[k])
        q.append(baseline.update(scenario.q[min(k, n - 1)]))
        speed.append(baseline.speed)
        if k >= max(rows, n) and baseline.state is StopperState.STOPPED:
            break
    return np.array(q), np.array(speed)


def _ruckig_stop(scenario: Scenario, stop: int, rows: int) -> FloatArray:
    from pathstop.baselines import make_baseline

    baseline = make_baseline("ruckig-sync", scenario.limits)
    baseline.follow(scenario.q[:stop])
    baseline.trigger()
    n = scenario.q.shape[0]
    return np.array([baseline.update(scenario.q[min(k, n - 1)]) for k in range(stop, rows)])


def run_separation(scenario: Scenario | None = None, ruckig: bool = True) -> SeparationRun:
    """Run the events with ``ali`` and time scaling (and Ruckig's stop, if installed).

    ``scenario`` defaults to :func:`pathstop.scenarios.blended_lin` with its defaults.
    """
    scenario = blended_lin() if scenario is None else scenario
    events = separation_events(scenario)
    result = simulate_speed(scenario.q, events, scenario.limits)
    rows = result.q.shape[0]
    q: dict[str, FloatArray] = {"ali": np.asarray(result.q)}
    speed: dict[str, FloatArray] = {"ali": np.asarray(result.speed)}
    q["time-scaling"], speed["time-scaling"] = _time_scaling(scenario, events, rows)
    if ruckig:
        try:
            stop = events[1][0]
            tail = _ruckig_stop(scenario, stop, rows)
        except ImportError:  # MissingExtraError too: Ruckig is the bench extra
            pass
        else:
            q["ruckig-sync"] = np.concatenate([scenario.q[:stop], tail])
            speed["ruckig-sync"] = np.full(rows, np.nan)
    return SeparationRun(scenario, events, q, speed)


def separation_metrics(run: SeparationRun) -> dict[str, dict[str, Any]]:
    """Limit use, TCP deviation and the cycles to each target, per method."""
    out: dict[str, dict[str, Any]] = {}
    scenario = run.scenario
    start = run.events[0][0]
    for method, q in run.q.items():
        report = check_limits(q, scenario.limits)
        tcp = tcp_deviation(scenario.robot, q[start:], scenario.q)
        reached = [
            cycles_to_target(
                run.speed[method],
                q,
                k,
                run.events[i + 1][0] if i + 1 < len(run.events) else q.shape[0],
                fraction,
            )
            for i, (k, fraction) in enumerate(run.events)
        ]
        out[method] = {
            "max_acc_ratio": float(report.max_acc_ratio),
            "max_jerk_ratio": float(report.max_jerk_ratio),
            "max_tcp_deviation_mm": float(tcp.max() * 1e3),
            "cycles_to_targets": reached,
            "ends_at_program_end": bool(np.allclose(q[-1], scenario.q[-1], atol=1e-12)),
        }
    return out
