"""Which rebounds of one-axis fuzz programs no stop could avoid: a certificate by linear program.

A clean ``ali`` stop fails the fuzz invariant ``clean_stop`` if it rebounds. Where the program
moves one axis and that axis turns back a few samples after the trigger, a path-accurate stop
without a rebound must come to rest before the turn. For one axis this is a question of
distance: the path offers ``room`` (the travel from ``q(trigger-1)`` to the turn, on the
samples or on the C2 curve through them, whichever is farther), and the shortest stop within
the limits that never reverses needs ``travel``. That least travel is a linear program over the
positions of the stop (backward differences, ``|a| <= abar``, ``|j| <= jbar``, velocity never
against the motion, standstill ``q(t+K) = q(t+K-1) = q(t+K-2)``; scipy's HiGHS). If
``travel > room``, or if no stop within the limits avoids reversing at all, no stop within the
limits stays on the path without a rebound: the case asks for something that does not exist.

Run: ``python -m benchmarks.fuzz.unavoidable SWEEP.json`` (a ``--json`` summary of
``python -m benchmarks.fuzz``); needs scipy (the ``dev`` extra).
"""

from __future__ import annotations

import argparse
import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from benchmarks.fuzz.cases import build_case, draw_case
from pathstop.curve import segment
from pathstop.path import DesiredPath

__all__ = ["Verdict", "classify", "least_travel", "room_before_turn"]

_STEPS = (80, 400, 1500)  # stop lengths tried for the linear program


def least_travel(history: np.ndarray, abar: float, jbar: float, steps: int) -> float | None:
    """Least travel of a stop of ``steps`` steps in ``+`` direction that never reverses.

    ``history`` holds ``q(t-3), q(t-2), q(t-1)`` of an axis moving in ``+``; limits per step.
    Returns the travel from ``q(t-1)``, or ``None`` if no such stop exists.
    """
    from scipy.optimize import linprog

    scale = abar  # HiGHS' tolerances are absolute: work in units of abar, relative to q(t-1)
    h = (np.asarray(history, dtype=float) - float(history[-1])) / scale
    jerk = jbar / scale
    n = steps + 1  # unknowns q(t..t+K); positions after t+K are held
    rows: list[np.ndarray] = []
    bounds: list[float] = []

    def add(combo: list[tuple[float, int]], lo: float | None, hi: float | None) -> None:
        coeff, const = np.zeros(n), 0.0
        for weight, index in combo:
            if index >= 0:
                coeff[min(index, n - 1)] += weight
            else:
                const += weight * float(h[3 + index])
        if hi is not None:
            rows.append(coeff)
            bounds.append(hi - const)
        if lo is not None:
            rows.append(-coeff)
            bounds.append(const - lo)

    for m in range(n + 2):
        add([(1.0, m), (-2.0, m - 1), (1.0, m - 2)], -1.0, 1.0)  # acceleration
        add([(1.0, m), (-3.0, m - 1), (3.0, m - 2), (-1.0, m - 3)], -jerk, jerk)  # jerk
        add([(1.0, m), (-1.0, m - 1)], 0.0, None)  # velocity never reverses
    objective = np.zeros(n)
    objective[-1] = 1.0
    result = linprog(
        objective, A_ub=np.array(rows), b_ub=np.array(bounds), bounds=[(None, None)] * n
    )
    return None if result.status != 0 else float(result.fun) * scale


def room_before_turn(x: np.ndarray, trigger: int) -> tuple[float, bool]:
    """Travel the path offers from ``x[trigger-1]`` in its direction before it turns back.

    The farther of the extreme sample and the extreme of the C2 curve through the samples
    (:mod:`pathstop.curve`, 65 points a segment) up to the sample after the turn. Returns the
    room and whether the path turns at all (else it ends moving or at rest).
    """
    sign = 1.0 if x[trigger - 1] > x[trigger - 2] else -1.0
    m = trigger - 1
    while m + 1 < len(x) and sign * (x[m + 1] - x[m]) > 0.0:
        m += 1
    turns = m + 1 < len(x)
    room = sign * (x[m] - x[trigger - 1])
    path = DesiredPath(1)
    for value in x[: min(m + 2, len(x))]:
        path.append([float(value)])
    t = np.linspace(0.0, 1.0, 65)
    for j in range(trigger - 1, min(m + 1, len(x) - 1)):
        c = [coefficient[0] for coefficient in segment(path, j)]
        curve = c[0] + t * (c[1] + t * (c[2] + t * (c[3] + t * (c[4] + t * c[5]))))
        room = max(room, float(np.max(sign * (curve - x[trigger - 1]))))
    return room, turns


