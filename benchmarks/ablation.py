"""Ablation of ``"ali"``: each option varied, each stage switched off, on its own.

Run: ``python -m benchmarks.ablation [--cases N] [--seed S] [--space P] [--workers W]``; writes
``benchmarks/results/ablation.md``. Every variant runs the same corpus cases
(``pathstop.corpus.generate(N, seed=S)``) and, with ``--space P``, the stops of the first ``P``
programs of the tune half of the physical space (``benchmarks.space``; off the path there means
off the curve by more than its chord gap, without the certificate search). A variant is a set of
:class:`pathstop.AliOptions` fields, passed as ``options=``, and of private constants
(:class:`pathstop.methods.ali.tuning.Tuning`), for which the worker process that runs the
variant registers an ``"ali"`` made with them.
"""

from __future__ import annotations

import argparse
import functools
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field, fields, replace
from pathlib import Path
from typing import Any

import numpy as np

import pathstop
import pathstop.methods
from benchmarks.space.cases import half_of
from benchmarks.space.sweep import evaluate_program
from pathstop import AliOptions, corpus
from pathstop.bounds import lower_bound_steps
from pathstop.methods.ali.tuning import TUNING

OUT = Path(__file__).parent / "results" / "ablation.md"
OPTION_NAMES = frozenset(f.name for f in fields(AliOptions))
TABLE_START = "<!-- --8<-- [start:table] -->"
TABLE_END = "<!-- --8<-- [end:table] -->"
"""Markers around the table, so that the docs include it (``--8<-- "...ablation.md:table"``)."""


@dataclass(frozen=True)
class Variant:
    """One row: a name and the changes from the defaults."""

    name: str
    changes: dict[str, Any] = field(default_factory=dict)

    def options(self) -> AliOptions:
        return replace(AliOptions(), **{k: v for k, v in self.changes.items() if k in OPTION_NAMES})

    def tuning(self) -> dict[str, Any]:
        return {k: v for k, v in self.changes.items() if k not in OPTION_NAMES}


VARIANTS = (
    Variant("ali (defaults)"),
    # the options
    Variant("final_share 1.0", {"final_share": 1.0}),
    Variant("final_share 0.8", {"final_share": 0.8}),
    Variant("beyond_reserve 1", {"beyond_reserve": 1.0}),
    Variant("beyond_reserve 2", {"beyond_reserve": 2.0}),
    Variant("beyond_reserve inf (the jerk bound alone)", {"beyond_reserve": float("inf")}),
    Variant("arrival_credit 0 (the stream stops at the trigger)", {"arrival_credit": 0.0}),
    Variant("arrival_credit 1", {"arrival_credit": 1.0}),
    Variant("viable_depth 1", {"viable_depth": 1}),
    Variant("viable_depth 2", {"viable_depth": 2}),
    Variant("viable_depth 16", {"viable_depth": 16}),
    Variant("viable_margin 0", {"viable_margin": 0.0}),
    Variant("viable_margin 0.1", {"viable_margin": 0.1}),
    Variant("straight_tolerance -1 (no per-axis stop on lines)", {"straight_tolerance": -1.0}),
    Variant("program_share 0.9 (at least that share)", {"program_share": 0.9}),
    # the stages, switched off
    Variant("no stage 3b (braking that can be held or eased off)", {"recoverable": False}),
    Variant("no look-ahead plan", {"plan_jerk_factors": ()}),
    Variant(
        "harder look-ahead plans too (10 and 3 times)",
        {"plan_jerk_factors": (10.0, 3.0, 1.0 / 0.9, 1.0, 0.6), "plan_factors_skipped": 2},
    ),
    Variant(
        "no Newton steps or search when the plan fails the check",
        {"newton_steps": 0, "search_points": 0},
    ),
    Variant("no search beyond both sides of the plan", {"wide_search": False}),
    Variant("final approach with a capacity window of 5 steps", {"capacity_window": 5}),
    Variant("no halvings in the rescue", {"rescue_halvings": 0}),
    Variant("no check on the cubic extrapolation", {"cubic_depth": 0}),
    Variant("no exact line stop", {"line_share": 0.0}),
    Variant("no reserve for the rest of the stop (reach_margin 1)", {"reach_margin": 1.0}),
)


@functools.lru_cache(maxsize=4)
def _corpus_reference(n_cases: int, seed: int) -> tuple[list[Any], list[int], dict[int, int]]:
    """The corpus cases, their ``lower_bound_steps`` and ``ali-paper``'s steps on the lines.

    The same for every variant: made once in each worker process.
    """
    cases = corpus.generate(n_cases, seed=seed)
    bounds = [lower_bound_steps(c.q_desired, c.trigger, c.limits) for c in cases]
    paper = {
        i: pathstop.simulate_stop(c.q_desired, c.trigger, c.limits, method="ali-paper").stop_steps
        for i, c in enumerate(cases)
        if c.family == "line"
    }
    return cases, bounds, paper


