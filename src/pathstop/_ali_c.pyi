"""Compiled core of the ``"ali"`` braking method: bit for bit :class:`pathstop.methods.ali.Ali`.

Built from ``_ali_c.c`` by ``setup.py`` where a C compiler exists; see
:mod:`pathstop.methods.ali.compiled`.
"""

from collections.abc import Sequence
from typing import Any

from pathstop.methods.base import StepLimits, StepOutcome
from pathstop.path import DesiredPath

class AliCore:
    """The state and step of the robust arc-length interpolation ``"ali"``."""

    def __init__(
        self,
        final_share: float,
        capacity_window: int,
        newton_steps: int,
        search_points: int,
        plan_jerk_factors: Sequence[float],
        plan_max_steps: int,
        replan_every: int,
        reach_margin: float,
        geometry_fractions: Sequence[float],
        join_share: float,
        reach_floor: float,
        arrival_credit: float,
        beyond_reserve: float,
        rescue_points: int,
        straight_tolerance: float,
        joint_newton_steps: int,
        rest_margin: float,
        plan_factors_skipped: int,
        line_share: float,
        line_newton_steps: int,
        line_alignment: float,
        rescue_halvings: int,
        viable_depth: int,
        viable_margin: float,
        wide_search: bool,
        viable_cubic_depth: int,
        straight_reach_floor: float,
        straight_arrival_credit: float,
        line_samples_after: int,
        line_stop_at_rest: bool,
        rest_line_share: float,
        joint_final_share: float,
        rest_stop_share: float,
        rest_stop_recheck: bool,
        rest_newton_steps: int,
        rest_onset_ramp: bool,
        joint_range_newton_steps: int,
        joint_straight_share: float,
        program_share: float | None,
        recoverable: bool = True,
    ) -> None: ...
    def step(
        self,
        path: DesiredPath,
        q1: list[float],
        v1: list[float],
        a1: list[float],
        s_prev: float,
        limits: StepLimits,
    ) -> StepOutcome:
        """Compute braking step ``k = path.newest`` as :meth:`pathstop.methods.ali.Ali.step`."""
    def step_from_history(
        self,
        path: DesiredPath,
        q1: list[float],
        q2: list[float],
        q3: list[float],
        s_prev: float,
        limits: StepLimits,
    ) -> StepOutcome:
        """:meth:`step` with ``v1 = q1 - q2`` and ``a1 = v1 - (q2 - q3)`` computed in C."""
    def reset(self) -> None:
        """Forget the path parameter history, the look-ahead plan and cached segments."""
    def start_from(self, s1: float, s2: float, s3: float) -> None:
        """Start the stop from ``s`` of the last three commands, newest first [samples]."""
    def before_revision(self, path: DesiredPath) -> None:
        """Keep the path as it is before a revision, to blend from it onto the corrected one."""

def segment(
    path: DesiredPath, m: int
) -> tuple[list[float], list[float], list[float], list[float], list[float], list[float]]:
    """:func:`pathstop.curve.segment` as the compiled core computes it."""

def reduced_acceleration_limit(v_prev: float, a_prev: float, abar: float, jbar: float) -> float:
    """:func:`pathstop.final_stop.reduced_acceleration_limit` as the compiled core computes it."""

def axis_stop_velocities(
    v1: Sequence[float], a1: Sequence[float], acc: Sequence[float], jerk: Sequence[float]
) -> list[float]:
    """:func:`pathstop.methods.axis_stop.axis_stop_velocities` as computed here."""

def desired_ratio(
    samples: list[list[float]], abar: list[float], jbar: list[float], vbar: list[float] | None
) -> float:
    """:func:`pathstop.stopper.desired_ratio` as computed here."""

def desired_shares(
    samples: list[list[float]], abar: list[float], jbar: list[float]
) -> tuple[float, float]:
    """:func:`pathstop.stopper.desired_shares` as computed here."""

def path_distance(
    q: list[float],
    samples: list[list[float]],
    offset: int,
    end: int,
    s: float,
    tolerance: float,
    near: int,
) -> tuple[float, int]:
    """:func:`pathstop.stopper.path_distance` as computed here."""

def plain_sample(q_d_k: Any, n: int) -> list[float] | None:
    """``q_d_k.tolist()`` for a finite native-float64 array of shape ``(n,)``, else ``None``."""
