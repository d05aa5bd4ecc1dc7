"""Per-step compute time of every method, measured in one process with ``perf_counter_ns``.

pathstop: the time of ``Stopper.update`` for each braking step. The path up to
``_FOLLOW_CYCLES`` before the trigger is fed with ``Stopper.follow``, the last cycles before it
with ``update`` (untimed), and each cycle's sample is read as the control loop receives it, one
row at a time: nothing but the stopper runs between two timed calls. (A harness that builds
a list of 20,000 row views right before the trigger flushes the caches before the first
braking step; that alone raised `ali`'s p99 from about 25 to 55 µs here.)
Classic scaling: ``ClassicScaling.update`` likewise. ``benchmarks.run`` calls :func:`measure` with
its own records frozen out of the garbage collector's passes (``gc.freeze``): without it the
collector scanning the 5,000 stop records of the benchmark raised `ali`'s p99 from about 20 to
25 µs. Ruckig: the time of the
raw ``otg.update(inp, out)`` call per cycle of a 6-DoF stop, twice: as Ruckig's online loop runs
it (it plans once and then samples its stored trajectory), and with ``otg.reset()`` before every
cycle so that every update plans the stop anew from the current state ("recompute"), which is
what a pathstop step does.
"""

from __future__ import annotations

import gc
import time
from collections.abc import Sequence
from typing import Any

import numpy as np

import pathstop
from benchmarks.cases import BenchCase
from pathstop.baselines import ClassicScaling, RuckigStop, TimeScaling

_MAX_EXTRA = 20_000
# following cycles run through ``update`` before the trigger, as in the control loop
_FOLLOW_CYCLES = 50


def _time_online(stopper: Any, case: BenchCase) -> list[int]:
    q = case.q_desired
    n, trigger = q.shape[0], case.trigger
    first_followed = max(trigger - _FOLLOW_CYCLES, 0)
    if first_followed > 0:
        stopper.follow(q[:first_followed])
    for k in range(first_followed, trigger):
        stopper.update(q[k])
    stopper.trigger()
    last = q[n - 1]
    samples = []
    clock = time.perf_counter_ns
    stopped = pathstop.StopperState.STOPPED
    for k in range(trigger, n + _MAX_EXTRA):
        row = q[k] if k < n else last
        begin = clock()
        stopper.update(row)
        end = clock()
        samples.append(end - begin)
        if stopper.state is stopped:
            break
    return samples


def _time_ruckig(case: BenchCase, synchronization: str, recompute: bool) -> list[int]:
    import ruckig

    stopper = RuckigStop(case.limits, synchronization)
    stopper.follow(case.q_desired[: case.trigger])
    stopper.set_input_from_history()
    otg, inp, out = stopper.otg, stopper.input, stopper.output
    working = ruckig.Result.Working
    clock = time.perf_counter_ns
    samples = []
    for _ in range(case.q_desired.shape[0] + _MAX_EXTRA):
        if recompute:
            otg.reset()
        begin = clock()
        result = otg.update(inp, out)
        end = clock()
        samples.append(end - begin)
        out.pass_to_input(inp)
        if result != working:
            break
    return samples


def measure(
    cases: Sequence[BenchCase], methods: Sequence[str], with_ruckig: bool
) -> dict[str, dict[str, Any]]:
    """Per-step times [ns] by method over ``cases``; summary statistics in microseconds."""
    timings: dict[str, list[int]] = {}
    for method in methods:
        if "ruckig" in method:
            continue
        gc.collect()
        samples: list[int] = []
        for case in cases:
            if method == "classic":
                stopper: Any = ClassicScaling(case.limits)
            elif method == "time-scaling":
                stopper = TimeScaling(case.limits)
            else:
                stopper = pathstop.Stopper(case.limits, method=method)
            samples.extend(_time_online(stopper, case))
        timings[method] = samples
    if with_ruckig:
        for label, synchronization, recompute in (
            ("ruckig-per-axis (online loop)", "none", False),
            ("ruckig-per-axis (recompute)", "none", True),
            ("ruckig-sync (online loop)", "time", False),
            ("ruckig-sync (recompute)", "time", True),
        ):
            gc.collect()
            samples = []
            for case in cases:
                samples.extend(_time_ruckig(case, synchronization, recompute))
            timings[label] = samples
    return {label: summarize(samples) for label, samples in timings.items()}


def summarize(samples_ns: Sequence[int]) -> dict[str, Any]:
    values = np.asarray(samples_ns, dtype=float) / 1000.0
    return {
        "steps": int(values.size),
        "p50_us": float(np.percentile(values, 50)),
        "p99_us": float(np.percentile(values, 99)),
        "max_us": float(values.max()),
        "mean_us": float(values.mean()),
    }