def _run_variant(variant: Variant, n_cases: int, seed: int, space: int) -> dict[str, Any]:
    """Run one variant in this (worker) process; returns its row's numbers."""
    base = pathstop.methods.METHODS["ali"]
    tuning = replace(TUNING, **variant.tuning())
    pathstop.methods.METHODS["ali"] = lambda options=None: base(options, tuning)
    options = variant.options()
    try:
        probe = pathstop.methods.make_method("ali", options)
        implementation = "C" if getattr(probe, "compiled", False) else "Python"
        cases, bounds, paper = _corpus_reference(n_cases, seed)
        start = time.perf_counter()
        violating, off_path, lines, curved, slower_lines = 0, 0, [], [], 0
        for i, (case, bound) in enumerate(zip(cases, bounds)):
            result = pathstop.simulate_stop(
                case.q_desired, case.trigger, case.limits, method="ali", options=options
            )
            violating += not result.check().limits.ok
            off_path += result.left_path  # the method left its curve (per-axis fallback)
            if i in paper:
                slower_lines += result.stop_steps > paper[i]
            if bound > 0:
                (lines if case.family == "line" else curved).append(result.stop_steps / bound)
        ms = 1e3 * (time.perf_counter() - start) / len(cases)
        seeds = [s for s in range(4 * space) if half_of(s) == "tune"][:space]
        records = [r for s in seeds for r in evaluate_program(s, "ali", False, options)]
    finally:
        pathstop.methods.METHODS["ali"] = base
    ratios = [r.stop_steps / r.lower_bound for r in records if r.lower_bound > 0 and not r.off_path]
    return {
        "violating": violating + sum(r.violating for r in records),
        "off_path": off_path,
        "ratios": np.array(lines + curved),
        "curved": np.array(curved),
        "slower_lines": f"{slower_lines} of {len(lines)}",
        "ms": f"{ms:.2f} ({implementation})",
        "space_stops": len(records),
        "space_off": sum(r.off_path for r in records),
        "space_rebounds": sum(r.rebound for r in records),
        "space_ratios": np.array(ratios) if ratios else np.array([np.nan]),
    }


def run(n_cases: int, seed: int, space: int, workers: int) -> str:
    with ProcessPoolExecutor(max_workers=workers) as pool:
        futures = [pool.submit(_run_variant, v, n_cases, seed, space) for v in VARIANTS]
        results = [f.result() for f in futures]
    rows = []
    for variant, r in zip(VARIANTS, results):
        rows.append(
            f"| {variant.name} | {r['violating']} | {r['off_path']} | "
            f"{np.median(r['ratios']):.3f} | {np.percentile(r['curved'], 95):.3f} | "
            f"{r['slower_lines']} | {r['ms']} | {r['space_off']} of {r['space_stops']} | "
            f"{r['space_rebounds']} | {np.median(r['space_ratios']):.3f} | "
            f"{np.percentile(r['space_ratios'], 95):.3f} |"
        )
    header = (
        "# Ablation of `ali`\n\n"
        f"`python -m benchmarks.ablation --cases {n_cases} --seed {seed} --space {space}`: "
        f"`pathstop.corpus.generate({n_cases}, seed={seed})` and the stops of the first {space} "
        "programs of the tune half of the physical space, on a machine shared with other work "
        "(times are indicative; C: the compiled core). Stop-time ratios are stop steps over "
        "`lower_bound_steps`; off the path in the corpus counts the stops that left the curve "
        "(`StopResult.left_path`), in the space the stops farther from the curve than its chord "
        "gap. Violating stops count both.\n\n"
        f"{TABLE_START}\n\n"
        "| variant | violating stops | corpus off the path | corpus ratio median "
        "| corpus p95 on curves | lines slower than `ali-paper` | ms per corpus stop "
        "| space off the path | space rebounds | space ratio median | space p95 |\n"
        "|---|---|---|---|---|---|---|---|---|---|---|\n"
    )
    return header + "\n".join(rows) + f"\n\n{TABLE_END}\n"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--cases", type=int, default=1000)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--space", type=int, default=60, help="tune-half programs per variant")
    parser.add_argument("--workers", type=int, default=2)
    args = parser.parse_args()
    text = run(args.cases, args.seed, args.space, args.workers)
    OUT.parent.mkdir(parents=True, exist_ok=True)
    OUT.write_text(text)
    print(text)


if __name__ == "__main__":
    main()
