"""Command line: ``python -m benchmarks.fuzz --cases N [--seed S] [--workers W]``."""

from __future__ import annotations

import argparse
import json
import shlex
import sys
from collections.abc import Iterable
from pathlib import Path

from benchmarks.fuzz.cases import PROFILES, CaseParams, build_case, draw_sweep_case
from benchmarks.fuzz.invariants import CaseOutcome, run_case
from benchmarks.fuzz.regressions import write_regressions
from benchmarks.fuzz.reproduce import reproducer
from benchmarks.fuzz.sweep import run_sweep

DEFAULT_SEED = 20_250_601


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="python -m benchmarks.fuzz",
        description="Seeded random sweep of stops; checks the invariants of docs/fuzz.md after "
        "every stop and writes failing cases to tests/regressions/.",
    )
    parser.add_argument("--cases", type=int, default=2000, help="number of cases (default 2000)")
    parser.add_argument(
        "--seed", type=int, default=DEFAULT_SEED, help=f"base seed (default {DEFAULT_SEED})"
    )
    parser.add_argument("--profile", choices=sorted(PROFILES), default="full")
    parser.add_argument("--workers", type=int, default=1, help="processes (default 1)")
    parser.add_argument(
        "--regressions-dir",
        type=Path,
        default=Path("tests/regressions"),
        help="where failing cases are written (default tests/regressions)",
    )
    parser.add_argument(
        "--no-regressions", action="store_true", help="do not write regression files"
    )
    parser.add_argument("--markdown", type=Path, help="also write the report to this file")
    parser.add_argument("--json", type=Path, help="also write the summary as JSON")
    parser.add_argument(
        "--show", type=int, metavar="SEED", help="run one case and print a reproducer"
    )
    parser.add_argument(
        "--replay",
        type=Path,
        metavar="FILE",
        help="run the case of a regression file and print a reproducer",
    )
    parser.add_argument("--progress", action="store_true", help="progress bar (needs tqdm)")
    return parser


def _with_tqdm(outcomes: Iterable[CaseOutcome], total: int) -> Iterable[CaseOutcome]:
    from tqdm import tqdm

    return tqdm(outcomes, total=total, unit="case", mininterval=5.0)


def main(argv: list[str] | None = None) -> int:
    """Run the sweep (or one case with ``--show``/``--replay``); exit 1 if any case failed."""
    args = _parser().parse_args(argv)
    if args.show is not None or args.replay is not None:
        if args.replay is not None:
            params = CaseParams.from_json(json.loads(args.replay.read_text())["params"])
        else:
            params = draw_sweep_case(args.show, args.profile)
        outcome = run_case(params)
        print(json.dumps(params.to_json(), indent=1))
        print(f"kind {outcome.kind}, status {outcome.status}, failures {outcome.failures}")
        print(reproducer(build_case(params)))
        return 1 if outcome.failures else 0
    summary = run_sweep(
        args.seed,
        args.cases,
        args.profile,
        args.workers,
        progress=_with_tqdm if args.progress else None,
    )
    command = "python -m benchmarks.fuzz " + shlex.join(argv if argv is not None else sys.argv[1:])
    report = summary.markdown(command)
    print(report)
    for outcome in summary.failing[:20]:
        print(f"seed {outcome.seed} {outcome.method} ({outcome.kind}): {outcome.failures}")
    if not args.no_regressions:
        found_by = f"{command} (base seed {summary.base_seed}, {summary.cases} cases)"
        paths = write_regressions(summary.failing, args.profile, args.regressions_dir, found_by)
        for path in paths:
            print(f"wrote {path}")
    if args.markdown:
        args.markdown.write_text(report)
    if args.json:
        args.json.write_text(json.dumps(summary.to_json(), indent=1) + "\n")
    return 1 if summary.failing else 0


if __name__ == "__main__":
    raise SystemExit(main())
