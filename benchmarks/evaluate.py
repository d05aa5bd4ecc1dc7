"""Run every method and baseline on a case and measure the stop with the project's definitions.

Limits: :func:`pathstop.check_limits` from the trigger on (backward differences, tolerance
1e-6). Path deviation: the distance of every commanded position from the trigger on to the
polyline through the desired samples, exactly as :func:`pathstop.path_deviation` defines it,
computed for all rows at once (:func:`polyline_distance`, tested against it).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

import pathstop
from benchmarks.cases import BenchCase
from pathstop.baselines import BASELINES, simulate_baseline
from pathstop.path import DesiredPath

PATHSTOP_METHODS = ("ali", "ali-paper", "dpi")
_CHUNK_ELEMENTS = 4_000_000


def available_methods(with_ruckig: bool) -> tuple[str, ...]:
    baselines = BASELINES if with_ruckig else tuple(b for b in BASELINES if "ruckig" not in b)
    return PATHSTOP_METHODS + baselines


def polyline_distance(points: np.ndarray, polyline: np.ndarray) -> np.ndarray:
    """Distance of each row of ``points`` (M, n) to the polyline through ``polyline`` (N, n)."""
    points = np.asarray(points, dtype=float)
    polyline = np.asarray(polyline, dtype=float)
    if polyline.shape[0] == 1:
        return np.asarray(np.linalg.norm(points - polyline[0], axis=1))
    start = polyline[:-1]
    seg = polyline[1:] - start
    length2 = np.einsum("ij,ij->i", seg, seg)
    safe = np.where(length2 > 0.0, length2, 1.0)
    rows = max(1, _CHUNK_ELEMENTS // max(1, seg.size))
    result = np.empty(points.shape[0])
    for begin in range(0, points.shape[0], rows):
        chunk = points[begin : begin + rows]
        rel = chunk[:, None, :] - start[None, :, :]
        t = np.where(length2 > 0.0, np.einsum("mij,ij->mi", rel, seg) / safe, 0.0)
        t = np.clip(t, 0.0, 1.0)
        dist = rel - t[:, :, None] * seg[None, :, :]
        result[begin : begin + rows] = np.sqrt(np.einsum("mij,mij->mi", dist, dist).min(axis=1))
    return result


_CURVE_POINTS = np.linspace(0.0, 1.0, 33)
_POWERS = _CURVE_POINTS[:, None] ** np.arange(6)[None, :]


def desired_path(q_desired: np.ndarray, extra: int = 4) -> DesiredPath:
    """The samples as a :class:`DesiredPath`, with the hold after the last one that
    ``simulate_stop`` applies (``extra`` copies of it)."""
    path = DesiredPath(q_desired.shape[1])
    rows = q_desired.tolist()
    for row in rows + [rows[-1]] * extra:
        path.append(row)
    return path


def curve_chord_gap(path: DesiredPath, s_start: float, s_end: float) -> float:
    """How far the causal C2 curve of ``ali`` (:mod:`pathstop.curve`) strays from the chords.

    The largest distance, over the segments ``floor(s_start) .. floor(s_end)``, between the
    curve (33 points per segment) and the straight segment joining the same two samples. A
    command on the curve is no farther than this from the sample polyline (up to the grid).
    """
    from pathstop.curve import segment

    gap = 0.0
    last = min(int(np.floor(s_end)), path.newest - 1)
    for m in range(int(np.floor(s_start)), last + 1):
        coefficients = np.asarray(segment(path, m))  # (6, n_axes)
        points = _POWERS @ coefficients
        chord = np.array([path.sample(m), path.sample(m + 1)])
        gap = max(gap, float(polyline_distance(points, chord).max()))
    return gap


def off_the_curve(deviation: float, curve_gap: float) -> bool:
    """The benchmark's criterion for a stop off the path.

    ``deviation`` is the largest distance of a command from the sample polyline, ``curve_gap``
    the largest distance of the C2 curve from its chords over the travelled segments
    (:func:`curve_chord_gap`); a stop on the curve is no farther than the gap (up to the grid of
    the gap and rounding: 1 % and 1e-12 rad).
    """
    return deviation > 1.01 * curve_gap + 1e-12


def run_stop(method: str, case: BenchCase) -> pathstop.StopResult:
    if method in PATHSTOP_METHODS:
        return pathstop.simulate_stop(case.q_desired, case.trigger, case.limits, method=method)
    return simulate_baseline(case.q_desired, case.trigger, case.limits, method)


def path_length(q: np.ndarray) -> float:
    return float(np.linalg.norm(np.diff(q, axis=0), axis=1).sum())


class Evaluator:
    """Evaluates cases, caching per trajectory what does not depend on the method."""

    def __init__(
        self,
        methods: Sequence[str],
        tcp: Callable[[np.ndarray], np.ndarray] | None,
    ) -> None:
        self.methods = tuple(methods)
        self.tcp = tcp
        self._tcp_cache: tuple[int, np.ndarray] | None = None

    def _desired_tcp(self, case: BenchCase) -> np.ndarray | None:
        if self.tcp is None or case.q_desired.shape[1] != 6:
            return None
        key = id(case.q_desired)
        if self._tcp_cache is None or self._tcp_cache[0] != key:
            self._tcp_cache = (key, self.tcp(case.q_desired))
        return self._tcp_cache[1]

    def evaluate(self, case: BenchCase) -> list[dict[str, Any]]:
        bound = pathstop.lower_bound_steps(case.q_desired, case.trigger, case.limits)
        desired_tcp = self._desired_tcp(case)
        records = []
        for method in self.methods:
            result = run_stop(method, case)
            records.append(self._record(method, case, result, bound, desired_tcp))
        return records

    def _record(
        self,
        method: str,
        case: BenchCase,
        result: pathstop.StopResult,
        bound: int,
        desired_tcp: np.ndarray | None,
    ) -> dict[str, Any]:
        trigger = case.trigger
        report = pathstop.check_limits(result.q, case.limits, start=trigger)
        braking = result.q[trigger:]
        joint_deviation = float(polyline_distance(braking, case.q_desired).max())
        travelled = result.q[trigger - 1 :]
        record: dict[str, Any] = {
            "case": case.name,
            "set": case.case_set,
            "family": case.family,
            "phase": case.parameters.get("phase", ""),
            "n_axes": int(case.q_desired.shape[1]),
            "method": method,
            "status": result.status.value,
            "stop_steps": int(result.stop_steps),
            "lower_bound": int(bound),
            "violating_steps": int(report.violating_steps.size),
            "acc_ratio": report.max_acc_ratio,
            "jerk_ratio": report.max_jerk_ratio,
            "worst_ratio": report.worst_ratio,
            "joint_deviation": joint_deviation,
            "joint_distance": path_length(travelled),
            "infeasible_steps": int(result.infeasible_steps),
            "rebound": bool(pathstop.has_rebound(result.q, start=trigger)),
            "tcp_deviation": None,
            "tcp_distance": None,
            "curve_gap": None,
        }
        if method == "ali":
            s_end = float(result.s[-1])
            record["curve_gap"] = curve_chord_gap(desired_path(case.q_desired), trigger - 1, s_end)
        if desired_tcp is not None and self.tcp is not None:
            tcp = self.tcp(travelled)
            record["tcp_deviation"] = float(polyline_distance(tcp[1:], desired_tcp).max())
            record["tcp_distance"] = path_length(tcp)
        return record
