"""``pathstop demo``: the paper's Section IV on a simulated KUKA KR 16-2, in one command.

Runs both experiments (:func:`~pathstop.scenarios.blended_lin` and
:func:`~pathstop.scenarios.sine_overlay`) with every method, prints a table, and with ``--out``
writes ``summary.json`` and the Figs. 5-8 analogues there.
"""

from __future__ import annotations

import argparse
import json
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from pathstop._validation import check_choice
from pathstop.kinematics import tcp_deviation
from pathstop.methods import METHODS
from pathstop.scenarios import Scenario, blended_lin, sine_overlay
from pathstop.simulate import StopResult, simulate_stop
from pathstop.speed_demo import run_separation, separation_metrics

__all__ = [
    "DEMO_METHODS",
    "FIGURES",
    "Experiment",
    "add_parser",
    "format_table",
    "run_demo",
    "run_experiment",
    "stop_metrics",
]

DEMO_METHODS = ("dpi", "ali-paper", "ali")
"""Methods the demo compares."""

FIGURES = {
    "fig5": "fig5_blend_tcp_path.png",
    "fig6": "fig6_sine_tcp_path.png",
    "fig7": "fig7_sine_ali_limits.png",
    "fig8": "fig8_sine_without_final_stop.png",
    "speed": "speed_and_separation.png",
}
"""File names of the figures written by :func:`run_demo`."""

Metrics = dict[str, float | int | str | bool]


@dataclass(frozen=True)
class Experiment:
    """One scenario stopped with several methods, at the scenario's trigger step.

    Attributes
    ----------
    scenario
        The desired trajectory and trigger.
    results
        Stop per method, with the final stop of Section II-B.
    without_final_stop
        Stop per method without it (``final_stop=False``).
    """

    scenario: Scenario
    results: dict[str, StopResult]
    without_final_stop: dict[str, StopResult]


def stop_metrics(scenario: Scenario, result: StopResult) -> Metrics:
    """Numbers of one stop, as written to ``summary.json``.

    Parameters
    ----------
    scenario
        The experiment the stop belongs to.
    result
        The stop.

    Returns
    -------
    dict
        ``status``; ``stop_steps`` (trigger to standstill) and ``stop_time_s`` [s];
        ``max_acc_ratio`` and ``max_jerk_ratio`` (largest ``|a|/abar``, ``|j|/jbar`` over all
        axes from the trigger on, backward differences); ``violating_steps`` and
        ``infeasible_steps`` (counts); ``max_joint_deviation`` [rad] (distance of the command
        to the polyline of the desired joint samples); ``max_tcp_deviation_mm`` and
        ``final_tcp_deviation_mm`` [mm] (distance of the commanded TCP to the polyline of the
        desired TCP samples, over the whole stop and at standstill); ``rebound``; ``trigger``.
    """
    report = result.check()
    tcp = tcp_deviation(scenario.robot, result.q[result.trigger :], scenario.q)
    return {
        "status": result.status.value,
        "stop_steps": result.stop_steps,
        "stop_time_s": result.stop_time,
        "max_acc_ratio": report.limits.max_acc_ratio,
        "max_jerk_ratio": report.limits.max_jerk_ratio,
        "violating_steps": int(report.limits.violating_steps.size),
        "infeasible_steps": result.infeasible_steps,
        "max_joint_deviation": report.max_path_deviation,
        "max_tcp_deviation_mm": 1e3 * float(tcp.max()),
        "final_tcp_deviation_mm": 1e3 * float(tcp[-1]),
        "rebound": report.rebound,
        "trigger": result.trigger,
    }


def run_experiment(scenario: Scenario, methods: Sequence[str] = DEMO_METHODS) -> Experiment:
    """Stop ``scenario`` at its trigger with each method, with and without the final stop."""
    for method in methods:
        check_choice(method, "method", tuple(METHODS))
    with_final = {
        method: simulate_stop(scenario.q, scenario.trigger, scenario.limits, method=method)
        for method in methods
    }
    without_final = {
        method: simulate_stop(
            scenario.q, scenario.trigger, scenario.limits, method=method, final_stop=False
        )
        for method in methods
    }
    return Experiment(scenario, with_final, without_final)


