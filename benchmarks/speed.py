"""Speed override on the corpus: random event sequences, ali against rate-limited time scaling.

What it measures. Each case of ``pathstop.corpus.generate(N, seed)`` gets one random sequence
of 1-4 speed events ``(k, fraction)``: cycles drawn from the program's length (and up to 200
cycles past its end), fractions 0 (a stop), 1 (a resume) or uniform in ``[0.05, 1]``. The same
sequence runs through

* ``ali``: :func:`pathstop.simulate_speed` (:meth:`Stopper.set_speed`), and
* ``time-scaling``: :class:`pathstop.baselines.TimeScaling`, the program's time scaled by a
  factor that moves to each target at a fixed rate (set at the first event from the commands'
  speed and the acceleration limits), as speed-scaling trajectory controllers do.

Per run: over a limit (backward differences, relative tolerance 1e-6), the largest distance
from the desired polyline, off the path (a step ``OFF_PATH``; ali only), a rebound at a stop, a
speed that passed its target where it could have stayed short of it, one that passed it
because it could not (:func:`pathstop.simulate_speed.forced_past`: the target was set while the
speed moved towards it faster than the jerk limits let it stop changing), and every target
reached before the next event and held until the next (or the program's end). Per event with
a target above 0 that was reached: the cycles it took against a lower bound, the same change of
speed on a straight line (the path's direction at the event), every axis alone time-optimal
from the command's velocity and acceleration at the event
(:func:`pathstop.bounds.axis_stop_steps` for the change of velocity). Slow-downs and speed-ups
are reported apart.

Run: ``python -m benchmarks.speed [--sequences N] [--seed S] [--workers W] [--out PATH]``
(defaults: 10,000 sequences, seed 0, 2 workers, ``benchmarks/results/speed.md`` and ``.json``
beside it). About 52 minutes on two cores for the default.
"""

from __future__ import annotations

import argparse
import json
import math
import time
from collections.abc import Sequence
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

import numpy as np

import pathstop
from pathstop import corpus
from pathstop.baselines import TimeScaling
from pathstop.bounds import axis_stop_steps
from pathstop.checks import check_limits, has_rebound, path_deviation
from pathstop.simulate_speed import cycles_to_target

RESULTS = Path(__file__).resolve().parent / "results"
ALI_COUNTS = (
    "over_limit",
    "off_path",
    "rebound",
    "overshoot",
    "forced",
    "unheld",
    "ended",
    "unasked_stops",
)


def random_events(rng: np.random.Generator, n_samples: int) -> list[tuple[int, float]]:
    """1-4 events over the program and up to 200 cycles past its end."""
    count = int(rng.integers(1, 5))
    cycles = np.sort(rng.choice(np.arange(1, n_samples + 200), size=count, replace=False))
    fractions = [float(rng.choice([0.0, 1.0, rng.uniform(0.05, 1.0)])) for _ in range(count)]
    return list(zip(cycles.tolist(), fractions))


def lower_bound(q: np.ndarray, s: float, q_desired: np.ndarray, k: int, fraction: float,
                limits: pathstop.Limits) -> int:  # fmt: skip
    """Fewest cycles for the change of speed at ``k`` on a straight line, every axis alone."""
    m = min(max(int(math.floor(s)), 0), q_desired.shape[0] - 2)
    direction = q_desired[m + 1] - q_desired[m]
    v0 = q[k - 1] - q[k - 2]
    a0 = v0 - (q[k - 2] - q[k - 3])
    worst = 0
    for i in range(q.shape[1]):
        abar, jbar = float(limits.abar[i]), float(limits.jbar[i])  # per step
        change = float(v0[i] - direction[i] * fraction)
        acc = min(max(float(a0[i]), -(abar + jbar)), abar + jbar)
        worst = max(worst, axis_stop_steps(change, acc, abar, jbar))
    return worst


def _time_scaling(
    q_d: np.ndarray, limits: pathstop.Limits, events: Sequence[tuple[int, float]], horizon: int
) -> dict[str, Any]:
    n = q_d.shape[0]
    baseline = TimeScaling(limits)
    todo = list(events)
    rows, speeds = [], []
    for k in range(horizon):
        while todo and todo[0][0] == k:
            baseline.set_speed(todo.pop(0)[1])
        rows.append(baseline.update(q_d[min(k, n - 1)]))
        speeds.append(baseline.speed)
        if not todo and k >= n and baseline.state is pathstop.StopperState.STOPPED:
            break
    return {"q": np.array(rows), "speed": np.array(speeds)}


