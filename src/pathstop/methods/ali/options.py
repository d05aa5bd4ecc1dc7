"""The options of ``"ali"`` a user sets: what a stop may assume, and how much margin it keeps.

Every field is a statement about the application (how the desired trajectory behaves beyond
the newest sample, whether its stream goes on during a stop, how straight a line is) or a
trade of stopping time against margin. The numerics of the method (iteration counts, search
resolutions, rounding shares) are private constants of :mod:`pathstop.methods.ali.tuning`.
Measured effects: ``docs/robust-ali.md``, sections "Options" and "Ablation", from
``python -m benchmarks.ablation``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

from pathstop.errors import InvalidInputError

__all__ = ["AliOptions", "MAX_VIABLE_DEPTH"]

MAX_VIABLE_DEPTH = 64
"""The deepest :attr:`AliOptions.viable_depth` (the compiled core keeps its predicted samples
on the stack)."""


@dataclass(frozen=True)
class AliOptions:
    """Options of the ``"ali"`` method; the defaults suit desired trajectories within the limits.

    Pass as ``Stopper(limits, method="ali", options=AliOptions(...))``, or as ``options=`` to
    :func:`~pathstop.simulate_stop` and :func:`~pathstop.stop_map`. Every field is checked when
    the object is made; a bad value raises :class:`~pathstop.InvalidInputError` naming it.

    Attributes
    ----------
    final_share
        Share of the jerk capacity along the path that the final approach to standstill plans
        with (Section II-B in the path parameter), ``0 < final_share <= 1``. The rest absorbs
        the change of that capacity from step to step where the path bends. Lower: more stops
        on the path where the capacity falls quickly, longer stops.
    beyond_reserve
        How steeply the path beyond the newest sample may bend, as a multiple of ``A (d + 1)``,
        the most a desired trajectory within the acceleration limit ``A`` can steepen its curve
        over ``d`` samples, ``>= 0`` (``inf``: bounded by its jerk limit alone). A desired that
        uses little of its limits needs less; lower values give faster stops and more stops
        that leave the path where the unreceived path turns.
    arrival_credit
        Share of the stop's estimated steps credited, as samples, to the path not yet received
        when the final approach is planned, ``0 <= arrival_credit <= 1``: they arrive while the
        robot brakes towards them. Set 0 where the desired stream stops at the trigger (the
        interpolator halts with the stop); higher values give faster stops that count on the
        stream going on.
    viable_depth
        Steps checked after each braking step before it is taken, on the received path continued
        by its quadratic and its cubic extrapolation, ``1 <= viable_depth <= 64``
        (:data:`MAX_VIABLE_DEPTH`). A step after which these steps cannot keep the limits is
        replaced by one that brakes less. Deeper: fewer dead ends on paths whose axes change
        acceleration slowly, more computation per step.
    viable_margin
        Share of each limit kept free in the steps that check looks ahead,
        ``0 <= viable_margin < 1``: the samples it predicts are not the ones that arrive, so a
        step keeps clear of the edge of a narrow feasible corridor.
    straight_tolerance
        Largest distance of the received curve from a line at the trigger, relative to its chord
        per sample, for which the path counts as straight [-]. On a straight path the axes
        decouple exactly and each stops on its own (the per-axis time-optimal stop). Negative:
        never; then straight stops plan in the path parameter and take about 2 % longer.
    join_share
        Share of each axis' limits that the join onto a corrected path (a revision of samples
        already received) may use by itself, ``0 < join_share <= 1``; the rest stays for the
        braking along the path.
    program_share
        The largest share of each axis' acceleration and jerk limits the desired trajectory
        may use, ``0 < program_share < 1``, or ``None``: the largest share its received
        samples have used (:attr:`~pathstop.Stopper.desired_share`). The share the method
        assumes is never below the one seen. Every step brakes no harder than a state from which the
        braking can be held to standstill or eased off on the received path and on every
        continuation beyond the newest sample that keeps within that share
        (:mod:`pathstop.methods.ali.recoverable`): stops stay on paths whose axes change
        their acceleration slowly and whose bends arrive late, and take longer, the more so
        the nearer the share is to 1. A program that starts slowly and later drives its axes
        harder is stopped as its received part allows; its planner's share (0.9 where it
        scales motions to 90 % of the limits) makes the stop hold for what comes. A change of
        speed (:meth:`~pathstop.Stopper.set_speed`) bounds the path beyond the newest sample
        by the same share, from the first sample on where it is stated.
    """

    final_share: float = 0.9
    beyond_reserve: float = 3.0
    arrival_credit: float = 0.5
    viable_depth: int = 4
    viable_margin: float = 0.03
    straight_tolerance: float = 1e-9
    join_share: float = 0.25
    program_share: float | None = None

    def __post_init__(self) -> None:
        for field in fields(self):
            value = getattr(self, field.name)
            if value is None and field.name == "program_share":
                continue
            wanted = int if field.type in (int, "int") else float
            if wanted is int:
                ok = type(value) is int
            else:
                ok = isinstance(value, (int, float)) and not isinstance(value, bool)
                ok = ok and not math.isnan(value)
            if not ok:
                raise InvalidInputError(
                    f"AliOptions.{field.name} must be a {'integer' if wanted is int else 'number'}"
                    f", got {value!r}"
                )
        _check_range("final_share", self.final_share, 0.0, 1.0, low_open=True)
        _check_range("beyond_reserve", self.beyond_reserve, 0.0, math.inf)
        _check_range("arrival_credit", self.arrival_credit, 0.0, 1.0)
        _check_range("viable_depth", self.viable_depth, 1, MAX_VIABLE_DEPTH)
        _check_range("viable_margin", self.viable_margin, 0.0, 1.0, high_open=True)
        if math.isinf(self.straight_tolerance) and self.straight_tolerance > 0:
            raise InvalidInputError(
                f"AliOptions.straight_tolerance must be finite or negative, got "
                f"{self.straight_tolerance!r}"
            )
        _check_range("join_share", self.join_share, 0.0, 1.0, low_open=True)
        if self.program_share is not None:
            _check_range(
                "program_share", self.program_share, 0.0, 1.0, low_open=True, high_open=True
            )


def _check_range(
    name: str,
    value: float,
    low: float,
    high: float,
    low_open: bool = False,
    high_open: bool = False,
) -> None:
    """Raise :class:`InvalidInputError` unless ``low <= value <= high`` (open ends as told)."""
    below = value <= low if low_open else value < low
    above = value >= high if high_open else value > high
    if below or above:
        interval = f"{'(' if low_open else '['}{low}, {high}{')' if high_open else ']'}"
        raise InvalidInputError(f"AliOptions.{name} must lie in {interval}, got {value!r}")
