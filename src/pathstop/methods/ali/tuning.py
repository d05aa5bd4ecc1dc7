"""The numerics of ``"ali"``: iteration counts, search resolutions and rounding shares.

These are not options: none states anything about the application, and each is set where the
method's result stops changing or where the rounding of float64 needs it. They live in one
frozen object so that the Python reference and the compiled core read the same values and the
ablation (``benchmarks/ablation.py``) can switch a stage off without patching code. Users set
:class:`~pathstop.methods.ali.options.AliOptions`.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["TUNING", "Tuning"]


@dataclass(frozen=True)
class Tuning:
    """Private constants of :class:`~pathstop.methods.ali.method.Ali`; see each field."""

    capacity_window: int = 1
    """Steps over which the smallest upward jerk capacity along the path is taken for the final
    approach (1: the capacity of this step alone; stage 3b keeps the braking recoverable where
    the capacity falls)."""
    newton_steps: int = 4
    """Newton steps on the linearised feasible range when the planned ``s`` fails the check."""
    search_points: int = 24
    """Points per side of the search that follows the Newton steps."""
    wide_search: bool = True
    """If neither side of that search finds a step within the limits, search again over all of
    ``[s(k-1), newest sample]``: where the desired slows down, the only steps within the limits
    may lie well ahead of a plan that brakes."""
    plan_jerk_factors: tuple[float, ...] = (1.0 / 0.9, 1.0, 0.6)
    """Jerks tried for a look-ahead plan, as multiples of the final approach's jerk, the hardest
    first (each plan is checked exactly, step by step; empty: no look-ahead plan)."""
    plan_factors_skipped: int = 0
    """While a checked plan exists, the first this many ``plan_jerk_factors`` are not tried:
    from a state that already has a plan they rarely give one, and each costs a plan's check."""
    plan_max_steps: int = 2000
    """Longest look-ahead plan simulated [steps]."""
    replan_every: int = 1
    """While a checked plan exists, a faster one is sought every this many steps."""
    reach_margin: float = 2.5
    """The rest of the stop is taken as this many times its estimated length when the geometry
    ahead is read: the estimate is that of a stop on a straight path."""
    reach_floor: float = 1.0
    """Steps added to that estimate."""
    straight_reach_floor: float = 2.0
    """``reach_floor`` where the received path was straight at the trigger: a straight path may
    turn back along itself within a few samples of it."""
    straight_arrival_credit: float = 0.0
    """``AliOptions.arrival_credit`` there: the credit counts on samples that carry the path on,
    which a path that turns back along itself does not."""
    geometry_fractions: tuple[float, ...] = (0.5, 1.0)
    """Points of the rest of the stop (fractions of its length) where the geometry is read."""
    rescue_points: int = 12
    """Less braking steps tried when the chosen one leaves no feasible next step."""
    rescue_halvings: int = 8
    """If none of the ``rescue_points`` does, steps braking less by ``2**-j`` of the same
    interval are tried, ``j`` from ``ceil(log2(rescue_points))`` to this: the feasible corridor
    of a path whose axes run near their limits can be narrower than the points' spacing."""
    cubic_depth: int | None = None
    """Steps the viability check also takes on the path continued by the cubic through the last
    four samples (a desired whose jerk holds is predicted exactly by it, one whose jerk changes
    by the quadratic); ``None``: as many as on the quadratic, ``AliOptions.viable_depth``."""
    joint_final_share: float = 0.99
    """Share of each axis' jerk limit that the per-axis final approach on straight paths plans
    with, from a bend ahead of ``s`` on or where the desired comes to rest within the stop; the
    rest absorbs the mismatch between the axes' own stops and the curve's timing."""
    joint_straight_share: float = 0.9999
    """That share while the received curve ahead of ``s`` is one line and the desired does not
    come to rest: a line's per-axis stop needs all but the rounding of the jerk to be the
    per-axis time-optimal stop."""
    rest_margin: float = 1.0
    """A straight path whose desired comes to rest within this many times the samples a per-axis
    stop passes counts as one whose desired comes to rest within the stop (it may turn back)."""
    rest_stop_share: float = 1.0
    """Where the desired comes to rest within the stop, the per-axis final approach still runs
    once each axis' own stop ends within this share of the least distance the desired needs
    before it can turn back (braking with its whole jerk from its velocity and acceleration at
    the newest sample). 0: never."""
    rest_onset_ramp: bool = True
    """Where that test fails, whether the per-axis approach still runs a step in which each
    axis builds up (or holds) its deceleration and could still stop before that point: such a
    step brakes only harder and sooner than the approach in ``s``."""
    rest_stop_recheck: bool = True
    """Whether that test is made again at each later step, not only at the first: a desired
    that keeps moving forward moves that point ahead."""
    joint_newton_steps: int = 1
    """Linearisations of the per-axis approach again where it put ``s``: the desired timing may
    slow within the step."""
    rest_newton_steps: int = 4
    """``joint_newton_steps`` where the desired comes to rest within the stop, where its timing
    slows most within a step."""
    joint_range_newton_steps: int = 4
    """Linearisations of the feasible range again where the per-axis approach put ``s``: the
    range linearised at the zero-jerk continuation alone cuts the approach's jerk at its onset."""
    line_share: float = 0.999999
    """Share of each axis' jerk limit that the exact line stop plans with: all but the rounding
    (with the whole limit the step that holds a stop needs about 1e-7 more). 0: no exact line
    stop."""
    rest_line_share: float = 0.9999
    """``line_share`` where the desired comes to rest within the stop: the stop ends next to
    where the desired rests, and the curve's timing there needs more margin."""
    line_newton_steps: int = 4
    """Newton steps of the exact line stop, for its ``s`` and for the feasible range there."""
    line_alignment: float = 1e-6
    """Largest component of the command's velocity and acceleration across the line, relative to
    the one along it, for which the exact line stop is taken."""
    line_samples_after: int = 0
    """Samples that must be received, and on the line, after the one the exact line stop ends
    before (the curve up to a received sample never changes)."""
    recoverable: bool = True
    """Whether stage 3b runs (:mod:`pathstop.methods.ali.recoverable`): each braking step leaves
    a state from which the braking can be held or eased off on every continuation within the
    program's share of the limits."""
    line_stop_at_rest: bool = True
    """Whether the exact line stop also runs on a straight path whose desired comes to rest
    within the stop, once it ends on received samples."""


TUNING = Tuning()
"""The constants every :class:`~pathstop.methods.ali.method.Ali` runs with."""
