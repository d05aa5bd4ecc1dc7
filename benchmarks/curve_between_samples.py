"""How much of the limits the C2 curve takes between the samples, at a constant speed.

What it measures. A command that runs on the curve of :mod:`pathstop.curve` at a constant speed
``sigma`` [samples/cycle] samples the curve at ``s = s0 + k sigma``. At ``sigma = 1`` and a
whole-sample phase that is the program's own samples; at any other phase or speed it is the
curve between them, whose acceleration and jerk (backward differences of the commands) can
exceed what the samples use where their jerk switches. For each program of the tune half of
the physical space (:mod:`benchmarks.space.cases`, even seeds), the curve is sampled at
constant speeds and ten phases, and the largest share of a limit it takes is compared with the
program's own (its samples). A uniform cubic B-spline with the samples as control points is
measured beside it: its third derivative is the samples' third difference and its first two lie
within their differences' range, so at ``sigma = 1`` it takes no more of a limit than the
samples; it does not pass through them (it lies up to a sixth of a second difference away).

Run: ``python -m benchmarks.curve_between_samples [--programs N] [--out PATH]`` (defaults: 100
programs, ``benchmarks/results/curve-between-samples.md``). A few minutes.
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from benchmarks.evaluate import desired_path
from benchmarks.report import table, write_report
from benchmarks.space.cases import draw_program
from pathstop.curve import segment

RESULTS = Path(__file__).resolve().parent / "results"
SPEEDS = (1.0, 0.95, 0.9, 0.8)
PHASES = 10


def _quintic(q: np.ndarray) -> np.ndarray:
    """Coefficients ``(segments, 6, axes)`` of the curve of :mod:`pathstop.curve`."""
    path = desired_path(q)
    return np.array([segment(path, m) for m in range(3, q.shape[0] - 1)])


def _on_quintic(coefficients: np.ndarray, s: np.ndarray) -> np.ndarray:
    m = np.floor(s).astype(int)
    t = (s - m)[:, None]
    c = coefficients[m - 3]
    return c[:, 0] + t * (c[:, 1] + t * (c[:, 2] + t * (c[:, 3] + t * (c[:, 4] + t * c[:, 5]))))


def _on_bspline(q: np.ndarray, s: np.ndarray) -> np.ndarray:
    m = np.floor(s).astype(int)
    t = (s - m)[:, None]
    b0, b3 = (1.0 - t) ** 3 / 6.0, t**3 / 6.0
    b1 = (3.0 * t**3 - 6.0 * t**2 + 4.0) / 6.0
    b2 = (-3.0 * t**3 + 3.0 * t**2 + 3.0 * t + 1.0) / 6.0
    return b0 * q[m - 1] + b1 * q[m] + b2 * q[m + 1] + b3 * q[m + 2]


def _share(commands: np.ndarray, abar: np.ndarray, jbar: np.ndarray) -> float:
    acc = np.abs(np.diff(commands, 2, axis=0)) / abar
    jerk = np.abs(np.diff(commands, 3, axis=0)) / jbar
    return float(max(acc.max(), jerk.max()))


def measure(seed: int) -> dict[str, float]:
    """The samples' share of the limits and each curve's at every speed, over the phases."""
    program = draw_program(seed)
    q, limits = program.q_desired, program.limits
    abar, jbar = np.asarray(limits.abar), np.asarray(limits.jbar)
    row = {"samples": _share(q, abar, jbar)}
    coefficients = _quintic(q)
    first, last = 4.0, float(q.shape[0] - 3)
    for sigma in SPEEDS:
        worst_quintic = worst_bspline = 0.0
        for phase in np.arange(PHASES) / PHASES:
            s = first + phase + np.arange(int((last - first - 1.0) / sigma)) * sigma
            worst_quintic = max(worst_quintic, _share(_on_quintic(coefficients, s), abar, jbar))
            worst_bspline = max(worst_bspline, _share(_on_bspline(q, s), abar, jbar))
        row[f"quintic {sigma}"] = worst_quintic
        row[f"bspline {sigma}"] = worst_bspline
    return row


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--programs", type=int, default=100)
    parser.add_argument("--out", type=Path, default=RESULTS / "curve-between-samples.md")
    args = parser.parse_args(argv)
    start = time.perf_counter()
    rows = [measure(seed) for seed in range(0, 2 * args.programs, 2)]  # the tune half
    seconds = time.perf_counter() - start
    lines = [
        "# The C2 curve between the samples",
        "",
        f"`python -m benchmarks.curve_between_samples --programs {args.programs}` ({seconds:.0f}"
        f" s): {len(rows)} programs of the tune half of the physical space, each sampled at a"
        f" constant speed and {PHASES} phases. Share of a limit: the largest acceleration or jerk"
        " (backward differences) over the limit, any axis.",
        "",
    ]
    own = np.array([row["samples"] for row in rows])
    cells = []
    for sigma in SPEEDS:
        for curve, label in (("quintic", "C2 quintic (`pathstop.curve`)"),
                             ("bspline", "cubic B-spline (not through the samples)")):  # fmt: skip
            share = np.array([row[f"{curve} {sigma}"] for row in rows])
            against = share / (own * sigma**2)  # the samples at this speed: acceleration x sigma^2
            over = int(np.sum(share > 1.0 + 1e-6))
            median, largest = float(np.median(against)), float(against.max())
            cells.append((sigma, label, over, f"{float(share.max()):.3f}", f"{median:.4f}",
                          f"{largest:.4f}"))  # fmt: skip
    lines += table(
        ("speed [samples/cycle]", "curve", "programs over a limit", "largest share of a limit",
         "median / the samples'", "largest / the samples'"),
        cells,
    )  # fmt: skip
    lines += [
        "",
        f"The samples themselves use at most {float(own.max()):.3f} of a limit (median "
        f"{float(np.median(own)):.3f}). The last two columns divide each curve's share by the "
        "samples' own at that speed (their acceleration share times the speed squared, which "
        "bounds their jerk share times its cube).",
    ]
    write_report(lines, args.out)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
