"""``make bench``: pathstop against classic scaling, time scaling and Ruckig, on the same stops.

Writes ``RESULTS.md``, ``results.json`` (the same numbers), ``stop_time_ratio.png`` and
``path_deviation.png`` into ``--out`` (default: this folder; ``--quick`` writes to ``quick/``,
which is not committed). ``--quick`` runs a small corpus in under a minute.
"""

from __future__ import annotations

import argparse
import datetime
import gc
import importlib.metadata
import json
import multiprocessing
import os
import platform
import subprocess
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from benchmarks import report, timing
from benchmarks.cases import BenchCase, corpus_cases, scenario_cases, tcp_function
from benchmarks.evaluate import PATHSTOP_METHODS, Evaluator, available_methods

HERE = Path(__file__).resolve().parent
FULL = {"cases": 5000, "timing_stops": 300}
QUICK = {"cases": 400, "timing_stops": 30}
TARGET_RATIO_LINES = 1.05
TARGET_P99_US = 20.0
TARGET_RUCKIG_FACTOR = 10.0
TARGET_WALL_S = {"full": 600.0, "quick": 60.0}
TARGET_CURVED_MEDIAN = 1.10  # stop-time ratio on the curved corpus
TARGET_CURVED_P95 = 1.25
TARGET_P99_BRAKING_US = 50.0

_EVALUATOR: Evaluator | None = None
_CASES: list[BenchCase] = []


def _evaluate_index(index: int) -> list[dict[str, Any]]:
    assert _EVALUATOR is not None
    return _EVALUATOR.evaluate(_CASES[index])


def evaluate_all(cases: list[BenchCase], evaluator: Evaluator, jobs: int) -> list[dict[str, Any]]:
    global _EVALUATOR, _CASES
    _EVALUATOR, _CASES = evaluator, cases
    if jobs <= 1:
        return [r for i in range(len(cases)) for r in _evaluate_index(i)]
    context = multiprocessing.get_context("fork")
    with context.Pool(jobs) as pool:
        chunks = pool.imap(_evaluate_index, range(len(cases)), chunksize=8)
        return [r for chunk in chunks for r in chunk]


def _version(package: str) -> str:
    try:
        return importlib.metadata.version(package)
    except importlib.metadata.PackageNotFoundError:
        return "not installed"


