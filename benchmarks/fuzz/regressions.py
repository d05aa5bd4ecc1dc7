"""Regression files of failing fuzz cases: small JSON with the generator parameters.

A file holds the case's :class:`~benchmarks.fuzz.cases.CaseParams` (not its arrays), the
invariants it failed when found, and ``known_failure``: the reason it is expected to fail for
now, or ``null`` for a case that must pass. ``tests/test_regressions.py`` replays every file: a
case without a reason must pass; a case with one must still fail exactly those invariants, so a
fix shows up as a test that asks for the reason to be removed.
"""

from __future__ import annotations

import json
from collections import Counter
from dataclasses import dataclass
from pathlib import Path

from benchmarks.fuzz.cases import BUILD_VERSION, DRAW_VERSION, CaseParams, draw_sweep_case
from benchmarks.fuzz.invariants import INVARIANTS, CaseOutcome, run_case

__all__ = [
    "REGRESSIONS_DIR",
    "Regression",
    "load_regressions",
    "regression_name",
    "replay",
    "write_regression",
    "write_regressions",
]

REGRESSIONS_DIR = Path(__file__).resolve().parents[2] / "tests" / "regressions"
"""``tests/regressions`` of this checkout."""


@dataclass(frozen=True)
class Regression:
    """One regression file."""

    path: Path
    params: CaseParams
    failures: frozenset[str]
    known_failure: str | None
    build_version: int
    """Version of :func:`~benchmarks.fuzz.cases.build_case` the file was written with."""
    draw_version: int
    """Version of :func:`~benchmarks.fuzz.cases.draw_case`: what the seed in the name meant."""


def regression_name(seed: int, profile: str, method: str, draw_version: int = DRAW_VERSION) -> str:
    """File name of a regression case: draw version, profile, seed and method."""
    return f"fuzz-d{draw_version}-{profile}-{seed}-{method}.json"


def load_regressions(directory: Path = REGRESSIONS_DIR) -> list[Regression]:
    """Every ``*.json`` regression file in ``directory``, sorted by name."""
    result = []
    for path in sorted(directory.glob("*.json")):
        data = json.loads(path.read_text())
        result.append(
            Regression(
                path,
                CaseParams.from_json(data["params"]),
                frozenset(data["failures"]),
                data.get("known_failure"),
                int(data["build_version"]),
                int(data["draw_version"]),
            )
        )
    return result


def replay(regression: Regression) -> tuple[bool, str, CaseOutcome]:
    """Run a regression case; ``(ok, message, outcome)`` against what the file expects."""
    outcome = run_case(regression.params)
    got = frozenset(outcome.failures)
    name = regression.path.name
    unknown = regression.failures - set(INVARIANTS)
    if unknown:
        return False, f"{name}: unknown invariants {sorted(unknown)}", outcome
    if regression.build_version != BUILD_VERSION:
        return False, f"{name}: build version {regression.build_version}", outcome
    if regression.known_failure is None:
        if got:
            return False, f"{name}: failed {dict(outcome.failures)}", outcome
        return True, "", outcome
    if got != regression.failures:
        return (
            False,
            f"{name}: known failure ({regression.known_failure}) expected to fail "
            f"{sorted(regression.failures)}, now fails {sorted(got)} {dict(outcome.failures)}; "
            f"if it was fixed, remove known_failure from the file",
            outcome,
        )
    return True, "", outcome


def write_regression(
    directory: Path, params: CaseParams, outcome: CaseOutcome, known_failure: str | None
) -> Path:
    """Write a failing case as a small JSON file; returns its path."""
    directory.mkdir(parents=True, exist_ok=True)
    path = directory / regression_name(params.seed, params.profile, params.method)
    data = {
        "build_version": BUILD_VERSION,
        "draw_version": DRAW_VERSION,
        "seed": params.seed,
        "profile": params.profile,
        "method": params.method,
        "failures": sorted(outcome.failures),
        "messages": outcome.failures,
        "known_failure": known_failure,
        "params": params.to_json(),
    }
    path.write_text(json.dumps(data, indent=1) + "\n")
    return path


def write_regressions(
    failing: list[CaseOutcome],
    profile: str,
    directory: Path,
    found_by: str,
    per_kind: int = 5,
) -> list[Path]:
    """Write up to ``per_kind`` new files per method and failed invariant; skip existing ones.

    A new file is marked ``known_failure: "untriaged: ..."`` so that the suite stays green
    until someone triages it and writes the reason (or fixes the bug and removes the field).
    """
    written: list[Path] = []
    counts: Counter[tuple[str, str]] = Counter()
    for outcome in failing:
        keys = [(outcome.method, name) for name in sorted(outcome.failures)]
        if all(counts[key] >= per_kind for key in keys):
            continue
        counts.update(keys)
        if (directory / regression_name(outcome.seed, profile, outcome.method)).exists():
            continue
        params = draw_sweep_case(outcome.seed, profile)
        reason = f"untriaged: found by {found_by}: {', '.join(sorted(outcome.failures))}"
        written.append(write_regression(directory, params, outcome, reason))
    return written