Job = tuple[str, np.ndarray, pathstop.Limits, list[tuple[int, float]]]


def _unasked_stops(result: pathstop.SpeedResult) -> int:
    """Changes of speed that could not go on within the limits, so that a stop took over."""
    count = 0
    targets = dict(result.events)
    target = 1.0
    before = None
    for i, step in enumerate(result.steps):
        target = targets.get(result.first + i, target)
        if (
            before is pathstop.StepStatus.OVERRIDE
            and step.status is pathstop.StepStatus.BRAKING
            and target > 0.0
        ):
            count += 1
        before = step.status
    return count


def run_case(job: Job) -> dict[str, Any]:
    """Both methods on one case (name, desired, limits) and one event sequence."""
    name, q_d, limits, events = job
    n = q_d.shape[0]
    result = pathstop.simulate_speed(q_d, events, limits)
    report = result.check()
    horizon = result.q.shape[0]
    ts = _time_scaling(q_d, limits, events, horizon + 2000)
    out: dict[str, Any] = {"case": name, "events": events}
    # ali
    out["ali"] = {
        "over_limit": not report.limits.ok,
        "worst_ratio": float(report.limits.worst_ratio),
        "deviation": report.max_path_deviation,
        "off_path": any(step.flags & pathstop.StepFlags.OFF_PATH for step in result.steps),
        "rebound": report.rebound,
        "overshoot": report.overshoot,
        "forced": len(report.forced),
        "unheld": len(report.unheld),
        "hold_deviation": report.hold_deviation,
        "unreached": len(report.unreached),
        "ended": result.end_index is not None or events[-1][1] == 0.0,
        "unasked_stops": _unasked_stops(result),
    }
    ts_limits = check_limits(ts["q"], limits)
    ts_rebound = False
    for i, (k, fraction) in enumerate(events):
        end = events[i + 1][0] if i + 1 < len(events) else ts["q"].shape[0]
        if fraction == 0.0 and k < ts["q"].shape[0]:
            ts_rebound = ts_rebound or has_rebound(ts["q"][:end], start=k)
    out["time-scaling"] = {
        "over_limit": not ts_limits.ok,
        "worst_ratio": float(ts_limits.worst_ratio),
        "deviation": float(path_deviation(ts["q"][events[0][0] :], q_d).max()),
        "rebound": ts_rebound,
    }
    changes = []
    for i, (k, fraction) in enumerate(events):
        if fraction == 0.0 or k >= min(result.q.shape[0], n) or k < 3:
            continue
        end = events[i + 1][0] if i + 1 < len(events) else result.q.shape[0]
        before = float(result.speed[k - 1])
        if before == fraction:
            continue
        bound = lower_bound(np.asarray(result.q), float(result.s[k - 1]), q_d, k, fraction, limits)
        ali_steps = cycles_to_target(result.speed, result.q, k, end, fraction)
        ts_before = float(ts["speed"][k - 1]) if k - 1 < ts["speed"].shape[0] else math.nan
        ts_end = events[i + 1][0] if i + 1 < len(events) else ts["q"].shape[0]
        ts_steps = cycles_to_target(ts["speed"], ts["q"], k, ts_end, fraction)
        changes.append({
            "kind": "down" if fraction < before else "up",
            "interval": end - k,
            "bound": bound,
            "ali": ali_steps,
            "time-scaling": ts_steps if ts_before == before else None,
        })  # fmt: skip
    out["changes"] = changes
    return out


def _percentiles(values: list[float]) -> tuple[float, float]:
    if not values:
        return math.nan, math.nan
    return float(np.median(values)), float(np.percentile(values, 95))


