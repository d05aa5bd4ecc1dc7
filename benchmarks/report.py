"""Aggregate the per-stop records into the tables of RESULTS.md, results.json and two plots."""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Callable, Iterable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from benchmarks.evaluate import off_the_curve

Record = dict[str, Any]


def _stats(values: Iterable[float]) -> dict[str, float | None]:
    array = np.asarray([v for v in values if v is not None], dtype=float)
    if array.size == 0:
        return {"median": None, "p95": None, "max": None, "min": None}
    return {
        "median": float(np.median(array)),
        "p95": float(np.percentile(array, 95)),
        "max": float(array.max()),
        "min": float(array.min()),
    }


def summarize(records: Sequence[Record]) -> dict[str, Any]:
    """The numbers of one method on one set of stops."""
    with_bound = [r for r in records if r["lower_bound"] > 0]
    tcp = [r["tcp_deviation"] for r in records if r["tcp_deviation"] is not None]
    return {
        "stops": len(records),
        "status": dict(Counter(r["status"] for r in records)),
        "violating_stops": sum(1 for r in records if r["violating_steps"] > 0),
        "violating_steps": sum(r["violating_steps"] for r in records),
        "worst_ratio": max((r["worst_ratio"] for r in records), default=math.nan),
        "worst_acc_ratio": max((r["acc_ratio"] for r in records), default=math.nan),
        "worst_jerk_ratio": max((r["jerk_ratio"] for r in records), default=math.nan),
        "infeasible_steps": sum(r["infeasible_steps"] for r in records),
        "rebounds": sum(1 for r in records if r["rebound"]),
        "joint_deviation_mrad": _stats(1e3 * r["joint_deviation"] for r in records),
        "tcp_deviation_mm": _stats(1e3 * v for v in tcp),
        "tcp_stops": len(tcp),
        "stop_steps": _stats(r["stop_steps"] for r in records),
        "stop_time_ratio": _stats(r["stop_steps"] / r["lower_bound"] for r in with_bound),
        "ratio_stops": len(with_bound),
        "joint_distance_mrad": _stats(1e3 * r["joint_distance"] for r in records),
        "off_curve_stops": sum(
            1
            for r in records
            if r["curve_gap"] is not None and off_the_curve(r["joint_deviation"], r["curve_gap"])
        ),
        "curve_gap_mrad": _stats(
            1e3 * r["curve_gap"] for r in records if r["curve_gap"] is not None
        ),
        "tcp_distance_mm": _stats(
            1e3 * r["tcp_distance"] for r in records if r["tcp_distance"] is not None
        ),
    }


def group(records: Sequence[Record], key: Callable[[Record], Any]) -> dict[Any, list[Record]]:
    groups: dict[Any, list[Record]] = {}
    for record in records:
        groups.setdefault(key(record), []).append(record)
    return groups


# ------------------------------------------------------------------------------------------------
# markdown


def fmt(value: Any, digits: int = 3) -> str:
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return "–"
    if isinstance(value, (int, np.integer)):
        return f"{int(value):,}"
    value = float(value)
    if value == 0.0:
        return "0"
    magnitude = abs(value)
    if magnitude >= 1e4 or magnitude < 10**-(digits):
        return f"{value:.{max(digits - 1, 1)}e}"
    return f"{value:.{digits}g}" if magnitude < 1 else f"{value:.{digits}g}"


def table(header: Sequence[str], rows: Iterable[Sequence[Any]]) -> list[str]:
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    for row in rows:
        lines.append("| " + " | ".join(str(cell) for cell in row) + " |")
    return lines


def write_report(lines: Sequence[str], out: Path) -> str:
    """Write a Markdown report of ``lines`` to ``out`` (making its folder), print it, return it."""
    text = "\n".join(lines) + "\n"
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(text)
    print(text)
    return text


def _status_text(status: dict[str, int]) -> str:
    order = ("stopped", "off_path", "infeasible", "path_end", "not_stopped")
    return ", ".join(f"{name} {status[name]}" for name in order if status.get(name))


