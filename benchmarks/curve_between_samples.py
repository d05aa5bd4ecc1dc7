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
import math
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
GAIN_PHASES = 64
CURVES = (
    ("quintic", "C2 quintic (`pathstop.curve`)"),
    ("centred", "C2 quintic, centred estimates (one sample later)"),
    ("bspline", "cubic B-spline (not through the samples)"),
)


def _quintic(q: np.ndarray) -> np.ndarray:
    """Coefficients ``(segments, 6, axes)`` of the curve of :mod:`pathstop.curve`."""
    path = desired_path(q)
    return np.array([segment(path, m) for m in range(3, q.shape[0] - 1)])


def _quintic_centred(q: np.ndarray) -> np.ndarray:
    """The same quintic Hermite segments with centred estimates at each sample,
    ``T(m) = (q(m+1) - q(m-1)) / 2`` and ``C(m) = q(m+1) - 2 q(m) + q(m-1)``: segment ``m`` is
    known once sample ``m + 2`` is, one sample later than :mod:`pathstop.curve`'s. Laid out as
    :func:`_quintic` (segment ``m`` at ``m - 3``), the last one ending at sample ``len - 2``."""
    tangent = np.zeros_like(q)
    bend = np.zeros_like(q)
    tangent[1:-1] = 0.5 * (q[2:] - q[:-2])
    bend[1:-1] = q[2:] - 2.0 * q[1:-1] + q[:-2]
    rows = []
    for m in range(3, q.shape[0] - 2):
        d, v0, v1, a0, a1 = q[m + 1] - q[m], tangent[m], tangent[m + 1], bend[m], bend[m + 1]
        rows.append([q[m], v0, 0.5 * a0,
                     10.0 * d - 6.0 * v0 - 4.0 * v1 - 1.5 * a0 + 0.5 * a1,
                     -15.0 * d + 8.0 * v0 + 7.0 * v1 + 1.5 * a0 - a1,
                     6.0 * d - 3.0 * v0 - 3.0 * v1 - 0.5 * a0 + 0.5 * a1])  # fmt: skip
    return np.array(rows)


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


def _step_weights(
    order: int, sigma: float, curve: str, phases: int, behind: float | None = None
) -> np.ndarray:
    """``(samples, phases)``: a step's ``order``-th difference per unit difference of a sample.

    The ``order``-th backward difference of the commands (2: acceleration, 3: jerk) at a
    constant ``sigma``, divided by ``sigma**order``, is linear in the samples' ``order``-th
    differences (each curve keeps polynomials of lower degree). Row ``j``: the samples whose only
    nonzero difference is 1 at sample ``j``; column: the phase of the step within a sample
    (``phases`` of them, or the one ``behind`` [samples] before a sample).
    """
    samples, at = 24, 14.0
    signs = [(-1) ** m * math.comb(order, m) for m in range(order + 1)]
    s = at + np.arange(phases) / phases if behind is None else np.array([at - behind])
    weights = np.zeros((samples, s.size))
    quintic = {"quintic": _quintic, "centred": _quintic_centred}.get(curve)  # else the B-spline
    for j in range(order, samples):
        q = np.zeros(samples)
        for i in range(order, samples):
            q[i] = float(i == j) - sum(c * q[i - m] for m, c in enumerate(signs) if m > 0)
        column = q[:, None]
        coefficients = None if quintic is None else quintic(column)
        for m, c in enumerate(signs):
            x = s - m * sigma
            point = _on_bspline(column, x) if coefficients is None else _on_quintic(coefficients, x)
            weights[j] += c * point[:, 0]
    return weights / sigma**order


def worst_gain(order: int, sigma: float, curve: str, phases: int = GAIN_PHASES) -> float:
    """The most a step on ``curve`` at speed ``sigma`` multiplies the samples' differences by.

    The sum of the magnitudes of the weights of :func:`_step_weights`: the largest ratio of a
    step's difference to the largest of the samples' over every desired, reached where the
    samples' differences alternate in sign with the weights (for jerk: a desired whose jerk
    switches every sample). Largest over ``phases`` phases of a sample.
    """
    return float(np.abs(_step_weights(order, sigma, curve, phases)).sum(axis=0).max())


def switch_gain(
    sigma: float, curve: str, phases: int = GAIN_PHASES, behind: float | None = None
) -> float:
    """The most a step's jerk exceeds the samples' where their jerk switches once, from 0 to 1.

    The jerk a desired takes at the start or the end of each phase of a jerk-limited profile:
    the samples' third differences are 0, then 1 from some sample on. Largest over that sample
    and ``phases`` phases, or at the one phase ``behind`` [samples] before a sample.
    """
    weights = _step_weights(3, sigma, curve, phases, behind)
    suffix = np.cumsum(weights[::-1], axis=0)  # the step's jerk with the switch at each sample
    return float(np.abs(suffix).max())


def measure(seed: int) -> dict[str, float]:
    """The samples' share of the limits and each curve's at every speed, over the phases."""
    program = draw_program(seed)
    q, limits = program.q_desired, program.limits
    abar, jbar = np.asarray(limits.abar), np.asarray(limits.jbar)
    row = {"samples": _share(q, abar, jbar)}
    backward, centred = _quintic(q), _quintic_centred(q)
    curves = {
        "quintic": lambda s: _on_quintic(backward, s),
        "centred": lambda s: _on_quintic(centred, s),
        "bspline": lambda s: _on_bspline(q, s),
    }
    first, last = 4.0, float(q.shape[0] - 3)
    for sigma in SPEEDS:
        worst = dict.fromkeys(curves, 0.0)
        for phase in np.arange(PHASES) / PHASES:
            s = first + phase + np.arange(int((last - first - 1.0) / sigma)) * sigma
            for name, on in curves.items():
                worst[name] = max(worst[name], _share(on(s), abar, jbar))
        for name, share in worst.items():
            row[f"{name} {sigma}"] = share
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
        for curve, label in CURVES:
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
        "",
        "## The worst case over every desired",
        "",
        "The most a step at a constant speed multiplies the largest of the samples' second "
        "differences (acceleration) or third differences (jerk) by, over every desired and "
        f"{GAIN_PHASES} phases (`worst_gain`: the sum of the magnitudes of the step's weights on "
        "the samples' differences). It is reached where those differences alternate in sign, "
        "for the jerk a desired whose jerk switches every sample, as one with a jerk limit of "
        "about a cycle's acceleration may. The B-spline's step is an average of its "
        "derivative, which lies within the samples' differences: 1 at every speed. The last "
        "column: the jerk of a step where the samples' jerk switches once, from 0 to the "
        "samples' jerk (`switch_gain`), as at the start and the end of each phase of a "
        "jerk-limited profile. The centred estimates need the sample after a segment's end, so "
        "that segment is known one sample later.",
        "",
    ]
    gains = []
    for sigma in (*SPEEDS, 0.5, 0.2):
        for curve, label in CURVES:
            row = (
                worst_gain(2, sigma, curve),
                worst_gain(3, sigma, curve),
                switch_gain(sigma, curve),
            )
            gains.append((sigma, label, *(f"{gain:.3f}" for gain in row)))
    lines += table(
        ("speed [samples/cycle]", "curve", "acceleration", "jerk", "jerk, one switch"), gains
    )
    write_report(lines, args.out)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
