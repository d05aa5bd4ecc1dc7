"""A seeded sweep of fuzz cases: run them (in processes), summarise, write regression files.

Case ``i`` of a sweep with base seed ``b`` is ``draw_sweep_case(b + i, profile)``: any case can be
rerun alone. The summary (counts, worst ratios and a SHA-256 digest over the commands, path
parameters and statuses of every case, in seed order) does not depend on the number of workers
or on timing, so the same seed and count give the same summary bits on every run.
"""

from __future__ import annotations

import hashlib
import multiprocessing
import time
from collections import Counter
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass, field
from typing import Any

from benchmarks.fuzz.cases import BUILD_VERSION, DRAW_VERSION, draw_sweep_case
from benchmarks.fuzz.invariants import CaseOutcome, run_case

__all__ = ["GroupSummary", "Summary", "run_sweep", "iter_outcomes"]

METHOD_ORDER = ("ali", "ali-paper", "dpi")
KIND_ORDER = ("clean", "cut", "history", "faults")
EXAMPLES = 5


@dataclass
class GroupSummary:
    """Counts for one method and one kind of case."""

    cases: int = 0
    failures: Counter[str] = field(default_factory=Counter)
    statuses: Counter[str] = field(default_factory=Counter)
    limit_violating: int = 0
    """Stops with a limit violation from the start of the stop on."""
    worst_ratio: float = 0.0
    rebound: int = 0
    dishonest_stops: int = 0
    """Stops with a step reported BRAKING/STOPPED that exceeds a limit."""
    stop_steps: int = 0
    max_stop_steps: int = 0
    examples: dict[str, list[int]] = field(default_factory=dict)
    """First seeds (up to :data:`EXAMPLES`) with a limit violation or a dishonest status."""

    def _example(self, what: str, seed: int) -> None:
        seeds = self.examples.setdefault(what, [])
        if len(seeds) < EXAMPLES:
            seeds.append(seed)

    def add(self, outcome: CaseOutcome) -> None:
        """Count one case."""
        if not outcome.limits_ok:
            self._example("limit_violating", outcome.seed)
        if outcome.dishonest_steps:
            self._example("dishonest_status", outcome.seed)
        self.cases += 1
        self.failures.update(outcome.failures.keys())
        self.statuses[outcome.status or "error"] += 1
        self.limit_violating += not outcome.limits_ok
        self.worst_ratio = max(self.worst_ratio, outcome.worst_ratio)
        self.rebound += outcome.rebound
        self.dishonest_stops += outcome.dishonest_steps > 0
        self.stop_steps += outcome.stop_steps
        self.max_stop_steps = max(self.max_stop_steps, outcome.stop_steps)