def main_table(summaries: dict[str, dict[str, Any]]) -> list[str]:
    header = [
        "method",
        "stops",
        "violating stops",
        "worst a/ā",
        "worst j/j̄",
        "joint dev. p95 / max [mrad]",
        "TCP dev. p95 / max [mm]",
        "stop-time ratio median / p95 / max",
        "stop steps median / max",
        "stop distance median / p95 [mrad]",
        "status",
    ]
    rows = []
    for method, s in summaries.items():
        jd, td, ratio = s["joint_deviation_mrad"], s["tcp_deviation_mm"], s["stop_time_ratio"]
        rows.append(
            [
                f"`{method}`",
                fmt(s["stops"]),
                f"{fmt(s['violating_stops'])} ({100.0 * s['violating_stops'] / s['stops']:.1f} %)",
                fmt(s["worst_acc_ratio"]),
                fmt(s["worst_jerk_ratio"]),
                f"{fmt(jd['p95'])} / {fmt(jd['max'])}",
                f"{fmt(td['p95'])} / {fmt(td['max'])}",
                f"{fmt(ratio['median'])} / {fmt(ratio['p95'])} / {fmt(ratio['max'])}",
                f"{fmt(s['stop_steps']['median'])} / {fmt(s['stop_steps']['max'])}",
                f"{fmt(s['joint_distance_mrad']['median'])} / "
                f"{fmt(s['joint_distance_mrad']['p95'])}",
                _status_text(s["status"]),
            ]
        )
    return table(header, rows)


def family_table(
    by_family: dict[str, dict[str, dict[str, Any]]], methods: Sequence[str]
) -> list[str]:
    header = ["family", "quantity", *[f"`{m}`" for m in methods]]
    rows = []
    for family, summaries in by_family.items():
        quantities: list[tuple[str, Callable[[dict[str, Any]], str]]] = [
            ("violating stops", lambda s: f"{s['violating_stops']}/{s['stops']}"),
            ("worst ratio", lambda s: fmt(s["worst_ratio"])),
            ("joint dev. max [mrad]", lambda s: fmt(s["joint_deviation_mrad"]["max"])),
            ("stop-time ratio median", lambda s: fmt(s["stop_time_ratio"]["median"])),
            ("stop-time ratio p95", lambda s: fmt(s["stop_time_ratio"]["p95"])),
        ]
        for label, get in quantities:
            rows.append([family, label, *[get(summaries[m]) for m in methods if m in summaries]])
    return table(header, rows)


def first_measure_table(summaries: dict[str, dict[str, Any]], methods: Sequence[str]) -> list[str]:
    header = [
        "method",
        "stops",
        "violating stops",
        "violating steps",
        "worst ratio (a / j)",
        "infeasible steps (sum)",
        "joint dev. median / p95 / max [mrad]",
        "TCP dev. median / p95 / max [mm]",
    ]
    rows = []
    for method in methods:
        s = summaries[method]
        jd, td = s["joint_deviation_mrad"], s["tcp_deviation_mm"]
        rows.append(
            [
                f"`{method}`",
                fmt(s["stops"]),
                fmt(s["violating_stops"]),
                fmt(s["violating_steps"]),
                f"{fmt(s['worst_ratio'])} ({fmt(s['worst_acc_ratio'])} / "
                f"{fmt(s['worst_jerk_ratio'])})",
                fmt(s["infeasible_steps"]),
                f"{fmt(jd['median'])} / {fmt(jd['p95'])} / {fmt(jd['max'])}",
                f"{fmt(td['median'])} / {fmt(td['p95'])} / {fmt(td['max'])}",
            ]
        )
    return table(header, rows)


def timing_table(timing: dict[str, dict[str, Any]]) -> list[str]:
    header = ["method (6 axes)", "steps timed", "p50 [µs]", "p99 [µs]", "max [µs]", "mean [µs]"]
    rows = [
        [
            f"`{label}`",
            fmt(t["steps"]),
            f"{t['p50_us']:.2f}",
            f"{t['p99_us']:.2f}",
            f"{t['max_us']:.1f}",
            f"{t['mean_us']:.2f}",
        ]
        for label, t in timing.items()
    ]
    return table(header, rows)