@dataclass(frozen=True)
class Verdict:
    """What the certificate says about one failing case."""

    seed: int
    reason: str
    """``unavoidable`` (the least travel exceeds the room), ``reversal forced`` (no stop within
    the limits avoids reversing at all), ``avoidable`` (a stop on the path without reversal
    exists), ``no certificate`` (several axes, and the search of
    :mod:`benchmarks.space.certificate` found no such stop), ``at rest``, ``no turn``."""
    room: float = float("nan")
    travel: float = float("nan")


def classify(seed: int, profile: str = "full") -> Verdict:
    """Certify (or not) that case ``seed``'s rebound could not be avoided on the path."""
    case = build_case(draw_case(seed, profile))
    q, trigger = case.q_desired, case.trigger
    moving = [i for i in range(q.shape[1]) if np.ptp(q[max(trigger - 3, 0) :, i]) > 0.0]
    if len(moving) != 1 or trigger < 3:
        return _certified(seed, case)
    axis = moving[0]
    x = q[:, axis]
    if x[trigger - 1] == x[trigger - 2]:
        return Verdict(seed, "at rest")
    room, turns = room_before_turn(x, trigger)
    if not turns:
        return Verdict(seed, "no turn", room)
    sign = 1.0 if x[trigger - 1] > x[trigger - 2] else -1.0
    abar, jbar = float(case.limits.abar[axis]), float(case.limits.jbar[axis])
    for steps in _STEPS:
        travel = least_travel(sign * x[trigger - 3 : trigger], abar, jbar, steps)
        if travel is not None:
            reason = "unavoidable" if travel > room * (1.0 + 1e-6) else "avoidable"
            return Verdict(seed, reason, room, travel)
    return Verdict(seed, "reversal forced", room)


def _certified(seed: int, case: Any) -> Verdict:
    """Several axes: the on-path certificate of :mod:`benchmarks.space.certificate`.

    It searches warps of the C2 curve and the on-path optimiser for a stop within the limits
    that never reverses (``avoidable``); the program's own stop does not count here, since it
    may pass the turning point the stop rebounds at.
    """
    import pathstop
    from benchmarks.space.certificate import certify

    q, trigger, limits = case.q_desired, case.trigger, case.limits
    found = certify(q, trigger, limits, pathstop.lower_bound_steps(q, trigger, limits))
    if found.found and found.kind != "program":
        return Verdict(seed, "avoidable")
    return Verdict(seed, "no certificate")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("sweep", type=Path, help="JSON summary of python -m benchmarks.fuzz")
    parser.add_argument("--method", default="ali")
    args = parser.parse_args()
    summary = json.loads(args.sweep.read_text())
    counts: dict[str, int] = {}
    for failure in summary["failing"]:
        if failure["method"] != args.method:
            continue
        why = ", ".join(f"{k}: {v}" for k, v in failure["failures"].items())
        if "rebound" in why:
            verdict = classify(failure["seed"], summary["profile"])
        else:
            verdict = Verdict(failure["seed"], "no rebound")
        counts[verdict.reason] = counts.get(verdict.reason, 0) + 1
        print(
            f"{verdict.seed}  {why:<40s} {verdict.reason:<13s} "
            f"room {verdict.room:.4g}  least travel {verdict.travel:.4g}"
        )
    print(", ".join(f"{k}: {v}" for k, v in sorted(counts.items())))


if __name__ == "__main__":
    main()