@dataclass
class Summary:
    """The result of a sweep."""

    base_seed: int
    cases: int
    profile: str
    groups: dict[tuple[str, str], GroupSummary] = field(default_factory=dict)
    failing: list[CaseOutcome] = field(default_factory=list)
    digest: str = ""
    wall_time: float = 0.0
    workers: int = 1

    @property
    def failed_cases(self) -> int:
        """Cases with at least one failed invariant."""
        return len(self.failing)

    def failures_by_method(self) -> dict[str, Counter[str]]:
        """Failed invariants per method, over all kinds of case."""
        result: dict[str, Counter[str]] = {}
        for (method, _kind), group in self.groups.items():
            result.setdefault(method, Counter()).update(group.failures)
        return result

    def to_json(self) -> dict[str, Any]:
        """Everything except the wall time is deterministic."""
        return {
            "draw_version": DRAW_VERSION,
            "build_version": BUILD_VERSION,
            "base_seed": self.base_seed,
            "cases": self.cases,
            "profile": self.profile,
            "digest": self.digest,
            "failed_cases": self.failed_cases,
            "groups": {
                f"{method}/{kind}": {
                    "cases": g.cases,
                    "failures": dict(sorted(g.failures.items())),
                    "statuses": dict(sorted(g.statuses.items())),
                    "limit_violating": g.limit_violating,
                    "worst_ratio": g.worst_ratio,
                    "rebound": g.rebound,
                    "dishonest_stops": g.dishonest_stops,
                    "mean_stop_steps": g.stop_steps / g.cases if g.cases else 0.0,
                    "max_stop_steps": g.max_stop_steps,
                    "examples": g.examples,
                }
                for (method, kind), g in sorted(self.groups.items())
            },
            "failing": [
                {"seed": o.seed, "method": o.method, "kind": o.kind, "failures": o.failures}
                for o in self.failing
            ],
        }

    def markdown(self, command: str = "") -> str:
        """A report: per method and kind of case, counts, statuses and failures."""
        lines = [
            f"Cases: {self.cases:,} (profile `{self.profile}`, seeds {self.base_seed} to "
            f"{self.base_seed + self.cases - 1}, draw version {DRAW_VERSION}, build version "
            f"{BUILD_VERSION})",
            f"Failed cases: {self.failed_cases:,}",
            f"Digest: `{self.digest}`",
            f"Wall time: {self.wall_time:.1f} s with {self.workers} worker(s)"
            + (f": `{command}`" if command else ""),
            "",
            "| method | kind | cases | stopped | off path | infeasible | path end | not stopped "
            "| limit-violating stops | worst ratio | rebound | dishonest status | mean / max "
            "stop steps | failed invariants |",
            "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|",
        ]
        for method in METHOD_ORDER:
            for kind in KIND_ORDER:
                g = self.groups.get((method, kind))
                if g is None:
                    continue
                failures = ", ".join(f"{k}: {v}" for k, v in sorted(g.failures.items())) or "none"
                lines.append(
                    f"| {method} | {kind} | {g.cases:,} | {g.statuses['stopped']:,} "
                    f"| {g.statuses['off_path']:,} | {g.statuses['infeasible']:,} "
                    f"| {g.statuses['path_end']:,} "
                    f"| {g.statuses['not_stopped']:,} | {g.limit_violating:,} "
                    f"| {g.worst_ratio:.4g} | {g.rebound:,} | {g.dishonest_stops:,} "
                    f"| {g.stop_steps / max(g.cases, 1):.1f} / {g.max_stop_steps} | {failures} |"
                )
        return "\n".join(lines) + "\n"


def _run_seed(job: tuple[int, str]) -> CaseOutcome:
    seed, profile = job
    return run_case(draw_sweep_case(seed, profile))


def iter_outcomes(
    base_seed: int, cases: int, profile: str = "full", workers: int = 1
) -> Iterator[CaseOutcome]:
    """Outcomes of cases ``base_seed .. base_seed + cases - 1``, in seed order."""
    jobs = ((base_seed + i, profile) for i in range(cases))
    if workers <= 1:
        yield from map(_run_seed, jobs)
        return
    with multiprocessing.get_context("fork").Pool(workers) as pool:
        yield from pool.imap(_run_seed, jobs, chunksize=32)


def run_sweep(
    base_seed: int,
    cases: int,
    profile: str = "full",
    workers: int = 1,
    progress: Callable[[Iterable[CaseOutcome], int], Iterable[CaseOutcome]] | None = None,
) -> Summary:
    """Run a sweep and summarise it (see the module docstring)."""
    start = time.perf_counter()
    summary = Summary(base_seed, cases, profile, workers=workers)
    digest = hashlib.sha256()
    outcomes: Iterable[CaseOutcome] = iter_outcomes(base_seed, cases, profile, workers)
    if progress is not None:
        outcomes = progress(outcomes, cases)
    for outcome in outcomes:
        summary.groups.setdefault((outcome.method, outcome.kind), GroupSummary()).add(outcome)
        digest.update(outcome.digest)
        if outcome.failures:
            summary.failing.append(outcome)
    summary.digest = digest.hexdigest()
    summary.wall_time = time.perf_counter() - start
    return summary
