"""``pathstop demo``: a built-in example stop with every method, printed as a table."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from pathstop._validation import FloatArray
from pathstop.limits import Limits
from pathstop.simulate import simulate_stop

__all__ = ["add_parser", "blended_corner", "run_demo"]

DEMO_METHODS = ("dpi", "ali-paper", "ali")


def blended_corner(
    speed: float = 1.0, blend_time: float = 0.5, cycle_time: float = 0.004, duration: float = 1.6
) -> FloatArray:
    """Two Cartesian axes (x, z) [m]: down at ``speed``, then sideways, blended.

    The velocity turns from ``(0, -speed)`` to ``(speed, 0)`` with a smoothstep weight over
    ``blend_time``, keeping ``|v_z| + v_x = speed`` (the test of FINDINGS.md). Shape ``(N, 2)``.
    """
    n = int(round(duration / cycle_time)) + 1
    t = np.arange(n) * cycle_time
    t0 = 0.5 * (duration - blend_time)
    u = np.clip((t - t0) / blend_time, 0.0, 1.0)
    w = u * u * (3.0 - 2.0 * u)
    vx = speed * w
    vz = -speed * (1.0 - w)
    x = np.concatenate([[0.0], np.cumsum(0.5 * (vx[1:] + vx[:-1]) * cycle_time)])
    z = np.concatenate([[0.0], np.cumsum(0.5 * (vz[1:] + vz[:-1]) * cycle_time)])
    return np.stack([x, z], axis=1)


def run_demo(out: Path | None = None) -> dict[str, dict[str, float | int | str | bool]]:
    """Stop the blended corner inside the blend with each method; return a summary per method."""
    limits = Limits([5.0, 5.0], [50.0, 50.0], cycle_time=0.004)
    q_desired = blended_corner()
    trigger = q_desired.shape[0] // 2
    summary: dict[str, dict[str, float | int | str | bool]] = {}
    for method in DEMO_METHODS:
        result = simulate_stop(q_desired, trigger, limits, method=method)
        report = result.check()
        summary[method] = {
            "status": result.status.value,
            "stop_steps": result.stop_steps,
            "max_acc_ratio": report.limits.max_acc_ratio,
            "max_jerk_ratio": report.limits.max_jerk_ratio,
            "max_path_deviation_mm": 1e3 * report.max_path_deviation,
            "rebound": report.rebound,
            "trigger": trigger,
        }
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
        (out / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    return summary


def _run(args: argparse.Namespace) -> int:
    summary = run_demo(Path(args.out) if args.out else None)
    print("Blended corner (x, z in m), 1 m/s, limits 5 m/s^2 and 50 m/s^3, 250 Hz")
    print(
        f"{'method':<10} {'status':<11} {'steps':>5} {'acc/abar':>9} {'jerk/jbar':>10} "
        f"{'dev [mm]':>9} {'rebound':>7}"
    )
    for method, row in summary.items():
        print(
            f"{method:<10} {row['status']!s:<11} {row['stop_steps']:>5} "
            f"{row['max_acc_ratio']:>9.3f} {row['max_jerk_ratio']:>10.3f} "
            f"{row['max_path_deviation_mm']:>9.4f} {row['rebound']!s:>7}"
        )
    return 0


def add_parser(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Register ``pathstop demo``."""
    parser = subparsers.add_parser("demo", help="run a built-in example stop with every method")
    parser.add_argument("--out", default=None, help="folder for summary.json (optional)")
    parser.set_defaults(func=_run)