def _scenario_summary(scenario: Scenario) -> dict[str, Any]:
    use = scenario.desired_limit_use()
    return {
        "description": scenario.description,
        "n_samples": scenario.n_samples,
        "trigger": scenario.trigger,
        "trigger_time_s": scenario.trigger * scenario.cycle_time,
        "desired_max_acc_ratio": use.max_acc_ratio,
        "desired_max_jerk_ratio": use.max_jerk_ratio,
        "desired_acc_ratio_per_axis": use.acc_ratio.tolist(),
        "desired_jerk_ratio_per_axis": use.jerk_ratio.tolist(),
    }


def _write_figures(experiments: Mapping[str, Experiment], out: Path) -> dict[str, str]:
    from pathstop import plotting

    written: dict[str, str] = {}
    blend = experiments.get("blend")
    sine = experiments.get("sine")
    if blend is not None:
        written["fig5"] = str(
            plotting.plot_tcp_stop(
                blend.scenario,
                blend.results,
                out / FIGURES["fig5"],
                "Fig. 5 analogue: stop inside the blend of a vertical and a horizontal LIN "
                f"(KR 16-2, 1 m/s, trigger at sample {blend.scenario.trigger})",
            ).name
        )
    if sine is not None:
        written["fig6"] = str(
            plotting.plot_tcp_stop(
                sine.scenario,
                sine.results,
                out / FIGURES["fig6"],
                "Fig. 6 analogue: stop on a slope of a horizontal LIN overlaid with a vertical "
                f"sine (KR 16-2, 1 m/s, trigger at sample {sine.scenario.trigger})",
            ).name
        )
        ali = {m: r for m, r in sine.results.items() if m != "dpi"} or sine.results
        axes = plotting.most_restricted_axes(list(ali.values()))
        written["fig7"] = str(
            plotting.plot_normalised_limits(
                sine.scenario,
                ali,
                out / FIGURES["fig7"],
                "Fig. 7 analogue: normalised acceleration and jerk of the most restricted axes\n"
                "during the ALI stops of Fig. 6 (dots: the active constraint of the step)",
                axes_shown=axes,
            ).name
        )
        written["fig8"] = str(
            plotting.plot_normalised_limits(
                sine.scenario,
                sine.without_final_stop,
                out / FIGURES["fig8"],
                "Fig. 8 analogue: the stops of Fig. 6 without the final stop of Section II-B "
                "(final_stop=False)\ndashed: per-axis continuation that keeps the jerk limit "
                "after v = 0 (computed for the figure, not by the stopper)",
                show_velocity=True,
                axes_shown=axes,
            ).name
        )
    return written