def environment() -> dict[str, Any]:
    cpu = platform.processor() or "unknown"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    try:
        commit = subprocess.run(
            ["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True, cwd=HERE
        ).stdout.strip()
        dirty = subprocess.run(
            ["git", "status", "--porcelain", "--", "src"], capture_output=True, text=True, cwd=HERE
        ).stdout.strip()
        commit += " (src modified)" if dirty else ""
    except OSError:
        commit = "unknown"
    return {
        "date": datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC"),
        "machine": f"{platform.machine()}, {cpu}, {os.cpu_count()} logical CPUs",
        "os": platform.platform(),
        "python": sys.version.split()[0],
        "packages": {
            name: _version(name) for name in ("pathstop", "numpy", "ruckig", "matplotlib")
        },
        "commit": commit,
    }


def _ruckig_available() -> tuple[bool, str]:
    try:
        import ruckig  # noqa: F401
    except ImportError:
        return False, (
            "Ruckig is not installed (`pip install pathstop[bench]`): the Ruckig baselines "
            "and timings are left out."
        )
    return True, ""


def targets(
    summaries: dict[str, dict[str, dict[str, Any]]],
    line_summary: dict[str, Any] | None,
    timing_summary: dict[str, dict[str, Any]],
    wall: float,
    mode: str,
) -> list[dict[str, Any]]:
    """The benchmark's targets with what was measured, pass or fail."""
    rows: list[dict[str, Any]] = []
    ali = [s["ali"] for s in summaries.values() if "ali" in s]
    violating = sum(s["violating_stops"] for s in ali)
    stops = sum(s["stops"] for s in ali)
    rows.append(
        {
            "target": "`ali`: zero limit violations (corpus and scenarios)",
            "measured": f"{violating} of {stops} stops violate",
            "pass": violating == 0,
        }
    )
    off_path = sum(s["off_curve_stops"] for s in ali)
    deviation = max(s["joint_deviation_mrad"]["max"] or 0.0 for s in ali)
    rows.append(
        {
            "target": "`ali`: on the path (every command no farther from the sample polyline than "
            "the C2 curve through the samples strays from its chords, +1 %)",
            "measured": f"{off_path} of {stops} stops farther; max deviation {deviation:.3g} mrad",
            "pass": off_path == 0,
        }
    )
    if line_summary is not None:
        median = line_summary["stop_time_ratio"]["median"]
        rows.append(
            {
                "target": f"`ali`: stop-time ratio median <= {TARGET_RATIO_LINES} "
                "on straight lines",
                "measured": f"{median:.4f} ({line_summary['ratio_stops']} stops)",
                "pass": median is not None and median <= TARGET_RATIO_LINES,
            }
        )
    if "ali" in timing_summary:
        p99 = timing_summary["ali"]["p99_us"]
        rows.append(
            {
                "target": f"`ali`: per-step p99 <= {TARGET_P99_US:g} µs (6 axes)",
                "measured": f"{p99:.2f} µs",
                "pass": p99 <= TARGET_P99_US,
            }
        )
        reference = timing_summary.get("ruckig-per-axis (recompute)")
        if reference is not None:
            limit = TARGET_RUCKIG_FACTOR * reference["p99_us"]
            rows.append(
                {
                    "target": "`ali`: per-step p99 <= 10 x Ruckig's p99 6-DoF stop computation "
                    "(per-axis, recomputed every cycle)",
                    "measured": f"{p99:.2f} µs vs 10 x {reference['p99_us']:.2f} = {limit:.2f} µs",
                    "pass": p99 <= limit,
                }
            )
    rows.append(
        {
            "target": f"benchmark wall time < {TARGET_WALL_S[mode]:g} s ({mode})",
            "measured": f"{wall:.0f} s",
            "pass": wall < TARGET_WALL_S[mode],
        }
    )
    return rows


def ali_targets(
    records: list[dict[str, Any]], timing_summary: dict[str, dict[str, Any]]
) -> list[dict[str, Any]]:
    """The targets of ``ali`` on the corpus: stop time on curves and lines, compute per step."""
    rows: list[dict[str, Any]] = []
    corpus = [r for r in records if r["set"] == "corpus"]
    curved = [
        r["stop_steps"] / r["lower_bound"]
        for r in corpus
        if r["method"] == "ali" and r["family"] != "line" and r["lower_bound"] > 0
    ]
    if curved:
        median, p95 = float(np.median(curved)), float(np.percentile(curved, 95))
        rows.append(
            {
                "target": f"`ali`: stop-time ratio median <= {TARGET_CURVED_MEDIAN:g} on the "
                "curved corpus",
                "measured": f"{median:.4f} ({len(curved)} stops)",
                "pass": median <= TARGET_CURVED_MEDIAN,
            }
        )
        rows.append(
            {
                "target": f"`ali`: stop-time ratio p95 <= {TARGET_CURVED_P95:g} on the curved "
                "corpus",
                "measured": f"{p95:.4f}",
                "pass": p95 <= TARGET_CURVED_P95,
            }
        )
    paper = {
        r["case"]: r["stop_steps"]
        for r in corpus
        if r["method"] == "ali-paper" and r["family"] == "line"
    }
    paired = [
        (r["stop_steps"], paper[r["case"]])
        for r in corpus
        if r["method"] == "ali" and r["family"] == "line" and r["case"] in paper
    ]
    if paired:
        slower = sum(a > b for a, b in paired)
        rows.append(
            {
                "target": "`ali`: no slower than `ali-paper` on straight lines (stop by stop)",
                "measured": f"{slower} of {len(paired)} line stops slower",
                "pass": slower == 0,
            }
        )
    if "ali" in timing_summary:
        t = timing_summary["ali"]
        rows.append(
            {
                "target": f"`ali`: per-step p99 <= {TARGET_P99_BRAKING_US:g} µs while braking, 6 "
                "axes (worst case reported)",
                "measured": f"{t['p99_us']:.2f} µs, worst {t['max_us']:.0f} µs",
                "pass": t["p99_us"] <= TARGET_P99_BRAKING_US,
            }
        )
    return rows


FUZZ_SWEEP = Path(__file__).resolve().parent / "results" / "fuzz-100k.json"
"""Summary of the recorded fuzz sweep of the current code (``python -m benchmarks.fuzz --json``)."""
SPEED_REPORT = Path(__file__).resolve().parent / "results" / "speed.md"
"""Report of the recorded speed-override sweep (``python -m benchmarks.speed``)."""
SPEED_TIMING = SPEED_REPORT.with_name("speed-timing.md")
"""Report of the recorded cost of a cycle (``python -m benchmarks.speed_timing``)."""


def speed_section(report_path: Path = SPEED_REPORT, timing_path: Path = SPEED_TIMING) -> list[str]:
    """Markdown lines on the recorded speed-override sweep; it is not re-run by the benchmark."""
    lines = ["", "## Speed override", ""]
    if not report_path.is_file():
        return lines + [f"No recorded sweep ({report_path.name} is missing)."]
    body = report_path.read_text().split("\n", 1)[1].strip()  # without its title
    lines += [
        "Recorded by `make bench-speed` (`benchmarks/results/speed.md`, `docs/speed-override.md`);"
        " not re-run by `make bench`.",
        "",
        body,
    ]
    if timing_path.is_file():
        lines += ["", "Cost of a cycle:", "", timing_path.read_text().split("\n", 1)[1].strip()]
    return lines


def fuzz_section(summary_path: Path = FUZZ_SWEEP) -> list[str]:
    """Markdown lines on the recorded fuzz sweep; it is not re-run by the benchmark."""
    lines = ["", "## Fuzz sweep", ""]
    if not summary_path.is_file():
        return lines + [f"No recorded sweep ({summary_path.name} is missing)."]
    sweep = json.loads(summary_path.read_text())
    lines += [
        f"Recorded by `python -m benchmarks.fuzz --cases {sweep['cases']} --seed "
        f"{sweep['base_seed']}` (profile `{sweep['profile']}`, draw version "
        f"{sweep['draw_version']}, build version {sweep['build_version']}); not re-run by "
        f"`make bench`. Digest `{sweep['digest']}`. See `docs/fuzz.md`.",
        "",
        f"**{sweep['cases']:,} cases, {sweep['failed_cases']:,} failed.**",
        "",
    ]
    rows = []
    for name, group in sorted(sweep["groups"].items()):
        failures = ", ".join(f"{k}: {v}" for k, v in sorted(group["failures"].items()))
        statuses = ", ".join(f"{k} {v}" for k, v in sorted(group["statuses"].items()))
        rows.append(
            [
                f"`{name}`",
                f"{group['cases']:,}",
                statuses,
                f"{group['limit_violating']:,}",
                report.fmt(group["worst_ratio"]),
                f"{group['rebound']:,}",
                failures or "none",
            ]
        )
    lines += report.table(
        [
            "method/kind",
            "cases",
            "statuses",
            "limit-violating stops",
            "worst ratio",
            "rebound",
            "failed invariants",
        ],
        rows,
    )
    return lines


def write_markdown(path: Path, data: dict[str, Any], methods: Sequence[str]) -> None:
    env = data["environment"]
    lines = [
        "# Benchmark results: pathstop against classic scaling, time scaling and Ruckig",
        "",
        f"Produced by `{data['command']}` on {env['date']} in {data['wall_time_s']:.0f} s "
        f"({data['jobs']} worker processes for the stops; the timings afterwards in one process, "
        f"1-minute load average {data['load_average_at_timing']:.2f} when they started, on a "
        "machine shared with other work).",
        "",
        f"- Machine: {env['machine']}; {env['os']}",
        f"- Python {env['python']}; "
        + ", ".join(f"{k} {v}" for k, v in env["packages"].items())
        + f"; commit {env['commit']}",
        f"- Corpus: `pathstop.corpus.generate({data['corpus']['cases']}, "
        f"seed={data['corpus']['seed']})`, families "
        + ", ".join(f"{k} {v}" for k, v in data["corpus"]["families"].items()),
        "",
        "How to read this:",
        "",
        "- Limits are checked exactly as `pathstop.check_limits` does, on backward differences "
        "of the commanded positions from the trigger on (relative tolerance 1e-6). A stop "
        "*violates* if any step exceeds a limit; the worst ratio is the largest |a|/ā or |j|/j̄.",
        "- Path deviation is the distance of each commanded position (from the trigger on) to "
        "the polyline through the desired samples, the largest per stop. Joint-space values are "
        "in mrad of joint space; TCP values in mm, against the polyline through the TCP positions "
        "of the desired samples, so even a command exactly on the joint-space polyline shows a "
        "small TCP deviation (the chord effect of the kinematics, micrometres here).",
        "- Stop-time ratio = stop steps / `pathstop.lower_bound_steps` (each axis alone "
        "stopping time-optimally in discrete time from its state at the trigger; exact). Stops "
        "whose bound is 0 are left out of the ratio. Classic scaling ignores the jerk limit and "
        "can therefore be faster than the bound.",
        "- `ali` moves on the causal C2 curve through the samples (`pathstop.curve`), which "
        "leaves the straight segments between samples where they turn. For each `ali` stop the "
        "benchmark measures how far that curve strays from its chords over the segments the "
        "stop traverses (33 points per segment); `ali` counts as on the path when no command is "
        "farther from the polyline than that (+1 %). The other path-parameter method, "
        "`ali-paper`, uses the straight segments themselves.",
        "- Stop distance is the joint-space path length travelled from q(trigger-1) to "
        "standstill; with kinematics also the TCP path length.",
        "- Ruckig plans in continuous time. Its state at the trigger is the velocity and "
        "acceleration of the cubic through the last four commanded positions; its trajectory "
        "is sampled once per cycle by its own online loop, and the samples are checked with "
        "the same backward differences as every other method.",
    ]
    lines += [f"- {note}" for note in data["notes"]]
    lines += ["", "## Targets", ""]
    lines += report.table(
        ["target", "measured", "result"],
        [
            [t["target"], t["measured"], "pass" if t["pass"] else "**FAIL**"]
            for t in data["targets"]
        ],
    )
    lines += ["", "## Targets of `ali` on the corpus", ""]
    lines += report.table(
        ["target", "measured", "result"],
        [
            [t["target"], t["measured"], "pass" if t["pass"] else "**FAIL**"]
            for t in data.get("targets_ali", [])
        ],
    )
    for case_set, title in (("corpus", "Corpus"), ("scenario", "KR 16-2 scenarios")):
        if case_set not in data["summary"]:
            continue
        lines += ["", f"## {title}: all methods", ""]
        lines += report.main_table(data["summary"][case_set])
    if "by_family" in data:
        lines += ["", "## Corpus by family", ""]
        lines += report.family_table(data["by_family"], methods)
    if "corpus" in data["summary"]:
        measured = [m for m in ("ali-paper", "dpi", "ali") if m in data["summary"]["corpus"]]
        lines += [
            "",
            "## The paper's methods on the corpus",
            "",
            "Infeasible steps are braking steps in which the method found no command within "
            "the limits (`StopResult.infeasible_steps`).",
            "",
        ]
        lines += report.first_measure_table(data["summary"]["corpus"], measured)
        lines += [""]
        rows = []
        for family, summaries in data["by_family"].items():
            for method in measured:
                s = summaries[method]
                rows.append(
                    [
                        family,
                        f"`{method}`",
                        f"{s['violating_stops']}/{s['stops']}",
                        report.fmt(s["worst_ratio"]),
                        report.fmt(s["infeasible_steps"]),
                        report.fmt(s["joint_deviation_mrad"]["max"]),
                        report.fmt(s["tcp_deviation_mm"]["max"]),
                    ]
                )
        lines += report.table(
            [
                "family",
                "method",
                "violating stops",
                "worst ratio",
                "infeasible steps",
                "joint dev. max [mrad]",
                "TCP dev. max [mm]",
            ],
            rows,
        )
    if data.get("scenario_records"):
        lines += ["", "## KR 16-2 scenarios, stop by stop", ""]
        lines += report.scenario_table(data["scenario_records"], methods)
    lines += [
        "",
        "## Per-step compute time",
        "",
        f"{data['timing']['stops']} six-axis corpus stops, every braking step timed with "
        "`time.perf_counter_ns` in one process (garbage collector on, as in a real loop; the "
        "records of the benchmark's own stops are kept out of its passes with `gc.freeze()`, "
        "since a control loop's heap does not hold them). "
        "pathstop, classic and time scaling: the `update` call of the online object, run as in "
        "a control loop (the last 50 cycles before the trigger through `update`, then one "
        "sample row per cycle, nothing else between two timed calls). Ruckig: the raw "
        "`otg.update(inp, out)` call; *online loop* is Ruckig's normal use (it plans once and "
        "then samples), *recompute* calls `otg.reset()` before each cycle so that every update "
        "plans the stop anew from the current state, as each pathstop step does. The machine is "
        "shared, so the maxima are noisy.",
        "",
    ]
    lines += report.timing_table(data["timing"]["per_method"])
    lines += fuzz_section()
    lines += speed_section()
    lines += [
        "",
        "## Plots",
        "",
        "![stop-time ratio](stop_time_ratio.png)",
        "",
        "![path deviation](path_deviation.png)",
        "",
        "Reproduce: `make bench` (or `make bench-quick`; `python -m benchmarks.run --help`).",
        "",
    ]
    path.write_text("\n".join(lines))


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m benchmarks.run", description=__doc__)
    parser.add_argument("--quick", action="store_true", help="small corpus, under a minute")
    parser.add_argument("--cases", type=int, default=None, help="corpus stops (5000; quick 400)")
    parser.add_argument("--seed", type=int, default=0, help="corpus seed (0)")
    parser.add_argument(
        "--timing-stops", type=int, default=None, help="6-axis stops timed (300; quick 30)"
    )
    parser.add_argument("--jobs", type=int, default=min(2, os.cpu_count() or 1))
    parser.add_argument(
        "--out",
        type=Path,
        default=None,
        help="output folder (default benchmarks/, with --quick benchmarks/quick/, not committed)",
    )
    parser.add_argument("--no-plots", action="store_true", help="skip the PNG files")
    parser.add_argument(
        "--render-only",
        action="store_true",
        help="rewrite RESULTS.md from the results.json of --out (after recording a fuzz sweep)",
    )
    args = parser.parse_args(argv)
    if args.render_only:
        out = args.out or (Path(__file__).resolve().parent / ("quick" if args.quick else ""))
        data = json.loads((out / "results.json").read_text())
        write_markdown(out / "RESULTS.md", data, data["methods"])
        print(f"rewrote {out / 'RESULTS.md'} from {out / 'results.json'}")
        return 0
    mode = "quick" if args.quick else "full"
    defaults = QUICK if args.quick else FULL
    n_cases = defaults["cases"] if args.cases is None else args.cases
    n_timing = defaults["timing_stops"] if args.timing_stops is None else args.timing_stops
    started = time.perf_counter()
    out = args.out
    if out is None:
        out = HERE / "quick" if args.quick else HERE
        if args.quick:
            out.mkdir(parents=True, exist_ok=True)
            (out / ".gitignore").write_text("*\n")  # quick results are not the published ones

    notes: list[str] = []
    with_ruckig, note = _ruckig_available()
    if note:
        notes.append(note)
    methods = available_methods(with_ruckig)
    tcp, tcp_note = tcp_function()
    notes.append(
        tcp_note + (" Applied to the 6-axis stops, read as KR 16-2 joints." if tcp else "")
    )
    corpus = corpus_cases(n_cases, args.seed)
    scenarios, scenario_notes = scenario_cases()
    notes += scenario_notes
    cases = corpus + scenarios
    print(f"{len(corpus)} corpus stops, {len(scenarios)} scenario stops, methods: {methods}")

    records = evaluate_all(cases, Evaluator(methods, tcp), args.jobs)
    evaluated = time.perf_counter()
    print(f"stops evaluated in {evaluated - started:.0f} s")

    timing_cases = [c for c in corpus if c.q_desired.shape[1] == 6][:n_timing]
    load_average = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    # the records of every stop above are no part of a control loop's heap: keep them out of
    # the garbage collector's passes while the steps are timed (the collector stays on)
    gc.freeze()
    timing_summary = timing.measure(timing_cases, methods, with_ruckig)
    gc.unfreeze()
    print(f"timing done in {time.perf_counter() - evaluated:.0f} s")

    by_set = report.group(records, lambda r: r["set"])
    summary = {
        case_set: {
            m: report.summarize(rs)
            for m, rs in report.group(set_records, lambda r: r["method"]).items()
        }
        for case_set, set_records in by_set.items()
    }
    by_family: dict[str, dict[str, Any]] = {}
    for family, family_records in report.group(
        by_set.get("corpus", []), lambda r: r["family"]
    ).items():
        by_family[family] = {
            m: report.summarize(rs)
            for m, rs in report.group(family_records, lambda r: r["method"]).items()
        }
    line_summary = by_family.get("line", {}).get("ali")
    out.mkdir(parents=True, exist_ok=True)
    plot_files = [] if args.no_plots else report.plots(records, methods, out)
    wall = time.perf_counter() - started
    command = "make bench-quick" if args.quick and argv is None else "make bench"
    if argv is not None:
        command = "python -m benchmarks.run " + " ".join(argv)
    data: dict[str, Any] = {
        "command": command,
        "mode": mode,
        "wall_time_s": wall,
        "jobs": args.jobs,
        "load_average_at_timing": load_average,
        "environment": environment(),
        "notes": notes,
        "corpus": {
            "cases": len(corpus),
            "seed": args.seed,
            "families": {f: sum(1 for c in corpus if c.family == f) for f in by_family},
        },
        "methods": list(methods),
        "pathstop_methods": list(PATHSTOP_METHODS),
        "summary": summary,
        "by_family": by_family,
        "timing": {"stops": len(timing_cases), "per_method": timing_summary},
        "targets": targets(summary, line_summary, timing_summary, wall, mode),
        "targets_ali": ali_targets(records, timing_summary),
        "plots": plot_files,
        "scenario_records": by_set.get("scenario", []),
    }
    (out / "results.json").write_text(json.dumps(data, indent=1, default=_json) + "\n")
    write_markdown(out / "RESULTS.md", data, methods)
    print(f"wrote {out / 'RESULTS.md'} in {wall:.0f} s")
    for target in data["targets"] + data["targets_ali"]:
        print(
            ("pass " if target["pass"] else "FAIL ") + target["target"] + ": " + target["measured"]
        )
    return 0


def _json(value: Any) -> Any:
    if isinstance(value, (np.integer,)):
        return int(value)
    if isinstance(value, (np.floating,)):
        return float(value)
    raise TypeError(type(value).__name__)


if __name__ == "__main__":
    sys.exit(main())