def summarize(rows: list[dict[str, Any]]) -> dict[str, Any]:
    """Counts per method and the time to reach a speed against the lower bound."""
    summary: dict[str, Any] = {"sequences": len(rows)}
    for method, keys in (
        ("ali", ALI_COUNTS),
        ("time-scaling", ("over_limit", "rebound")),
    ):
        part: dict[str, Any] = {key: sum(bool(r[method][key]) for r in rows) for key in keys}
        part["worst_ratio"] = max(r[method]["worst_ratio"] for r in rows)
        part["deviation_max"] = max(r[method]["deviation"] for r in rows)
        part["deviation_p99"] = float(np.percentile([r[method]["deviation"] for r in rows], 99))
        summary[method] = part
    summary["ali"]["unreached_events"] = sum(r["ali"]["unreached"] for r in rows)
    summary["ali"]["hold_deviation"] = max(r["ali"]["hold_deviation"] for r in rows)
    for kind in ("down", "up"):
        changes = [c for r in rows for c in r["changes"] if c["kind"] == kind]
        room = [c for c in changes if c["interval"] > 2 * max(c["bound"], 1)]
        part = {"events": len(changes), "with_time": len(room)}
        for method in ("ali", "time-scaling"):
            ratios = [(c[method] + 1) / max(c["bound"], 1) for c in room if c[method] is not None]
            median, p95 = _percentiles(ratios)
            part[method] = {
                "reached": len(ratios),
                "of": sum(1 for c in room if method == "ali" or c[method] is not None),
                "ratio_median": median,
                "ratio_p95": p95,
            }
        summary[kind] = part
    return summary


def report_text(summary: dict[str, Any], command: str, seconds: float) -> str:
    """The Markdown the results file holds."""
    ali, ts = summary["ali"], summary["time-scaling"]
    lines = [
        "# Speed override on the corpus",
        "",
        f"`{command}` ({summary['sequences']:,} sequences, {seconds:.0f} s).",
        "",
        "| | ali (`set_speed`) | time scaling (rate-limited factor) |",
        "|---|---|---|",
        f"| runs over a limit | {ali['over_limit']} | {ts['over_limit']} |",
        f"| worst limit ratio | {ali['worst_ratio']:.4f} | {ts['worst_ratio']:.2f} |",
        f"| runs off the path (a step `OFF_PATH`) | {ali['off_path']} | - |",
        f"| largest distance from the polyline [rad] | {ali['deviation_max']:.2e} "
        f"| {ts['deviation_max']:.2e} |",
        f"| runs with a rebound at a stop | {ali['rebound']} | {ts['rebound']} |",
        f"| runs whose speed passed a target it could have stayed short of | "
        f"{ali['overshoot']} | - |",
        f"| runs whose speed passed a target it could not stay short of (set while the "
        f"speed moved towards it too fast, `forced_past`) | {ali['forced']} | - |",
        f"| events not reached before the next | {ali['unreached_events']} | - |",
        f"| runs whose speed left a target it had reached (largest departure "
        f"{ali['hold_deviation']:.1e}) | {ali['unheld']} | - |",
        f"| runs where a change could not go on and a stop took over | "
        f"{ali['unasked_stops']} | - |",
        f"| runs that reached the program's end (or ended stopped) | {ali['ended']} | - |",
        "",
        "Time to reach a new speed, cycles / lower bound (the same change on a straight line, "
        "every axis alone), events with more than twice the bound before the next event:",
        "",
        "| change | events | ali reached | ali median | ali p95 | time scaling median | "
        "time scaling p95 |",
        "|---|---|---|---|---|---|---|",
    ]
    for kind, label in (("down", "slow-down"), ("up", "speed-up")):
        part = summary[kind]
        a, t = part["ali"], part["time-scaling"]
        lines.append(
            f"| {label} | {part['with_time']} | {a['reached']} of {a['of']} | "
            f"{a['ratio_median']:.3f} | {a['ratio_p95']:.3f} | {t['ratio_median']:.3f} | "
            f"{t['ratio_p95']:.3f} |"
        )
    return "\n".join(lines) + "\n"


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sequences", type=int, default=10_000)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--out", type=Path, default=RESULTS / "speed.md")
    args = parser.parse_args(argv)
    rng = np.random.default_rng(args.seed)
    cases = corpus.generate(args.sequences, seed=args.seed)
    jobs: list[Job] = [
        (case.name, case.q_desired, case.limits, random_events(rng, case.q_desired.shape[0]))
        for case in cases
    ]
    start = time.perf_counter()
    with ProcessPoolExecutor(args.workers) as pool:
        rows = list(pool.map(run_case, jobs, chunksize=16))
    seconds = time.perf_counter() - start
    summary = summarize(rows)
    command = f"python -m benchmarks.speed --sequences {args.sequences} --seed {args.seed}"
    text = report_text(summary, command, seconds)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(text)
    failing = ("over_limit", "off_path", "rebound", "overshoot", "unheld", "unasked_stops")
    failures = [r for r in rows if any(r["ali"][key] for key in failing)]
    args.out.with_suffix(".json").write_text(
        json.dumps({"summary": summary, "failures": failures}, indent=1, default=str)
    )
    print(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
