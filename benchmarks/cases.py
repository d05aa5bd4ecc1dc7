"""The case sets of the benchmark: the corpus, and the KR 16-2 scenarios when they exist.

The scenarios (``pathstop.scenarios``) and the kinematics (``pathstop.kinematics.KR16``) are
written on other branches; this module includes them when they can be imported and says why
not otherwise, so that the benchmark runs either way.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

import pathstop
from pathstop import corpus

SCENARIO_FUNCTIONS = ("blended_lin", "sine_overlay")
DEFAULT_SCENARIO_TRIGGERS = 8


@dataclass(frozen=True, eq=False)
class BenchCase:
    """One stop of the benchmark: where it comes from and what to stop."""

    name: str
    case_set: str  # "corpus" or "scenario"
    family: str
    q_desired: np.ndarray
    limits: pathstop.Limits
    trigger: int
    parameters: dict[str, Any] = field(default_factory=dict)


def corpus_cases(n_cases: int, seed: int) -> list[BenchCase]:
    return [
        BenchCase(c.name, "corpus", c.family, c.q_desired, c.limits, c.trigger, dict(c.parameters))
        for c in corpus.generate(n_cases, seed=seed)
    ]


def _kr16_limits() -> pathstop.Limits:
    """Default limits of the bundled KR 16-2 data at its 250 Hz sample time."""
    import json
    from importlib import resources

    text = resources.files("pathstop").joinpath("data/kuka_kr16_2.json").read_text()
    data = json.loads(text)
    values = data["acceleration_and_jerk"]
    return pathstop.Limits(values["max_acceleration"], values["max_jerk"], data["sample_time"])


def _find(obj: Any, names: Sequence[str]) -> Any:
    for name in names:
        if isinstance(obj, dict) and name in obj:
            return obj[name]
        if hasattr(obj, name):
            return getattr(obj, name)
    return None


def _scenario_parts(obj: Any) -> tuple[np.ndarray, pathstop.Limits | None, list[int] | None]:
    """Desired array, limits and triggers of a scenario object of unknown exact shape."""
    q = _find(obj, ("q_desired", "q", "trajectory", "joints"))
    limits = _find(obj, ("limits",))
    triggers = _find(obj, ("triggers", "trigger"))
    if q is None and isinstance(obj, (tuple, list)):
        for item in obj:
            if isinstance(item, np.ndarray) and item.ndim == 2 and q is None:
                q = item
            elif isinstance(item, pathstop.Limits):
                limits = item
            elif isinstance(item, (list, tuple, np.ndarray)) and np.ndim(item) == 1:
                triggers = item
    if q is None and isinstance(obj, np.ndarray):
        q = obj
    if q is None:
        raise TypeError(f"no desired trajectory found in {type(obj).__name__}")
    q = np.asarray(q, dtype=float)
    if triggers is not None:
        triggers = [int(t) for t in np.atleast_1d(triggers)]
    if limits is not None and not isinstance(limits, pathstop.Limits):
        limits = None
    return q, limits, triggers


def scenario_cases() -> tuple[list[BenchCase], list[str]]:
    """The KR 16-2 scenarios with their triggers, and notes on what was left out and why."""
    notes: list[str] = []
    try:
        scenarios = importlib.import_module("pathstop.scenarios")
    except ImportError as error:
        return [], [f"KR 16-2 scenarios skipped: `pathstop.scenarios` is not importable ({error})."]
    cases: list[BenchCase] = []
    for function_name in SCENARIO_FUNCTIONS:
        function = getattr(scenarios, function_name, None)
        if function is None:
            notes.append(f"scenario `{function_name}` skipped: not in pathstop.scenarios.")
            continue
        try:
            q, limits, triggers = _scenario_parts(function())
        except (TypeError, ValueError) as error:
            notes.append(f"scenario `{function_name}` skipped: {error}.")
            continue
        if limits is None:
            limits = _kr16_limits()
            notes.append(f"scenario `{function_name}`: no limits given, used the KR 16-2 defaults.")
        n = q.shape[0]
        spread = np.linspace(0.1 * n, 0.9 * n, DEFAULT_SCENARIO_TRIGGERS).round().astype(int)
        own = sorted(set(triggers or []))
        notes.append(
            f"scenario `{function_name}`: its own trigger{'s' if len(own) != 1 else ''} "
            f"{', '.join(map(str, own)) or '(none)'} and {DEFAULT_SCENARIO_TRIGGERS} evenly "
            f"spaced ones from 10 % to 90 % of its {n} samples."
        )
        triggers = sorted(set(own) | {int(x) for x in spread})
        report = pathstop.check_limits(q, limits)
        if not report.ok:
            notes.append(
                f"scenario `{function_name}`: the desired trajectory itself uses "
                f"{report.worst_ratio:.3f} of its limits."
            )
        q.setflags(write=False)
        for trigger in triggers:
            if 1 <= trigger <= q.shape[0] - 1:
                name = f"{function_name}@{trigger}"
                cases.append(BenchCase(name, "scenario", function_name, q, limits, trigger))
    return cases, notes


def tcp_function() -> tuple[Callable[[np.ndarray], np.ndarray] | None, str]:
    """``q (N, 6) -> TCP positions (N, 3) [m]`` of the KR 16-2, or ``None`` and why not."""
    try:
        kinematics = importlib.import_module("pathstop.kinematics")
    except ImportError as error:
        return None, f"TCP deviation skipped: `pathstop.kinematics` is not importable ({error})."
    robot = getattr(kinematics, "KR16", None)
    if robot is None:
        return None, "TCP deviation skipped: `pathstop.kinematics` has no `KR16`."
    if isinstance(robot, type):
        robot = robot()
    method = getattr(robot, "tcp_positions", None)
    if method is None:
        return None, "TCP deviation skipped: `KR16` has no `tcp_positions`."

    def tcp(q: np.ndarray) -> np.ndarray:
        return np.asarray(method(np.asarray(q, dtype=float)), dtype=float).reshape(-1, 3)

    return tcp, "TCP deviation: KR 16-2 forward kinematics of `pathstop.kinematics.KR16`."
