"""Cost of a cycle under a speed override: ali's ``Stopper.update`` against time scaling.

What it measures. Random event sequences on ``pathstop.corpus.generate(N, seed)`` (the events
of :func:`benchmarks.speed.random_events`) run cycle by cycle in this one process; each
``update`` is timed with ``time.perf_counter``. Cycles are grouped by what the stopper did:

* ``changing``: ``StepStatus.OVERRIDE`` while the speed still moves to its target (the change
  plans: the room, the release of each candidate, the release checked exactly);
* ``held``: ``OVERRIDE`` with the speed as it was (at the target: one exact check);
* ``braking``: a stop's braking step (``ali``'s compiled core where it is built);
* ``following``: the program's own samples.

The rate-limited time-scaling baseline (:class:`pathstop.baselines.TimeScaling`) runs the same
sequences; its cycles are grouped by whether its factor is moving. Medians and p99 of one run,
side by side.

Run: ``python -m benchmarks.speed_timing [--sequences N] [--seed S] [--out PATH]`` (defaults:
100 sequences, seed 1, ``benchmarks/results/speed-timing.md``). About a minute.
"""

from __future__ import annotations

import argparse
import platform
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

import pathstop
from benchmarks.report import table, write_report
from benchmarks.speed import random_events
from pathstop import corpus
from pathstop.baselines import TimeScaling
from pathstop.methods.ali import compiled
from pathstop.status import StepStatus

RESULTS = Path(__file__).resolve().parent / "results"
EXTRA_CYCLES = 300
"""Cycles run past the program's last sample (a slow command is still on its way there)."""


def ali_cycles(q_d: np.ndarray, limits: pathstop.Limits, events: dict[int, float],
                times: dict[str, list[float]], digest: Any = None) -> None:  # fmt: skip
    """Time each ``update`` into ``times`` by what the stopper did; every command also into
    ``digest`` (a :mod:`hashlib` hash) where one is given."""
    stopper = pathstop.Stopper(limits)
    n = q_d.shape[0]
    for k in range(n + EXTRA_CYCLES):
        if k == n:
            stopper.end_path()
        if k in events:
            stopper.set_speed(events[k])
        before = stopper.speed
        start = time.perf_counter()
        command = stopper.update(q_d[min(k, n - 1)])
        elapsed = time.perf_counter() - start
        if digest is not None:
            digest.update(command.tobytes())
        step = stopper.last_step
        assert step is not None
        if step.status is StepStatus.OVERRIDE:
            times["held" if stopper.speed == before else "changing"].append(elapsed)
        elif step.status is StepStatus.BRAKING:
            times["braking"].append(elapsed)
        elif step.status is StepStatus.FOLLOWING:
            times["following"].append(elapsed)


def _time_scaling_cycles(q_d: np.ndarray, limits: pathstop.Limits, events: dict[int, float],
                         times: dict[str, list[float]]) -> None:  # fmt: skip
    baseline = TimeScaling(limits)
    n = q_d.shape[0]
    for k in range(n + EXTRA_CYCLES):
        if k in events:
            baseline.set_speed(events[k])
        before = baseline.speed
        start = time.perf_counter()
        baseline.update(q_d[min(k, n - 1)])
        elapsed = time.perf_counter() - start
        times["changing" if baseline.speed != before else "held"].append(elapsed)


def _row(label: str, values: list[float]) -> tuple[str, str, str, str]:
    if not values:
        return label, "0", "-", "-"
    micro = np.asarray(values) * 1e6
    return label, f"{micro.size:,}", f"{np.median(micro):,.1f}", f"{np.percentile(micro, 99):,.1f}"


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sequences", type=int, default=100)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--out", type=Path, default=RESULTS / "speed-timing.md")
    args = parser.parse_args(argv)
    rng = np.random.default_rng(args.seed)
    ali: dict[str, list[float]] = {"changing": [], "held": [], "braking": [], "following": []}
    scaling: dict[str, list[float]] = {"changing": [], "held": []}
    start = time.perf_counter()
    for case in corpus.generate(args.sequences, seed=args.seed):
        events = dict(random_events(rng, case.q_desired.shape[0]))
        ali_cycles(case.q_desired, case.limits, events, ali)
        _time_scaling_cycles(case.q_desired, case.limits, events, scaling)
    seconds = time.perf_counter() - start
    command = f"python -m benchmarks.speed_timing --sequences {args.sequences} --seed {args.seed}"
    core = "compiled core" if compiled.ALI_COMPILED else "pure Python"
    lines = [
        "# Cost of a cycle under a speed override",
        "",
        f"`{command}` ({seconds:.0f} s, one process, {platform.python_implementation()} "
        f"{platform.python_version()}, `ali` stops in the {core}; the change of speed is "
        "Python). Per `update`, in microseconds:",
        "",
        *table(
            ("cycle", "cycles", "p50 [us]", "p99 [us]"),
            (
                _row("ali, speed changing (`set_speed`)", ali["changing"]),
                _row("ali, speed held at its target", ali["held"]),
                _row("ali, a stop's braking step", ali["braking"]),
                _row("ali, following the program", ali["following"]),
                _row("time scaling, factor changing", scaling["changing"]),
                _row("time scaling, factor held", scaling["held"]),
            ),
        ),
    ]
    write_report(lines, args.out)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
