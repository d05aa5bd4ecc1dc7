"""The shortest stop ON the path, with hindsight, against ali and the per-axis lower bound.

What it measures: how much shorter than ``ali`` a stop could be that stays on the library's
causal C2 curve (``pathstop.curve.segment``) within the joint limits, when every desired sample
is known in advance. ``pathstop.lower_bound_steps`` (every axis stopping on its own) bounds any
stop from below; the stops found here bound the on-path optimum from above.

Method. For a case with trigger ``t`` and a stop length ``K`` (``stop_index - trigger``, as
``StopResult.stop_steps`` and ``lower_bound_steps`` count it) the unknowns are the path
parameters ``s_t .. s_{t+K-2}``: ``s_m = m`` before the trigger, ``s`` non-decreasing, standstill
at ``N = t + K`` (``s_{N-2} = s_{N-1} = s_N``), and ``q = curve(s)`` must keep
``|a| <= abar``, ``|j| <= jbar`` (backward differences) on every axis from ``t`` on. Per ``K``
the worst limit ratio is minimised by sequential linear programming: scipy's HiGHS on the curve
linearised in ``s``, a trust region on ``s``, exact re-evaluation, a step accepted where the
ratio drops. ``K`` is feasible where the ratio reaches 1. ``K`` is searched between the per-axis
bound and ali's stop length: the bound first, then bisection warm-started from the shortest
feasible ``s`` found so far, then single steps down until one fails. The method is local, so
"best" is the shortest stop found: an upper bound on the on-path optimum.

By default ``ali`` runs on every curved case (family other than ``line``) of
``pathstop.corpus.generate(N, seed)``. The cases with ali/lb above ``--threshold`` are solved;
for the others best = ali (also an upper bound). Where a solution runs ahead of the desired
timing (``s(m) > m`` somewhere, which no online method can do) the case is solved again with
``s(m) <= m``; both results are reported ("hindsight" and "causal").

Every reported stop (ali's stop on every curved case and every solution) is checked
independently of the solver: ``q`` is rebuilt point by point in pure Python from
``pathstop.curve.segment``, the limits are checked by ``pathstop.check_limits`` (its default
tolerance) and strictly (no tolerance), the standstill by ``pathstop.standstill_index`` (exactly
at the reported step), and ``s`` must not decrease. If any stop fails, :class:`CheckFailure` is
raised.

Run: ``python -m benchmarks.onpath_optimum [--cases N] [--seed S] [--threshold R] [--out PATH]
[--json PATH]`` (defaults: 5000 cases, seed 0, threshold 1.25, out
``benchmarks/results/onpath_optimum.md``; about 10 min in one process), or
``--only NAME`` to solve one case whatever its ratio and print it as JSON. Needs scipy (the
``dev`` extra).
"""

from __future__ import annotations

import argparse
import json
import math
import shlex
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

import pathstop
from pathstop import corpus
from pathstop.corpus import Case
from pathstop.curve import segment
from pathstop.errors import MissingExtraError
from pathstop.path import DesiredPath

__all__ = [
    "Check",
    "CheckFailure",
    "Curve",
    "Solution",
    "StopProblem",
    "held_path",
    "independent_check",
    "markdown",
    "measure_case",
    "rebuild",
    "run",
    "shortest_stop",
    "summarize",
]

OUT = Path(__file__).parent / "results" / "onpath_optimum.md"
HOLD = 12  # held samples after the last: simulate_stop holds the last desired sample
TARGET = 1.0 - 1e-9  # SLP stops once the worst limit ratio is this low

SETS: dict[str, Callable[[str, str], bool]] = {  # (family, name) -> member
    "curved (corner, spline, reversal)": lambda family, name: True,
    "corner": lambda family, name: family == "corner",
    "spline": lambda family, name: family == "spline",
    "spline inside": lambda family, name: family == "spline" and "/inside@" in name,
    "reversal": lambda family, name: family == "reversal",
}


class CheckFailure(RuntimeError):
    """A reported stop failed the independent check."""


