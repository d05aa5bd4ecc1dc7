"""Seeded random sweep of stops that checks the project's invariants after every stop.

``python -m benchmarks.fuzz --cases N`` (or ``make fuzz N=...``); see docs/fuzz.md.
"""

from benchmarks.fuzz.cases import Case, CaseParams, build_case, draw_case, draw_sweep_case
from benchmarks.fuzz.invariants import INVARIANTS, CaseOutcome, run_built, run_case
from benchmarks.fuzz.sweep import Summary, run_sweep

__all__ = [
    "Case",
    "CaseOutcome",
    "CaseParams",
    "INVARIANTS",
    "Summary",
    "build_case",
    "draw_case",
    "draw_sweep_case",
    "run_built",
    "run_case",
    "run_sweep",
]
