"""Benchmark: a stop map of 10,000 triggers of a 6-axis program (target: at most 10 s here).

Run from the repository root::

    .venv/bin/python -m benchmarks.bench_stop_map            # 10,000 triggers, all cores
    .venv/bin/python -m benchmarks.bench_stop_map --quick    # 1,000 triggers

The program: blended point-to-point moves of a 6-axis arm (quintic profiles, consecutive moves
overlapping by 30 %), at rest at both ends, sampled at the KR 16-2 data file's 250 Hz and using
at most about 85 % of its default acceleration and 55 % of its jerk limits. Every sample from 1
on is a trigger. Besides the wall time of the whole map the script measures what one stop costs
with and without the samples before the trigger, to say where the time goes. Results go to
benchmarks/results/stop_map.md.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import time
from importlib import resources
from pathlib import Path

import numpy as np

import pathstop
import pathstop.resample

RESULTS = Path(__file__).resolve().parent / "results" / "stop_map.md"


def kr16_limits() -> pathstop.Limits:
    data = json.loads((resources.files("pathstop") / "data" / "kuka_kr16_2.json").read_text())
    block = data["acceleration_and_jerk"]
    return pathstop.Limits(block["max_acceleration"], block["max_jerk"], data["sample_time"])


def ptp_program(
    n_samples: int, limits: pathstop.Limits, seed: int = 0, use: float = 0.45, blend: float = 0.3
) -> np.ndarray:
    """Blended quintic point-to-point moves between random poses, at rest at both ends.

    Each move alone uses ``use`` of every axis' acceleration and jerk limit (a quintic's peak
    acceleration is 5.7735 d/T^2 and its peak jerk 60 d/T^3 for a move d in time T); the next
    move starts when ``1 - blend`` of the previous one is done, so overlapping moves add up.
    """
    rng = np.random.default_rng(seed)
    cycle = limits.cycle_time
    span = np.array([1.5, 0.8, 1.2, 2.0, 1.5, 2.5])[: limits.n_axes]
    t = np.arange(n_samples) * cycle
    q = np.zeros((n_samples, limits.n_axes))
    start = 0.04
    while True:
        delta = rng.uniform(-1.0, 1.0, limits.n_axes) * span
        duration = max(
            float(np.max(np.sqrt(5.7735 * np.abs(delta) / (use * limits.max_acceleration)))),
            float(np.max(np.cbrt(60.0 * np.abs(delta) / (use * limits.max_jerk)))),
        )
        duration = float(np.ceil(duration / cycle) * cycle)
        if start + duration > t[-1] - 0.2:
            break
        tau = np.clip((t - start) / duration, 0.0, 1.0)
        q += delta * (10 * tau**3 - 15 * tau**4 + 6 * tau**5)[:, None]
        start += duration * (1.0 - blend)
    return q


def following_cost(q: np.ndarray, limits: pathstop.Limits) -> float:
    """Seconds per Stopper.update while following (what every sample before a trigger costs)."""
    stopper = pathstop.Stopper(limits)
    begin = time.perf_counter()
    for row in q:
        stopper.update(row)
    return (time.perf_counter() - begin) / q.shape[0]


def windowed_stop_cost(
    q: np.ndarray, limits: pathstop.Limits, triggers: np.ndarray
) -> tuple[float, float]:
    """Seconds per stop and per braking step when simulate_stop sees only 3 samples of history.

    This is the work of a stop without the samples before the trigger, i.e. what simulate_stop
    costs once it is O(stop length); its results differ from the real ones in the last bits
    (the path parameter counts from 0), so it serves timing only.
    """
    steps = 0
    begin = time.perf_counter()
    for trigger in triggers:
        window = q[trigger - 3 : trigger + 2000]
        steps += pathstop.simulate_stop(window, 3, limits).stop_steps
    elapsed = time.perf_counter() - begin
    return elapsed / triggers.size, elapsed / max(steps, 1)


def resampling_table(q: np.ndarray, limits: pathstop.Limits) -> list[str]:
    """Limit use of the program replayed at 33 % and 66 % with each interpolation."""
    program = pathstop.check_limits(q, limits)
    rows = [
        "| override | interpolation | samples | acc / limit | jerk / limit | "
        "acc / (r^2 program) | jerk / (r^3 program) | off the polyline [rad] |",
        "|---|---|---|---|---|---|---|---|",
        f"| 100 % | (program) | {q.shape[0]} | {program.max_acc_ratio:.4f} | "
        f"{program.max_jerk_ratio:.4f} | 1 | 1 | 0 |",
    ]
    for override in (0.33, 0.66):
        for interpolation in pathstop.resample.INTERPOLATIONS:
            replayed = pathstop.resample_program(q, override, interpolation)
            use = pathstop.check_limits(replayed, limits)
            deviation = pathstop.path_deviation(replayed[::7], q).max()
            rows.append(
                f"| {override * 100:.0f} % | {interpolation} | {replayed.shape[0]} | "
                f"{use.max_acc_ratio:.4f} | {use.max_jerk_ratio:.4f} | "
                f"{use.max_acc_ratio / (override**2 * program.max_acc_ratio):.3f} | "
                f"{use.max_jerk_ratio / (override**3 * program.max_jerk_ratio):.2f} | "
                f"{deviation:.1e} |"
            )
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--triggers", type=int, default=10_000)
    parser.add_argument("--quick", action="store_true", help="1,000 triggers")
    parser.add_argument("--workers", type=int, default=None)
    parser.add_argument("--out", type=Path, default=RESULTS)
    parser.add_argument(
        "--costs-only",
        action="store_true",
        help="only the one-process costs of an update and of a stop (prints, writes nothing)",
    )
    args = parser.parse_args()
    n_triggers = 1000 if args.quick else args.triggers
    workers = args.workers or os.cpu_count() or 1
    limits = kr16_limits()
    q = ptp_program(n_triggers + 1, limits)
    use = pathstop.check_limits(q, limits)
    has_follow = hasattr(pathstop.Stopper, "follow")
    print(
        f"program: {q.shape[0]} samples x {q.shape[1]} axes, {n_triggers} triggers, "
        f"{workers} workers, Stopper.follow: {has_follow}"
    )

    sample = np.arange(1, q.shape[0], max(1, n_triggers // 500)) + 2
    sample = sample[sample < q.shape[0]]
    per_update = following_cost(q, limits)
    per_stop, per_step = windowed_stop_cost(q, limits, sample)
    if args.costs_only:
        print(
            f"load {os.getloadavg()[0]:.2f}: following update {per_update * 1e6:.1f} us, "
            f"stop with 3 samples of history {per_stop * 1e3:.2f} ms, braking step "
            f"{per_step * 1e6:.1f} us ({sample.size} triggers); today a map costs about "
            f"{n_triggers * (q.shape[0] / 2 * per_update + per_stop) / workers:.0f} s, "
            f"with O(stop length) simulate_stop {n_triggers * per_stop / workers:.1f} s "
            f"on {workers} workers"
        )
        return

    load_before = os.getloadavg()[0]
    done: list[int] = []
    begin = time.perf_counter()
    stop_map = pathstop.stop_map(q, limits, workers=workers, progress=done.append)
    wall = time.perf_counter() - begin
    assert sum(done) == stop_map.n_triggers == n_triggers
    load_after = os.getloadavg()[0]

    total_steps = int(stop_map.stop_steps.sum())
    mean_history = float(np.mean(stop_map.triggers))
    projected = n_triggers * per_stop / workers
    counts = stop_map.status_counts()
    lines = [
        "# Stop map benchmark",
        "",
        f"Command: `.venv/bin/python -m benchmarks.bench_stop_map"
        f"{' --quick' if args.quick else ''}{f' --workers {args.workers}' if args.workers else ''}`"
        f" ({time.strftime('%Y-%m-%d %H:%M')}, {platform.python_implementation()} "
        f"{platform.python_version()}, numpy {np.__version__}, {os.cpu_count()} cores, "
        f"pathstop {pathstop.__version__}, `Stopper.follow` present: {has_follow}).",
        "",
        f"Program: {q.shape[0]} samples ({q.shape[0] * limits.cycle_time:.1f} s at "
        f"{1 / limits.cycle_time:.0f} Hz) of 6 axes, blended quintic PTP moves, KR 16-2 default "
        f"limits; it uses {use.max_acc_ratio:.2f} of the acceleration and "
        f"{use.max_jerk_ratio:.2f} of the jerk limit. Method `ali`, every sample a trigger.",
        "",
        "| quantity | value |",
        "|---|---|",
        f"| triggers | {n_triggers} |",
        f"| worker processes | {workers} |",
        f"| **wall time of the map** | **{wall:.1f} s** ({n_triggers / wall:.0f} stops/s) |",
        "| target | 10 s for 10,000 triggers |",
        f"| 1-minute load average before / after the map (other work on the machine) | "
        f"{load_before:.2f} / {load_after:.2f} |",
        f"| stop steps: mean / max | {stop_map.stop_steps.mean():.1f} / "
        f"{int(stop_map.stop_steps.max())} |",
        f"| braking steps in the map | {total_steps} |",
        f"| statuses | {', '.join(f'{n} {s}' for s, n in counts.items())} |",
        f"| cost of one following `update` (one sample before a trigger) | "
        f"{per_update * 1e6:.1f} us |",
        f"| mean samples before a trigger | {mean_history:.0f} |",
        f"| cost of one stop with 3 samples of history (sample of {sample.size} triggers, "
        f"one process) | {per_stop * 1e3:.2f} ms |",
        f"| cost per braking step (same sample) | {per_step * 1e6:.1f} us |",
        f"| projected wall time with O(stop length) `simulate_stop` | "
        f"{projected:.1f} s ({n_triggers} x {per_stop * 1e3:.2f} ms / {workers} workers) |",
        "",
    ]
    lines += [
        "Re-sampling for speed overrides (`pathstop.resample_program`) on the same program:",
        "limit use of the replayed program itself, its ratio to the ideal scaling (acceleration",
        "x r^2, jerk x r^3), and the largest distance of every 7th replayed sample from the",
        "polyline through the program's samples.",
        "",
        *resampling_table(q, limits),
        "",
    ]
    text = "\n".join(lines)
    print(text)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(text)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