def scenario_table(records: Sequence[Record], methods: Sequence[str]) -> list[str]:
    header = [
        "stop",
        "method",
        "status",
        "stop steps (bound)",
        "worst a/ā, j/j̄",
        "joint dev. [mrad]",
        "TCP dev. [mm]",
        "distance [mrad]",
    ]
    rows = []
    for record in records:
        if record["method"] not in methods:
            continue
        rows.append(
            [
                record["case"],
                f"`{record['method']}`",
                record["status"],
                f"{record['stop_steps']} ({record['lower_bound']})",
                f"{fmt(record['acc_ratio'])}, {fmt(record['jerk_ratio'])}",
                fmt(1e3 * record["joint_deviation"]),
                fmt(None if record["tcp_deviation"] is None else 1e3 * record["tcp_deviation"]),
                fmt(1e3 * record["joint_distance"]),
            ]
        )
    return table(header, rows)


# ------------------------------------------------------------------------------------------------
# plots


_STYLES = {
    "ali": {"lw": 3.0, "ls": "-"},
    "ali-paper": {"lw": 1.5, "ls": "--"},
    "dpi": {"lw": 1.8, "ls": "-"},
    "classic": {"lw": 1.5, "ls": "-."},
    "time-scaling": {"lw": 1.5, "ls": (0, (3, 1, 1, 1))},
    "ruckig-per-axis": {"lw": 3.0, "ls": "-", "alpha": 0.6},
    "ruckig-sync": {"lw": 1.5, "ls": ":"},
}


def plots(records: Sequence[Record], methods: Sequence[str], out: Path) -> list[str]:
    """Two PNGs: stop-time ratio and path deviation per method (ECDF). Returns file names.

    Methods whose curves coincide (``ali`` and ``ali-paper`` while they are the same method)
    are drawn with different line widths and styles so that both stay visible.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    by_method = group(records, lambda r: r["method"])
    names = []

    fig, ax = plt.subplots(figsize=(7.5, 4.5))
    for method in methods:
        rs = by_method.get(method, [])
        ratio = np.sort([r["stop_steps"] / r["lower_bound"] for r in rs if r["lower_bound"] > 0])
        if ratio.size:
            fraction = np.arange(1, ratio.size + 1) / ratio.size
            ax.step(ratio, fraction, where="post", label=method, **_STYLES.get(method, {}))
    ax.set_xscale("log")
    ax.axvline(1.0, color="grey", lw=0.8, ls="--")
    ax.set_xlabel("stop steps / per-axis lower bound")
    ax.set_ylabel("fraction of stops")
    ax.set_title("Stop-time ratio (corpus and scenarios)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(out / "stop_time_ratio.png", dpi=110)
    plt.close(fig)
    names.append("stop_time_ratio.png")

    has_tcp = any(r["tcp_deviation"] is not None for r in records)
    fig, axes = plt.subplots(1, 2 if has_tcp else 1, figsize=(11 if has_tcp else 7.5, 4.5))
    axes = np.atleast_1d(axes)
    floor = 1e-9
    panels = [("joint_deviation", 1e3, "max joint-space deviation per stop [mrad]")]
    if has_tcp:
        panels.append(("tcp_deviation", 1e3, "max TCP deviation per stop [mm]"))
    for ax, (field, scale, label) in zip(axes, panels):
        for method in methods:
            values = [r[field] for r in by_method.get(method, []) if r[field] is not None]
            if not values:
                continue
            dev = np.sort(np.maximum(scale * np.asarray(values), floor))
            fraction = np.arange(1, dev.size + 1) / dev.size
            ax.step(dev, fraction, where="post", label=method, **_STYLES.get(method, {}))
        ax.set_xscale("log")
        ax.set_xlabel(label + f" (values below {floor:g} drawn at {floor:g})")
        ax.set_ylabel("fraction of stops")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle("Path deviation (corpus and scenarios)")
    fig.tight_layout()
    fig.savefig(out / "path_deviation.png", dpi=110)
    plt.close(fig)
    names.append("path_deviation.png")
    return names
