"""Run a method on the stops of the physical space and classify every stop.

For each stop: the method's stop (``pathstop.simulate_stop``), its limit check from the trigger
on, its distance from the sample polyline against the chord gap of the C2 curve over the path
it travelled (the benchmark's on-path criterion: no farther than ``1.01`` times the gap, plus
``1e-12`` rad), rebound, and the stop time against :func:`pathstop.lower_bound_steps`. Every
stop that exceeds a limit or leaves the path gets a certificate search
(:mod:`benchmarks.space.certificate`): off the path *with* a certificate is a failure of the
method, without one it is counted as unavoidable, with the reason.

Run: ``python -m benchmarks.space [--programs N] [--start S] [--half tune|held-out|both]
[--method ali] [--ali-options NAME=VALUE,...] [--workers W] [--json PATH] [--out PATH]``.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from collections import Counter
from concurrent.futures import ProcessPoolExecutor
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np

import pathstop
from benchmarks.evaluate import curve_chord_gap, desired_path, off_the_curve, polyline_distance
from benchmarks.space.cases import HALVES, SpaceProgram, draw_program, half_of
from benchmarks.space.certificate import certify
from pathstop.cli_map import parse_ali_options

__all__ = ["StopRecord", "evaluate_program", "main", "summarize"]

OUT = Path(__file__).resolve().parents[1] / "results" / "space.md"
CERTIFIED = ("warp", "optimiser", "program")


@dataclass
class StopRecord:
    """What one stop showed."""

    name: str
    seed: int
    half: str
    family: str
    n_axes: int
    cycle_time: float
    usage: float
    min_ratio: float
    """Smallest ``abar / jbar`` of the axes [steps]."""
    status: str
    stop_steps: int
    lower_bound: int
    violating: bool
    worst_ratio: float
    deviation: float
    """Largest distance of a command from the sample polyline [rad]."""
    curve_gap: float
    off_path: bool
    off_path_status: bool
    """Some step reported ``OFF_PATH``."""
    rebound: bool
    rebound_certified: bool
    """Rebounds although a certified stop without one was found (a warp or the optimiser, which
    are checked for rebounds, or the program's own stop where the program does not turn back)."""
    certificate: str
    """``""`` (not searched), ``"warp"``, ``"optimiser"``, ``"program"`` or ``"none"``."""
    certificate_steps: int | None
    reason: str
    seconds: float

    @property
    def failure(self) -> bool:
        """Over a limit, off the path although an on-path stop was certified, or rebounding
        although a stop without a rebound was certified."""
        return (
            self.violating
            or (self.off_path and self.certificate in CERTIFIED)
            or self.rebound_certified
        )


def evaluate_program(
    seed: int,
    method: str = "ali",
    certificates: bool = True,
    options: pathstop.AliOptions | None = None,
) -> list[StopRecord]:
    """Every stop of the program of ``seed`` (``options``: of ``"ali"``)."""
    program = draw_program(seed)
    path = desired_path(program.q_desired)
    records = []
    for trigger in program.triggers:
        started = time.perf_counter()
        records.append(
            _evaluate_stop(program, trigger, method, path, certificates, started, options)
        )
    return records


def _evaluate_stop(
    program: SpaceProgram,
    trigger: int,
    method: str,
    path: Any,
    certificates: bool,
    started: float,
    options: pathstop.AliOptions | None = None,
) -> StopRecord:
    q_d, limits = program.q_desired, program.limits
    result = pathstop.simulate_stop(q_d, trigger, limits, method=method, options=options)
    report = pathstop.check_limits(result.q, limits, start=trigger)
    deviation = float(polyline_distance(result.q[trigger:], q_d).max())
    gap = curve_chord_gap(path, trigger - 1, float(result.s[-1]))
    off_path = off_the_curve(deviation, gap)
    off_status = any(info.status is pathstop.StepStatus.OFF_PATH for info in result.steps)
    bound = pathstop.lower_bound_steps(q_d, trigger, limits)
    rebound = bool(pathstop.has_rebound(result.q, start=trigger))
    certificate, cert_steps, reason = "", None, ""
    if certificates and (off_path or not report.ok or rebound):
        found = certify(q_d, trigger, limits, bound)
        certificate = found.kind if found.found else "none"
        cert_steps, reason = found.steps, found.reason
    # the program's own stop passes every turning point the program has
    without_rebound = certificate in ("warp", "optimiser") or (
        certificate == "program" and not pathstop.has_rebound(q_d, start=trigger)
    )
    return StopRecord(
        name=f"{program.family}/{program.seed}@{trigger}",
        seed=program.seed,
        half=program.half,
        family=program.family,
        n_axes=program.n_axes,
        cycle_time=program.limits.cycle_time,
        usage=program.usage,
        min_ratio=float(np.min(limits.abar / limits.jbar)),
        status=result.status.value,
        stop_steps=int(result.stop_steps),
        lower_bound=int(bound),
        violating=not report.ok,
        worst_ratio=float(report.worst_ratio),
        deviation=deviation,
        curve_gap=gap,
        off_path=bool(off_path),
        off_path_status=off_status,
        rebound=rebound,
        rebound_certified=rebound and without_rebound,
        certificate=certificate,
        certificate_steps=cert_steps,
        reason=reason,
        seconds=time.perf_counter() - started,
    )


def _quantile(values: list[float], q: float) -> float:
    return float(np.quantile(values, q)) if values else math.nan


def summarize(records: list[StopRecord]) -> dict[str, Any]:
    """Counts and stop-time ratios of ``records``."""
    ratios = [
        r.stop_steps / r.lower_bound
        for r in records
        if r.lower_bound > 0 and not r.violating and not r.off_path
    ]
    off = [r for r in records if r.off_path]
    return {
        "stops": len(records),
        "programs": len({r.seed for r in records}),
        "violating": sum(r.violating for r in records),
        "off_path": len(off),
        "off_path_certified": sum(r.certificate in CERTIFIED for r in off),
        "off_path_unavoidable": sum(r.certificate == "none" for r in off),
        "off_path_status": sum(r.off_path_status for r in records),
        "rebounds": sum(r.rebound for r in records),
        "rebounds_certified": sum(r.rebound_certified for r in records),
        "failures": sum(r.failure for r in records),
        "ratio_median": _quantile(ratios, 0.5),
        "ratio_p95": _quantile(ratios, 0.95),
        "ratio_max": max(ratios, default=math.nan),
        "worst_deviation_mrad": 1e3 * max((r.deviation for r in off), default=0.0),
        "statuses": dict(Counter(r.status for r in records)),
    }


def _share(part: int, whole: int) -> str:
    return f"{part:,} ({100.0 * part / whole:.2f} %)" if whole else "0"


def markdown(groups: dict[str, list[StopRecord]], command: str, method: str) -> str:
    """The report: per half, per family and per usage band."""
    lines = [
        f"# `{method}` on the physical space",
        "",
        f"Command: `{command}`. Generated by `benchmarks/space/sweep.py`; the space and the",
        "certificate are described in `benchmarks/space/cases.py` and `certificate.py`.",
        "",
        "Off the path: farther from the sample polyline than 1.01 x the chord gap of the C2 curve",
        "(+1e-12 rad). Certified: an on-path stop within the limits was found with hindsight (a",
        "method failure). Unavoidable: none was found. Rebounds: a velocity that turns back",
        "(`pathstop.has_rebound`), also where the stop passes a turning point of the path;",
        "certified: a stop without one was found (a warp or the optimiser, checked for rebounds,",
        "or the program's own stop where the program does not turn back). Ratio: stop steps /",
        "per-axis lower bound of the stops within the limits and on the path.",
        "",
    ]
    header = (
        "| | stops | over a limit | off the path | certified | unavoidable | OFF_PATH status "
        "| rebounds | certified | ratio median | p95 | max |"
    )
    rule = "|---|---|---|---|---|---|---|---|---|---|---|---|"
    for title, records in groups.items():
        lines += [f"## {title}", "", header, rule]
        rows: list[tuple[str, list[StopRecord]]] = [("all", records)]
        for family in sorted({r.family for r in records}):
            rows.append((family, [r for r in records if r.family == family]))
        for lo, hi in ((0.3, 0.7), (0.7, 0.9), (0.9, 1.0)):
            rows.append((f"usage {lo:.0%}-{hi:.0%}", [r for r in records if lo <= r.usage < hi]))
        for lo, hi in ((0.0, 0.0015), (0.0015, 0.005), (0.005, 1.0)):
            rows.append(
                (
                    f"cycle {1e3 * lo:g}-{1e3 * hi:g} ms",
                    [r for r in records if lo <= r.cycle_time < hi],
                )
            )
        for label, group in rows:
            s = summarize(group)
            n = s["stops"]
            lines.append(
                f"| {label} | {n:,} | {_share(s['violating'], n)} | {_share(s['off_path'], n)} "
                f"| {s['off_path_certified']:,} | {s['off_path_unavoidable']:,} "
                f"| {s['off_path_status']:,} | {s['rebounds']:,} | {s['rebounds_certified']:,} "
                f"| {s['ratio_median']:.3f} "
                f"| {s['ratio_p95']:.3f} | {s['ratio_max']:.2f} |"
            )
        failures = [r for r in records if r.failure or r.off_path or r.rebound]
        if failures:
            lines += ["", "Stops over a limit, off the path or rebounding (first 40):", ""]
            lines += [
                "| stop | axes | cycle [ms] | usage | min abar/jbar | status | deviation [mrad] "
                "| worst ratio | certificate | steps (lb) |",
                "|---|---|---|---|---|---|---|---|---|---|",
            ]
            for r in failures[:40]:
                cert = r.certificate + (f" ({r.certificate_steps})" if r.certificate_steps else "")
                lines.append(
                    f"| {r.name} | {r.n_axes} | {1e3 * r.cycle_time:.2f} | {r.usage:.2f} "
                    f"| {r.min_ratio:.1f} | {r.status} | {1e3 * r.deviation:.3g} "
                    f"| {r.worst_ratio:.4f} | {cert or '-'} {r.reason} "
                    f"| {r.stop_steps} ({r.lower_bound}) |"
                )
        lines.append("")
    return "\n".join(lines)


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--programs", type=int, default=400, help="programs per half")
    parser.add_argument("--start", type=int, default=0, help="first seed")
    parser.add_argument("--half", choices=(*HALVES, "both"), default="both")
    parser.add_argument("--method", default="ali")
    parser.add_argument(
        "--ali-options", default=None, metavar="NAME=VALUE,...", help="AliOptions of ali"
    )
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--json", type=Path, default=None)
    parser.add_argument("--out", type=Path, default=OUT)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    options = parse_ali_options(args.ali_options)
    halves = HALVES if args.half == "both" else (args.half,)
    seeds = [
        seed
        for seed in range(args.start, args.start + 2 * args.programs)
        if half_of(seed) in halves
    ]
    started = time.perf_counter()
    records: list[StopRecord] = []
    with ProcessPoolExecutor(max_workers=args.workers) as pool:
        futures = [
            pool.submit(evaluate_program, seed, args.method, True, options) for seed in seeds
        ]
        for future in futures:
            records.extend(future.result())
    wall = time.perf_counter() - started
    command = "python -m benchmarks.space " + " ".join(argv if argv is not None else sys.argv[1:])
    groups = {half: [r for r in records if r.half == half] for half in halves}
    text = markdown(groups, command.strip(), args.method)
    text += f"\n{len(records):,} stops in {wall:.0f} s with {args.workers} processes.\n"
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(text)
    if args.json is not None:
        payload = {
            "command": command.strip(),
            "summary": {half: summarize(group) for half, group in groups.items()},
            "records": [asdict(r) for r in records],
        }
        args.json.write_text(json.dumps(payload, indent=1, default=float))
    for half, group in groups.items():
        print(half, json.dumps(summarize(group)))
    print(f"{len(records)} stops, {wall:.0f} s; report {args.out}")
    return 0