def _scipy() -> tuple[Any, Callable[..., Any]]:
    try:
        import scipy.sparse as sparse
        from scipy.optimize import linprog
    except ImportError as error:
        raise MissingExtraError("scipy", "dev", "The on-path optimum benchmark") from error
    return sparse, linprog


def held_path(q_desired: np.ndarray) -> DesiredPath:
    """The desired samples followed by ``HOLD`` copies of the last, as a ``DesiredPath``."""
    rows = np.vstack([q_desired, np.repeat(q_desired[-1:], HOLD, axis=0)])
    path = DesiredPath(rows.shape[1])
    path.samples = [list(map(float, row)) for row in rows]
    return path


class Curve:
    """The library's C2 curve through the held desired samples, evaluated vectorised."""

    def __init__(self, q_desired: np.ndarray) -> None:
        path = held_path(q_desired)
        self.n_segments = len(path) - 1
        # (segments, 6, axes): q(m + u) = sum_n coef[m, n] u^n
        self.coef = np.array([segment(path, m) for m in range(self.n_segments)])
        self.s_max = float(self.n_segments)  # s >= s_max: the last (held) sample

    def eval(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Positions ``q(s)`` and derivatives ``dq/ds``, shape ``(len(s), n_axes)`` each."""
        s = np.asarray(s, dtype=np.float64)
        m = np.clip(np.floor(s).astype(int), 0, self.n_segments - 1)
        u = np.clip(s - m, 0.0, 1.0)[:, None]
        c = self.coef[m]
        q = c[:, 0] + u * (c[:, 1] + u * (c[:, 2] + u * (c[:, 3] + u * (c[:, 4] + u * c[:, 5]))))
        dq = c[:, 1] + u * (2 * c[:, 2] + u * (3 * c[:, 3] + u * (4 * c[:, 4] + u * 5 * c[:, 5])))
        dq[s >= self.s_max] = 0.0
        return q, dq


def _point(path: DesiredPath, s: float) -> list[float]:
    """``curve(s)`` in pure Python, as ali evaluates it (independent of :class:`Curve`)."""
    m = math.floor(s)
    if m >= path.newest:
        return list(path.samples[path.newest])
    c0, c1, c2, c3, c4, c5 = segment(path, m)
    u = s - m
    return [
        a + u * (b + u * (c + u * (d + u * (e + u * f))))
        for a, b, c, d, e, f in zip(c0, c1, c2, c3, c4, c5)
    ]


@dataclass(frozen=True)
class Check:
    """Outcome of :func:`independent_check` for one stop."""

    ok: bool  # pathstop.check_limits, default tolerance
    strict: bool  # every |a| <= abar and |j| <= jbar exactly
    worst_ratio: float
    standstill_steps: int | None  # standstill_index - trigger
    monotone: bool
    ahead: bool  # s(m) > m somewhere: ahead of the desired timing
    rebound: bool  # pathstop.has_rebound (reported, not required)

    def passes(self, steps: int) -> bool:
        """Within the limits, ``s`` non-decreasing, at rest exactly ``steps`` after the trigger."""
        return self.ok and self.strict and self.monotone and self.standstill_steps == steps


def rebuild(case: Case, s: np.ndarray) -> np.ndarray:
    """``q`` of the stop ``s`` (one value per row from 0 to standstill), held 3 more rows.

    Before the trigger the rows are the desired samples (``s[m] = m`` there, not read).
    """
    path = held_path(case.q_desired)
    rows = [list(map(float, row)) for row in case.q_desired[: case.trigger]]
    rows += [_point(path, float(v)) for v in s[case.trigger :]]
    return np.array(rows + [rows[-1]] * 3)


def independent_check(case: Case, s: np.ndarray) -> Check:
    """Check the stop ``q = curve(s)``; ``s`` holds one value per row from 0 to standstill."""
    trigger, n = case.trigger, len(s) - 1
    q = rebuild(case, s)
    report = pathstop.check_limits(q, case.limits, start=trigger)
    _, a, j = pathstop.backward_differences(q)
    strict = bool(
        np.all(np.abs(a[trigger:]) <= case.limits.abar)
        and np.all(np.abs(j[trigger:]) <= case.limits.jbar)
    )
    standstill = pathstop.standstill_index(q, trigger)
    s = np.asarray(s, dtype=np.float64)
    return Check(
        ok=bool(report.ok),
        strict=strict,
        worst_ratio=float(report.worst_ratio),
        standstill_steps=None if standstill is None else standstill - trigger,
        monotone=bool(np.all(np.diff(s) >= 0.0)),
        ahead=bool(np.any(s[trigger:] > np.arange(trigger, n + 1))),
        rebound=pathstop.has_rebound(q, start=trigger),
    )


def _require(case: Case, s: np.ndarray, steps: int, what: str) -> Check:
    check = independent_check(case, s)
    if not check.passes(steps):
        raise CheckFailure(f"{case.name}: {what} of {steps} steps fails the check: {check}")
    return check


class StopProblem:
    """Trigger ``t`` and stop length ``K`` fixed; the unknowns are ``x = s_t .. s_{t+K-2}``.

    Rows of the full arrays are the steps ``t-3 .. t+K+1``: three desired samples before the
    trigger, ``x``, and ``s_{t+K-2}`` held three steps (standstill at ``t+K``).
    """

    def __init__(
        self,
        curve: Curve,
        trigger: int,
        steps: int,
        abar: np.ndarray,
        jbar: np.ndarray,
        causal: bool = False,
    ) -> None:
        if steps < 2:
            raise ValueError(f"stop length must be at least 2 steps, got {steps}")
        self._sparse, self._linprog = _scipy()
        sp = self._sparse
        self.curve, self.trigger, self.steps = curve, trigger, steps
        self.abar, self.jbar = np.asarray(abar), np.asarray(jbar)
        self.prefix = np.arange(trigger - 3, trigger, dtype=np.float64)
        n_rows = steps + 5
        self.n_vars = steps - 1
        # full row i -> variable (the held tail maps to the last one)
        rows = np.arange(3, n_rows)
        cols = np.minimum(rows - 3, self.n_vars - 1)
        self.P = sp.csr_matrix((np.ones(rows.size), (rows, cols)), shape=(n_rows, self.n_vars))
        self.D2 = self._differences(rows, (1.0, -2.0, 1.0), n_rows)  # a(i), i >= 3
        self.D3 = self._differences(rows, (1.0, -3.0, 3.0, -1.0), n_rows)  # j(i)
        self.lo = np.full(self.n_vars, float(trigger - 1))
        self.hi = np.full(self.n_vars, curve.s_max)
        if causal:  # as an online method: s(m) <= m, the newest sample at step m
            self.hi = np.minimum(self.hi, np.arange(trigger, trigger + self.n_vars, dtype=float))

    def _differences(self, rows: np.ndarray, weights: Sequence[float], n_rows: int) -> Any:
        k = len(weights)
        r = np.repeat(np.arange(rows.size), k)
        c = (rows[:, None] - np.arange(k)[None, :]).ravel()
        v = np.tile(np.asarray(weights, dtype=np.float64), rows.size)
        return self._sparse.csr_matrix((v, (r, c)), shape=(rows.size, n_rows))

    def full(self, x: np.ndarray) -> np.ndarray:
        """``s`` over the rows ``t-3 .. t+K+1``."""
        return np.concatenate([self.prefix, x, np.repeat(x[-1:], 3)])

    def evaluate(self, x: np.ndarray) -> tuple[float, np.ndarray, np.ndarray, np.ndarray]:
        """Worst limit ratio, accelerations, jerks and ``dq/ds`` of ``x``."""
        q, dq = self.curve.eval(self.full(x))
        a = self.D2 @ q
        j = self.D3 @ q
        ratio = max((np.abs(a) / self.abar).max(), (np.abs(j) / self.jbar).max())
        return float(ratio), a, j, dq

    def _lp_step(
        self, x: np.ndarray, a: np.ndarray, j: np.ndarray, dq: np.ndarray, delta: float
    ) -> tuple[np.ndarray | None, float]:
        """Minimise the linearised worst ratio ``r`` over steps ``|d| <= delta``."""
        sp, nv = self._sparse, self.n_vars
        blocks, rhs = [], []
        for axis in range(len(self.abar)):
            G = sp.diags(dq[:, axis]) @ self.P  # dq(row)/dx
            for D, value, limit in ((self.D2, a, self.abar), (self.D3, j, self.jbar)):
                J = (D @ G) / limit[axis]
                v = value[:, axis] / limit[axis]
                minus_one = -np.ones((J.shape[0], 1))
                blocks += [sp.hstack([J, minus_one]), sp.hstack([-J, minus_one])]
                rhs += [-v, v]
        if nv > 1:  # s non-decreasing: x_k + d_k <= x_{k+1} + d_{k+1}
            M = sp.diags([np.ones(nv - 1), -np.ones(nv - 1)], [0, 1], shape=(nv - 1, nv))
            blocks.append(sp.hstack([M, sp.csr_matrix((nv - 1, 1))]))
            rhs.append(x[1:] - x[:-1])
        cost = np.zeros(nv + 1)
        cost[-1] = 1.0
        lo = np.minimum(np.maximum(-delta, self.lo - x), 0.0)
        hi = np.maximum(np.minimum(delta, self.hi - x), 0.0)
        result = self._linprog(
            cost,
            A_ub=sp.vstack(blocks).tocsc(),
            b_ub=np.concatenate(rhs),
            bounds=[*zip(lo, hi), (0.0, None)],
            method="highs",
        )
        if result.status != 0:
            return None, math.inf
        return result.x[:nv], float(result.x[-1])

    def solve(self, x0: np.ndarray, max_iter: int = 150) -> tuple[np.ndarray, float, int]:
        """Sequential LP from ``x0``: the ``x`` reached, its worst ratio and the iterations."""
        x = np.maximum.accumulate(np.clip(x0, self.lo, self.hi))
        r, a, j, dq = self.evaluate(x)
        delta = 1.0
        it = 0
        while it < max_iter and r > TARGET:
            it += 1
            d, r_lp = self._lp_step(x, a, j, dq, delta)
            if d is None:
                delta *= 0.5
                if delta < 1e-10:
                    break
                continue
            predicted = r - r_lp
            if predicted <= 1e-12 * max(r, 1.0):
                break  # stationary for the linearisation
            xn = np.maximum.accumulate(np.clip(x + d, self.lo, self.hi))
            rn, an, jn, dqn = self.evaluate(xn)
            rho = (r - rn) / predicted
            if rho > 0.05:
                x, r, a, j, dq = xn, rn, an, jn, dqn
                if rho > 0.75 and np.abs(d).max() > 0.9 * delta:
                    delta = min(delta * 2.0, 64.0)
                elif rho < 0.25:
                    delta *= 0.5
            else:
                delta = 0.25 * min(delta, float(np.abs(d).max()))
            if delta < 1e-10:
                break
        return x, r, it


def _compress(x: np.ndarray, trigger: int, steps: int, new_steps: int) -> np.ndarray:
    """Warm start for ``new_steps`` from the solution ``x`` of ``steps``, time scaled."""
    rows = np.arange(trigger - 3, trigger + steps + 2, dtype=float)
    s = np.concatenate([np.arange(trigger - 3, trigger, dtype=float), x, np.repeat(x[-1:], 3)])
    m = np.arange(trigger, trigger + new_steps - 1)
    tau = (trigger - 1) + (m - (trigger - 1)) * (steps - 1) / (new_steps - 1)
    return np.asarray(np.interp(tau, rows, s), dtype=np.float64)


@dataclass
class Solution:
    """Shortest stop found: ``s`` from row 0 to standstill, per ``K`` tried the outcome."""

    steps: int
    s: np.ndarray
    tried: dict[int, tuple[bool, float, int]]  # K -> (feasible, least worst ratio, SLP iterations)


def shortest_stop(
    case: Case,
    lower_bound: int,
    ali_steps: int,
    ali_s: np.ndarray,
    causal: bool = False,
    curve: Curve | None = None,
) -> Solution:
    """Shortest on-path stop found between ``lower_bound`` and ali's ``ali_steps``.

    ``ali_s`` is ali's ``s`` from row 0 to standstill, a feasible start (checked by the caller).
    With ``causal`` every ``s(m) <= m``.
    """
    t, limits = case.trigger, case.limits
    curve = curve or Curve(case.q_desired)
    best: dict[int, np.ndarray] = {ali_steps: np.asarray(ali_s[t : t + ali_steps - 1], float)}
    tried: dict[int, tuple[bool, float, int]] = {}

    def attempt(k: int) -> bool:
        if k not in tried:
            if k < 2:  # a stop of 0 or 1 steps has no free s
                tried[k] = (False, math.nan, 0)
                return False
            problem = StopProblem(curve, t, k, limits.abar, limits.jbar, causal)
            shortest = min(best)
            starts = [_compress(best[shortest], t, shortest, k)]
            if shortest != ali_steps:
                starts.append(_compress(best[ali_steps], t, ali_steps, k))
            r_best, x_best, iterations = math.inf, None, 0
            for x0 in starts:
                x, r, it = problem.solve(x0)
                iterations += it
                if r < r_best:
                    r_best, x_best = r, x
                if r <= 1.0:
                    break
            if r_best <= 1.0 and x_best is not None:
                best[k] = x_best
            tried[k] = (r_best <= 1.0, r_best, iterations)
        return tried[k][0]

    floor = max(lower_bound, 2)
    if ali_steps >= 3 and lower_bound < ali_steps:
        # the bound itself, then bisection between infeasible lo and feasible hi
        lo, hi = lower_bound - 1, ali_steps
        if lower_bound >= 2 and attempt(lower_bound):
            hi = lower_bound
        while hi - lo > 1:
            mid = (lo + hi) // 2
            if mid >= 2 and attempt(mid):
                hi = mid
            else:
                lo = mid
        # step down from the shortest found, warm-started from it
        k = min(best)
        while k - 1 >= floor and k - 1 not in tried and attempt(k - 1):
            k -= 1
        # K - 1 failed in the bisection from an older start: retry it from the shortest
        k = min(best)
        if k - 1 >= floor and not tried.get(k - 1, (True,))[0] and k < ali_steps:
            del tried[k - 1]
            while k - 1 >= floor and attempt(k - 1):
                k -= 1
    steps = min(best)
    x = best[steps]
    s = np.concatenate([np.arange(t, dtype=float), x, np.repeat(x[-1:], 2)])
    return Solution(steps, s, tried)


@dataclass
class CaseResult:
    """One curved case: ali, the bound, and the shortest on-path stops found."""

    name: str
    family: str
    trigger: int
    lb: int
    ali: int
    best: int  # hindsight; = ali where not solved
    best_causal: int  # with s(m) <= m; = best where the hindsight stop is not ahead
    solved: bool
    ahead: bool  # the hindsight stop has s(m) > m somewhere
    worst_ratio: float  # of the reported best stop, check_limits
    rebound: bool  # of the reported best stop, pathstop.has_rebound
    seconds: float
    tried: dict[int, tuple[bool, float, int]] = field(default_factory=dict)
    tried_causal: dict[int, tuple[bool, float, int]] = field(default_factory=dict)
    s: list[float] = field(default_factory=list)  # best stop, from the trigger to standstill

    def to_json(self) -> dict[str, Any]:
        """As a JSON object."""
        return asdict(self)


def measure_case(case: Case, threshold: float | None) -> CaseResult:
    """Run ali, check it, and solve the case if ali/lb exceeds ``threshold`` (None: always)."""
    start = time.perf_counter()
    t, limits = case.trigger, case.limits
    result = pathstop.simulate_stop(case.q_desired, t, limits, method="ali")
    lb = int(pathstop.lower_bound_steps(case.q_desired, t, limits))
    ali = int(result.stop_steps)
    ali_s = np.concatenate([np.arange(t, dtype=float), result.s[t : result.stop_index + 1]])
    check = _require(case, ali_s, ali, "ali's stop rebuilt from its s")  # best = ali is valid
    solve = threshold is None or (lb > 0 and ali / lb > threshold)
    best = best_causal = ali
    tried: dict[int, tuple[bool, float, int]] = {}
    tried_causal: dict[int, tuple[bool, float, int]] = {}
    best_s: list[float] = []
    if solve:
        curve = Curve(case.q_desired)
        found = shortest_stop(case, lb, ali, ali_s, curve=curve)
        check = _require(case, found.s, found.steps, "the shortest stop found")
        best = best_causal = found.steps
        tried, best_s = found.tried, [float(v) for v in found.s[t:]]
        if check.ahead:  # no online method could do it: solve again with s(m) <= m
            causal = shortest_stop(case, lb, ali, ali_s, causal=True, curve=curve)
            causal_check = _require(case, causal.s, causal.steps, "the shortest causal stop found")
            if causal_check.ahead:
                raise CheckFailure(f"{case.name}: the causal stop runs ahead of the desired timing")
            best_causal, tried_causal = causal.steps, causal.tried
    return CaseResult(
        name=case.name,
        family=case.family,
        trigger=t,
        lb=lb,
        ali=ali,
        best=best,
        best_causal=best_causal,
        solved=solve,
        ahead=check.ahead,
        worst_ratio=check.worst_ratio,
        rebound=check.rebound,
        seconds=time.perf_counter() - start,
        tried=tried,
        tried_causal=tried_causal,
        s=best_s,
    )


def run(
    n_cases: int, seed: int, threshold: float, log: Callable[[str], None] | None = None
) -> list[CaseResult]:
    """Measure every curved case of ``corpus.generate(n_cases, seed)``."""
    results = []
    for case in corpus.generate(n_cases, seed=seed):
        if case.family == "line":
            continue
        outcome = measure_case(case, threshold)
        results.append(outcome)
        if log is not None and outcome.solved:
            causal = f" causal {outcome.best_causal}" if outcome.ahead else ""
            log(
                f"{outcome.name:44s} lb {outcome.lb:4d} ali {outcome.ali:4d} "
                f"best {outcome.best:4d}{causal} ({outcome.seconds:.1f} s)"
            )
    return results


def summarize(results: list[CaseResult], threshold: float) -> list[dict[str, Any]]:
    """Per set of cases: ali/lb, best/lb and causal best/lb (median, p95, share > threshold)."""
    rows = []
    for label, member in SETS.items():
        chosen = [r for r in results if member(r.family, r.name) and r.lb > 0]
        row: dict[str, Any] = {"set": label, "n": len(chosen)}
        for key in ("ali", "best", "best_causal"):
            ratio = np.array([getattr(r, key) / r.lb for r in chosen], dtype=float)
            row[key] = {
                "median": float(np.median(ratio)),
                "p95": float(np.percentile(ratio, 95)),
                "share_above": float(np.mean(ratio > threshold)),
            }
        rows.append(row)
    return rows


def markdown(
    results: list[CaseResult],
    summary: list[dict[str, Any]],
    command: str,
    n_cases: int,
    seed: int,
    threshold: float,
    seconds: float,
) -> str:
    """The report: one table row per set of cases, then counts and the checks."""
    solved = [r for r in results if r.solved]
    ahead = [r for r in solved if r.ahead]
    at = f"> {threshold:g}"
    lines = [
        "# Shortest on-path stop with hindsight vs ali and the per-axis lower bound",
        "",
        f"`{command}`: the {len(results)} curved cases (corner, spline, reversal) of "
        f"`pathstop.corpus.generate({n_cases}, seed={seed})`, one process, {seconds:.0f} s "
        "on a machine shared with other work. Method: the module docstring of "
        "`benchmarks/onpath_optimum.py`.",
        "",
        "lb: `pathstop.lower_bound_steps` (every axis stopping on its own, a lower bound for any "
        'stop). ali: `pathstop.simulate_stop(..., method="ali")`. best: the shortest stop found '
        "that stays on the library's C2 curve within the limits, every desired sample known in "
        f"advance (sequential LP per stop length). Solved: the {len(solved)} cases with "
        f"ali/lb {at}; for the other {len(results) - len(solved)} best = ali, an upper bound. "
        "Every best is an upper bound on the on-path optimum (the method is local). causal best: "
        f"with s(m) <= m (never ahead of the desired timing), solved again for the {len(ahead)} "
        "cases whose best ran ahead; elsewhere it equals best.",
        "",
        f"| set | n | ali/lb median | p95 | share {at} | best/lb median | p95 | share {at} "
        f"| causal best/lb median | p95 | share {at} |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for row in summary:
        cells = [row["set"], str(row["n"])]
        for key in ("ali", "best", "best_causal"):
            stats = row[key]
            cells += [
                f"{stats['median']:.3f}",
                f"{stats['p95']:.3f}",
                f"{stats['share_above']:.3f}",
            ]
        lines.append("| " + " | ".join(cells) + " |")
    shorter = sum(r.best < r.ali for r in solved)
    at_bound = sum(r.best == r.lb for r in solved)
    longer_causal = [r for r in ahead if r.best_causal > r.best]
    worst = max((r.worst_ratio for r in solved), default=float("nan"))
    longer = "".join(f", {r.name} ({r.best} -> {r.best_causal})" for r in longer_causal)
    lines += [
        "",
        f"- Solved cases: {len(solved)}; best < ali in {shorter}, best = lb in {at_bound}; "
        f"{sum(r.rebound for r in solved)} of the stops found rebound (`pathstop.has_rebound`).",
        f"- Ahead of the desired timing (s(m) > m somewhere): {len(ahead)}; the causal re-solve "
        f"is longer in {len(longer_causal)}{longer}.",
        f"- Independent check (q rebuilt from `pathstop.curve.segment` in pure Python, "
        f"`pathstop.check_limits`, strict limits, `pathstop.standstill_index` at the reported "
        f"step, s non-decreasing): passed by ali's stop on all {len(results)} cases and by all "
        f"{len(solved) + len(ahead)} solutions; worst limit ratio of the solutions {worst:.9f}.",
        "",
    ]
    return "\n".join(lines)


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="python -m benchmarks.onpath_optimum",
        description="Shortest on-path stop with hindsight vs ali and the per-axis lower bound, "
        "on the curved corpus cases (needs scipy).",
    )
    parser.add_argument("--cases", type=int, default=5000, help="corpus size (default 5000)")
    parser.add_argument("--seed", type=int, default=0, help="corpus seed (default 0)")
    parser.add_argument(
        "--threshold",
        type=float,
        default=1.25,
        help="solve the cases with ali/lb above this (default 1.25)",
    )
    parser.add_argument("--only", metavar="NAME", help="solve one case and print it as JSON")
    parser.add_argument("--out", type=Path, default=OUT, help=f"markdown report (default {OUT})")
    parser.add_argument("--json", type=Path, help="also write the summary and every case as JSON")
    return parser


def main(argv: list[str] | None = None) -> int:
    """Run the measurement (or one case with ``--only``); raises if a stop fails the check."""
    args = _parser().parse_args(argv)
    _scipy()  # fail before the run, not at the first case solved
    if args.only is not None:
        case = next(
            (c for c in corpus.generate(args.cases, seed=args.seed) if c.name == args.only), None
        )
        if case is None:
            print(f"no case {args.only!r} in corpus.generate({args.cases}, seed={args.seed})")
            return 2
        print(json.dumps(measure_case(case, None).to_json(), indent=1))
        return 0
    start = time.perf_counter()
    results = run(args.cases, args.seed, args.threshold, log=lambda line: print(line, flush=True))
    seconds = time.perf_counter() - start
    summary = summarize(results, args.threshold)
    command = "python -m benchmarks.onpath_optimum " + shlex.join(
        argv if argv is not None else sys.argv[1:]
    )
    text = markdown(
        results, summary, command.strip(), args.cases, args.seed, args.threshold, seconds
    )
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(text)
    print(text)
    if args.json:
        payload = {
            "command": command.strip(),
            "seconds": seconds,
            "summary": summary,
            "cases": [r.to_json() for r in results],
        }
        args.json.write_text(json.dumps(payload, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