def run_demo(
    out: Path | None = None,
    methods: Sequence[str] = DEMO_METHODS,
    figures: bool = True,
    scenarios: Mapping[str, Callable[[], Scenario]] | None = None,
) -> dict[str, Any]:
    """Run the experiments and return (and, with ``out``, write) the summary.

    Parameters
    ----------
    out
        Folder for ``summary.json`` and the figures; ``None`` writes nothing.
    methods
        Methods to compare; default ``dpi``, ``ali-paper``, ``ali``.
    figures
        Write the figures into ``out`` (needs the ``plot`` extra).
    scenarios
        Factories per experiment name; default ``{"blend": blended_lin, "sine":
        sine_overlay}`` with their defaults. Figures 5 and 6-8 are drawn for the names
        ``"blend"`` and ``"sine"``.

    Returns
    -------
    dict
        ``{"experiments": {name: {method: metrics}}, "without_final_stop": {...},
        "scenarios": {name: {...}}, "limits": {...}, "speed_and_separation": {...},
        "figures": {...}, "runtime_s": ...}`` with the metrics of :func:`stop_metrics` and,
        for the speed-and-separation scenario of :mod:`pathstop.speed_demo`, those of
        :func:`~pathstop.speed_demo.separation_metrics`.
    """
    started = time.perf_counter()
    factories = scenarios if scenarios is not None else {"blend": blended_lin, "sine": sine_overlay}
    experiments = {name: run_experiment(make(), methods) for name, make in factories.items()}
    summary: dict[str, Any] = {
        "experiments": {
            name: {m: stop_metrics(e.scenario, r) for m, r in e.results.items()}
            for name, e in experiments.items()
        },
        "without_final_stop": {
            name: {m: stop_metrics(e.scenario, r) for m, r in e.without_final_stop.items()}
            for name, e in experiments.items()
        },
        "scenarios": {name: _scenario_summary(e.scenario) for name, e in experiments.items()},
    }
    first = next(iter(experiments.values()), None)
    if first is not None:
        limits = first.scenario.limits
        summary["limits"] = {
            "max_acceleration_rad_s2": limits.max_acceleration.tolist(),
            "max_jerk_rad_s3": limits.max_jerk.tolist(),
            "cycle_time_s": limits.cycle_time,
        }
    separation = run_separation()
    summary["speed_and_separation"] = {
        "events": [list(event) for event in separation.events],
        "methods": separation_metrics(separation),
    }
    summary["figures"] = {}
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
        if figures:
            summary["figures"] = _write_figures(experiments, out)
            from pathstop.plotting import plot_speed_override

            summary["figures"]["speed"] = plot_speed_override(
                separation, out / FIGURES["speed"]
            ).name
    summary["runtime_s"] = time.perf_counter() - started
    if out is not None:
        (out / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    return summary


def format_table(summary: Mapping[str, Any]) -> str:
    """The summary of :func:`run_demo` as a plain-text table."""
    header = (
        f"{'experiment':<10} {'method':<10} {'final stop':<10} {'status':<11} {'steps':>5} "
        f"{'acc/abar':>9} {'jerk/jbar':>10} {'joint dev':>10} {'TCP max':>9} "
        f"{'TCP end':>9} {'rebound':>7}"
    )
    units = (
        f"{'':<10} {'':<10} {'':<10} {'':<11} {'':>5} {'[-]':>9} {'[-]':>10} {'[rad]':>10} "
        f"{'[mm]':>9} {'[mm]':>9} {'':>7}"
    )
    lines = [header, units]
    for key, final in (("experiments", "yes"), ("without_final_stop", "no")):
        for name, per_method in summary.get(key, {}).items():
            for method, row in per_method.items():
                lines.append(
                    f"{name:<10} {method:<10} {final:<10} {row['status']!s:<11} "
                    f"{row['stop_steps']:>5} {row['max_acc_ratio']:>9.3g} "
                    f"{row['max_jerk_ratio']:>10.3g} {row['max_joint_deviation']:>10.2e} "
                    f"{row['max_tcp_deviation_mm']:>9.4f} {row['final_tcp_deviation_mm']:>9.4f} "
                    f"{row['rebound']!s:>7}"
                )
    separation = summary.get("speed_and_separation")
    if separation is not None:
        events = ", ".join(f"{fraction:.0%} at {k}" for k, fraction in separation["events"])
        lines.append(f"speed and separation (blend, {events}):")
        lines.append(
            f"  {'method':<13} {'acc/abar':>9} {'jerk/jbar':>10} {'TCP max':>9} "
            f"{'cycles to each target':>22} {'program end':>11}"
        )
        for method, row in separation["methods"].items():
            cycles = " ".join("-" if c is None else str(c) for c in row["cycles_to_targets"])
            lines.append(
                f"  {method:<13} {row['max_acc_ratio']:>9.3g} {row['max_jerk_ratio']:>10.3g} "
                f"{row['max_tcp_deviation_mm']:>7.4f}mm {cycles:>22} "
                f"{'yes' if row['ends_at_program_end'] else 'no':>11}"
            )
    for name, info in summary.get("scenarios", {}).items():
        lines.append(
            f"{name}: {info['description']}; desired trajectory uses at most "
            f"{info['desired_max_acc_ratio']:.3f} of abar and {info['desired_max_jerk_ratio']:.3f}"
            " of jbar"
        )
    return "\n".join(lines)


def _run(args: argparse.Namespace) -> int:
    out = Path(args.out) if args.out else None
    summary = run_demo(out, methods=tuple(args.methods), figures=not args.no_figures)
    print("Paper experiments on a simulated KUKA KR 16-2 (default limits of the data file, 250 Hz)")
    print(format_table(summary))
    if out is not None:
        written = ", ".join(summary["figures"].values()) or "no figures"
        print(f"wrote {out / 'summary.json'} and {written} in {summary['runtime_s']:.1f} s")
    return 0


def add_parser(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Register ``pathstop demo``."""
    parser = subparsers.add_parser(
        "demo",
        help="run the paper's experiments (KR 16-2) with every method",
        description="Stop the paper's two KR 16-2 experiments with each method, print a table "
        "and, with --out, write summary.json and the Figs. 5-8 analogues.",
    )
    parser.add_argument("--out", default=None, help="folder for summary.json and the figures")
    parser.add_argument(
        "--methods",
        nargs="+",
        default=list(DEMO_METHODS),
        choices=list(METHODS),
        help="methods to compare (default: %(default)s)",
    )
    parser.add_argument(
        "--no-figures", action="store_true", help="write only summary.json (no matplotlib)"
    )
    parser.set_defaults(func=_run)
