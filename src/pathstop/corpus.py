"""A seeded stress corpus: desired joint trajectories with stop triggers, generated, not stored.

Every case is a desired trajectory ``q_desired`` of shape ``(N, n_axes)`` that starts and ends at
rest and itself satisfies its limits (checked with :func:`pathstop.check_limits`, including the
hold at its last sample that :func:`pathstop.simulate_stop` applies), together with one trigger
index. The same seed always gives the same cases, bit for bit.

Families
--------
``corner``
    A blended corner in joint space (2, 3 or 6 axes): a straight line in one direction, a
    smoothstep velocity blend into another direction 30-150 degrees away, a straight line on;
    several speeds and blend lengths. Triggers before, inside and after the blend.
``spline``
    A random smooth 6-axis motion: per axis a sum of three random sinusoids in velocity under a
    rest-to-rest window, each axis scaled so that its larger use of the acceleration or jerk
    limit is a chosen fraction in [0.5, 0.95]. In half of the trajectories the frequencies are
    also chosen so that acceleration and jerk both come close to that fraction.
``line``
    A rest-to-rest straight line in 1, 2, 3 or 6 axes, some axes not moving at all.
``reversal``
    3 or 6 axes: one axis reverses its direction (a smoothstep from +V to -V), one axis never
    moves, the others move on a line. Triggers shortly before the reversal, so that it happens
    during the stop, and elsewhere.

Every family also triggers three steps after the start and at very low speed (while speeding up
from rest and while slowing down to rest at the end). Limits are random per axis, with a ratio
``abar / jbar`` (the acceleration ramp time in steps) in [2, 20], and cycle times of 4, 2 and
1 ms.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass
from types import MappingProxyType

import numpy as np

from pathstop._validation import FloatArray, check_choice, check_index
from pathstop.checks import backward_differences, check_limits
from pathstop.errors import InvalidInputError
from pathstop.limits import Limits

__all__ = [
    "Case",
    "FAMILIES",
    "FAMILY_WEIGHTS",
    "corner_cases",
    "curved",
    "generate",
    "line_cases",
    "reversal_cases",
    "spline_cases",
    "straight_lines",
]

ParameterValue = float | int | str

FAMILY_WEIGHTS: Mapping[str, float] = MappingProxyType(
    {"corner": 0.4, "spline": 0.25, "line": 0.2, "reversal": 0.15}
)
"""Share of each family in :func:`generate` when all families are requested."""

FAMILIES: tuple[str, ...] = tuple(FAMILY_WEIGHTS)
"""Names of the families."""

MAX_LIMIT_USE = 0.95
"""Largest ratio of the desired acceleration (jerk) to its limit in any case."""

_CYCLE_TIMES = (0.004, 0.002, 0.001)
_CYCLE_TIME_WEIGHTS = (0.6, 0.2, 0.2)
_HOLD_ROWS = 3  # rows of the final hold checked with the trajectory


@dataclass(frozen=True, eq=False)
class Case:
    """One stop of the corpus: a desired trajectory, its limits and a trigger.

    Attributes
    ----------
    name
        Unique, readable name: ``family/seed/phase@trigger``.
    family
        One of :data:`FAMILIES`.
    q_desired
        Desired joint positions [rad], shape ``(N, n_axes)``, read-only; shared by the cases of
        one trajectory.
    limits
        Acceleration and jerk limits and the cycle time of this case.
    trigger
        Index of the first braking step, ``3 <= trigger <= N - 2``.
    seed
        Seed of the trajectory: the family's ``*_cases(seed)`` function rebuilds it.
    parameters
        What the trajectory was built from (SI units, angles in degrees) and ``phase``, where
        along it the trigger lies.
    """

    name: str
    family: str
    q_desired: FloatArray
    limits: Limits
    trigger: int
    seed: int
    parameters: Mapping[str, ParameterValue]

    @property
    def n_axes(self) -> int:
        """Number of axes."""
        return int(self.q_desired.shape[1])


# ------------------------------------------------------------------------------------------------
# building blocks


def _smoothstep(u: FloatArray) -> FloatArray:
    """``3u^2 - 2u^3`` on ``[0, 1]``, clipped outside: a velocity blend with bounded jerk."""
    u = np.clip(u, 0.0, 1.0)
    return u * u * (3.0 - 2.0 * u)


def _window(t: FloatArray, duration: float, ramp: float) -> FloatArray:
    """Rest-to-rest speed factor: smoothstep up over ``ramp`` [s], hold 1, smoothstep down."""
    return _smoothstep(t / ramp) * _smoothstep((duration - t) / ramp)


def _integrate(velocity: FloatArray, cycle_time: float) -> FloatArray:
    """Positions from velocities [rad/s] at the cycle midpoints, shape ``(N - 1, n)`` -> (N, n).

    ``q(k) = sum_{m < k} v((m + 1/2) T0) T0``: the backward difference ``v(k)`` is the velocity
    sampled in the middle of the cycle, so the differences of the samples are smooth.
    """
    rows = np.cumsum(velocity * cycle_time, axis=0)
    return np.vstack([np.zeros((1, velocity.shape[1])), rows])


def _with_hold(q: FloatArray) -> FloatArray:
    """``q`` followed by the hold at its last sample that ``simulate_stop`` applies."""
    return np.vstack([q, np.repeat(q[-1:], _HOLD_ROWS, axis=0)])


def _limit_use(displacement: FloatArray, limits: Limits) -> tuple[FloatArray, FloatArray]:
    """Largest ``|a|/abar`` and ``|j|/jbar`` per axis, including the final hold."""
    _, a, j = backward_differences(_with_hold(displacement))
    return np.abs(a).max(axis=0) / limits.abar, np.abs(j).max(axis=0) / limits.jbar


def _random_limits(rng: np.random.Generator, n_axes: int) -> tuple[Limits, float]:
    """Per-axis limits: acceleration 2-15 rad/s^2, one ``abar / jbar`` ratio in [2, 20] steps."""
    cycle_time = float(rng.choice(_CYCLE_TIMES, p=_CYCLE_TIME_WEIGHTS))
    max_acceleration = rng.uniform(2.0, 15.0, n_axes)
    ratio = float(rng.uniform(2.0, 20.0))
    max_jerk = max_acceleration / (ratio * cycle_time)
    return Limits(max_acceleration, max_jerk, cycle_time), ratio


def _unit(vector: FloatArray) -> FloatArray:
    return vector / float(np.linalg.norm(vector))


def _random_direction(rng: np.random.Generator, n_axes: int, frozen: int = 0) -> FloatArray:
    """A random unit vector with ``frozen`` randomly chosen components exactly zero."""
    direction = rng.normal(size=n_axes)
    if frozen:
        direction[rng.choice(n_axes, size=frozen, replace=False)] = 0.0
    return _unit(direction)


def _ramp_time(speeds: FloatArray, limits: Limits, use: float = 0.6) -> float:
    """Duration [s] of a smoothstep ramp from rest to per-axis ``speeds`` [rad/s] within ``use``.

    A smoothstep ramp of duration ``T`` to speed ``V`` peaks at ``1.5 V / T`` in acceleration
    and ``6 V / T^2`` in jerk.
    """
    speeds = np.abs(speeds)
    by_acceleration = 1.5 * speeds / (use * limits.max_acceleration)
    by_jerk = np.sqrt(6.0 * speeds / (use * limits.max_jerk))
    return max(float(np.max(by_acceleration)), float(np.max(by_jerk)), 4 * limits.cycle_time)


def _stop_time(speeds: FloatArray, limits: Limits) -> float:
    """Rough per-axis braking time [s] from ``speeds`` [rad/s]: ``V/A + A/J``, the largest."""
    times = np.abs(speeds) / limits.max_acceleration + limits.max_acceleration / limits.max_jerk
    return float(np.max(times))


def _time_grid(duration: float, cycle_time: float) -> tuple[int, FloatArray]:
    """Number of samples and the cycle midpoints [s] of a trajectory lasting ``duration``."""
    n_samples = int(math.ceil(duration / cycle_time)) + 1
    return n_samples, (np.arange(n_samples - 1, dtype=np.float64) + 0.5) * cycle_time


def _index(time: float, cycle_time: float, n_samples: int) -> int:
    """Sample index of ``time`` [s], kept inside the valid trigger range."""
    return int(min(max(round(time / cycle_time), 3), n_samples - 2))


def _make_cases(
    family: str,
    seed: int,
    q_desired: FloatArray,
    limits: Limits,
    triggers: Iterable[tuple[str, int]],
    parameters: dict[str, ParameterValue],
) -> list[Case]:
    """Validate the trajectory and build one case per distinct trigger."""
    report = check_limits(_with_hold(q_desired), limits)
    if not report.ok:  # pragma: no cover - the scaling above makes this impossible
        raise RuntimeError(
            f"corpus bug: {family} seed {seed} uses {report.worst_ratio:.3f} of its limits"
        )
    q_desired.setflags(write=False)
    _, a, j = backward_differences(_with_hold(q_desired))
    parameters["acceleration_use"] = float(np.max(np.abs(a) / limits.abar))
    parameters["jerk_use"] = float(np.max(np.abs(j) / limits.jbar))
    cases = []
    seen: set[int] = set()
    for phase, trigger in triggers:
        if trigger in seen:
            continue
        seen.add(trigger)
        case_parameters = MappingProxyType({**parameters, "phase": phase})
        cases.append(
            Case(
                f"{family}/{seed}/{phase}@{trigger}",
                family,
                q_desired,
                limits,
                trigger,
                seed,
                case_parameters,
            )
        )
    return cases


def _low_speed_triggers(
    rng: np.random.Generator, ramp: float, duration: float, cycle_time: float, n_samples: int
) -> list[tuple[str, int]]:
    """Three steps after the start, and one of: speeding up from rest, slowing down to rest."""
    if rng.random() < 0.5:
        low_speed = ("speeding-up", _index(rng.uniform(0.15, 0.6) * ramp, cycle_time, n_samples))
    else:
        time = duration - rng.uniform(0.2, 0.7) * ramp
        low_speed = ("slowing-down", _index(time, cycle_time, n_samples))
    return [("start+3", 3), low_speed]


# ------------------------------------------------------------------------------------------------
# families


def corner_cases(seed: int) -> list[Case]:
    """The cases of one blended corner in joint space, built from ``seed``.

    Parameters recorded: ``n_axes``, ``angle_deg`` (turn between the two directions),
    ``speed`` [rad/s] (joint-space speed on the lines, after scaling into the limits),
    ``blend_time`` [s], ``cycle_time`` [s], ``abar_over_jbar`` [steps].
    """
    rng = np.random.default_rng(seed)
    n_axes = int(rng.choice([2, 3, 6]))
    limits, ratio = _random_limits(rng, n_axes)
    angle = math.radians(float(rng.uniform(30.0, 150.0)))
    speed = float(rng.uniform(0.3, 2.0))
    blend_time = float(rng.uniform(0.1, 1.0))
    first = _random_direction(rng, n_axes)
    other = rng.normal(size=n_axes)
    other = _unit(other - first * float(other @ first))
    second = math.cos(angle) * first + math.sin(angle) * other
    ramp = max(_ramp_time(speed * first, limits), _ramp_time(speed * second, limits))
    stop = max(_stop_time(speed * first, limits), _stop_time(speed * second, limits))
    before = stop * float(rng.uniform(1.1, 1.6))  # straight line before the blend [s]
    after = stop * float(rng.uniform(1.1, 1.6)) + 0.1
    blend_start = ramp + before
    duration = blend_start + blend_time + after + ramp
    cycle_time = limits.cycle_time
    n_samples, t = _time_grid(duration, cycle_time)
    w = _smoothstep((t - blend_start) / blend_time)[:, None]
    velocity = speed * _window(t, duration, ramp)[:, None] * ((1.0 - w) * first + w * second)
    displacement = _integrate(velocity, cycle_time)
    acc_use, jerk_use = _limit_use(displacement, limits)
    worst = max(float(acc_use.max()), float(jerk_use.max()))
    scale = min(1.0, MAX_LIMIT_USE / worst)
    start = rng.uniform(-1.0, 1.0, n_axes)
    q_desired = start + scale * displacement

    def at(time: float) -> int:
        return _index(time, cycle_time, n_samples)

    triggers = _low_speed_triggers(rng, ramp, duration, cycle_time, n_samples) + [
        ("before-blend", at(blend_start - rng.uniform(0.05, 1.0) * before)),
        ("blend-entry", at(blend_start + rng.uniform(0.0, 0.2) * blend_time)),
        ("blend-middle", at(blend_start + rng.uniform(0.4, 0.6) * blend_time)),
        ("blend-exit", at(blend_start + rng.uniform(0.8, 1.0) * blend_time)),
        ("after-blend", at(blend_start + blend_time + rng.uniform(0.0, 0.7) * after)),
    ]
    parameters: dict[str, ParameterValue] = {
        "n_axes": n_axes,
        "angle_deg": math.degrees(angle),
        "speed": speed * scale,
        "blend_time": blend_time,
        "cycle_time": cycle_time,
        "abar_over_jbar": ratio,
    }
    return _make_cases("corner", seed, q_desired, limits, triggers, parameters)


def spline_cases(seed: int) -> list[Case]:
    """The cases of one random smooth 6-axis motion, built from ``seed``.

    Each axis moves with a velocity ``h(t) * sum_m c_m sin(2 pi f_m t + phi_m)`` (three random
    components, ``h`` a rest-to-rest window) and is scaled so that the larger of its
    acceleration and jerk use is ``limit_use``. In ``both`` mode the frequencies are near
    ``J / (2 pi A)``, where acceleration and jerk reach their limits together; in ``slow`` mode
    they are 0.3-1.5 Hz and one of the two binds. Parameters recorded: ``mode``,
    ``limit_use``, ``duration`` [s], ``cycle_time`` [s], ``abar_over_jbar`` [steps].
    """
    rng = np.random.default_rng(seed)
    n_axes = 6
    limits, ratio = _random_limits(rng, n_axes)
    cycle_time = limits.cycle_time
    limit_use = float(rng.uniform(0.5, MAX_LIMIT_USE))
    mode = "both" if rng.random() < 0.5 else "slow"
    duration = float(rng.uniform(300, 900)) * 0.004  # 1.2-3.6 s
    if mode == "both":
        balanced = 1.0 / (2.0 * math.pi * ratio * cycle_time)  # J / (2 pi A) [Hz]
        frequencies = balanced * rng.uniform(0.6, 1.4, (n_axes, 3))
    else:
        frequencies = rng.uniform(0.3, 1.5, (n_axes, 3))
    amplitudes = rng.uniform(0.2, 1.0, (n_axes, 3))
    phases = rng.uniform(0.0, 2.0 * math.pi, (n_axes, 3))
    ramp = 0.15 * duration
    n_samples, t = _time_grid(duration, cycle_time)
    waves = np.sin(2.0 * math.pi * frequencies[None] * t[:, None, None] + phases[None])
    velocity = _window(t, duration, ramp)[:, None] * np.einsum("tim,im->ti", waves, amplitudes)
    displacement = _integrate(velocity, cycle_time)
    acc_use, jerk_use = _limit_use(displacement, limits)
    scale = limit_use / np.maximum(acc_use, jerk_use)  # per axis: the binding one at limit_use
    q_desired = rng.uniform(-1.0, 1.0, n_axes) + displacement * scale
    middle = [
        ("inside", _index(rng.uniform(ramp, duration - ramp), cycle_time, n_samples))
        for _ in range(5)
    ]
    triggers = _low_speed_triggers(rng, ramp, duration, cycle_time, n_samples) + sorted(
        middle, key=lambda item: item[1]
    )
    parameters: dict[str, ParameterValue] = {
        "n_axes": n_axes,
        "mode": mode,
        "limit_use": limit_use,
        "duration": duration,
        "cycle_time": cycle_time,
        "abar_over_jbar": ratio,
    }
    return _make_cases("spline", seed, q_desired, limits, triggers, parameters)


def line_cases(seed: int) -> list[Case]:
    """The cases of one rest-to-rest straight line in joint space, built from ``seed``.

    Parameters recorded: ``n_axes``, ``frozen_axes`` (axes that never move), ``speed`` [rad/s]
    (joint-space cruise speed after scaling into the limits), ``cycle_time`` [s],
    ``abar_over_jbar`` [steps].
    """
    rng = np.random.default_rng(seed)
    n_axes = int(rng.choice([1, 2, 3, 6]))
    limits, ratio = _random_limits(rng, n_axes)
    cycle_time = limits.cycle_time
    frozen = int(rng.integers(0, n_axes)) if n_axes > 1 and rng.random() < 0.4 else 0
    direction = _random_direction(rng, n_axes, frozen)
    speed = float(rng.uniform(0.2, 2.5))
    ramp = _ramp_time(speed * direction, limits, use=float(rng.uniform(0.4, 0.9)))
    stop = _stop_time(speed * direction, limits)
    cruise = stop * float(rng.uniform(1.5, 3.0)) + 0.1
    duration = 2.0 * ramp + cruise
    n_samples, t = _time_grid(duration, cycle_time)
    velocity = speed * _window(t, duration, ramp)[:, None] * direction
    displacement = _integrate(velocity, cycle_time)
    acc_use, jerk_use = _limit_use(displacement, limits)
    scale = min(1.0, MAX_LIMIT_USE / max(float(acc_use.max()), float(jerk_use.max())))
    q_desired = rng.uniform(-1.0, 1.0, n_axes) + scale * displacement
    cruise_triggers = [
        ("cruise", _index(ramp + rng.uniform(0.0, cruise - stop), cycle_time, n_samples))
        for _ in range(4)
    ]
    triggers = _low_speed_triggers(rng, ramp, duration, cycle_time, n_samples) + sorted(
        cruise_triggers, key=lambda item: item[1]
    )
    parameters: dict[str, ParameterValue] = {
        "n_axes": n_axes,
        "frozen_axes": frozen,
        "speed": speed * scale,
        "cycle_time": cycle_time,
        "abar_over_jbar": ratio,
    }
    return _make_cases("line", seed, q_desired, limits, triggers, parameters)


def reversal_cases(seed: int) -> list[Case]:
    """The cases of one motion where an axis reverses and another never moves, from ``seed``.

    Axis 0 moves at ``+V`` and turns to ``-V`` by a smoothstep over ``reversal_time``; the last
    axis never moves; the others move on a line. Triggers lie shortly before the reversal (so
    that it happens during the stop), in it, after it and at low speed. Parameters recorded:
    ``n_axes``, ``reversing_speed`` [rad/s], ``reversal_time`` [s], ``speed`` [rad/s] (of the
    line axes), ``cycle_time`` [s], ``abar_over_jbar`` [steps].
    """
    rng = np.random.default_rng(seed)
    n_axes = int(rng.choice([3, 6]))
    limits, ratio = _random_limits(rng, n_axes)
    cycle_time = limits.cycle_time
    reversing_speed = float(rng.uniform(0.2, 1.5))
    reversal_time = float(rng.uniform(0.1, 0.6))
    line = np.zeros(n_axes)
    line[1:-1] = _random_direction(rng, n_axes - 2)
    speed = float(rng.uniform(0.2, 2.0))
    cruise_velocity = speed * line
    cruise_velocity[0] = reversing_speed
    ramp = _ramp_time(cruise_velocity, limits)
    stop = _stop_time(cruise_velocity, limits)
    reversal_start = ramp + stop * float(rng.uniform(1.2, 2.0))
    duration = reversal_start + reversal_time + stop * float(rng.uniform(1.2, 2.0)) + ramp
    n_samples, t = _time_grid(duration, cycle_time)
    turn = 1.0 - 2.0 * _smoothstep((t - reversal_start) / reversal_time)
    velocity = np.outer(np.ones_like(t), cruise_velocity)
    velocity[:, 0] = reversing_speed * turn
    velocity *= _window(t, duration, ramp)[:, None]
    displacement = _integrate(velocity, cycle_time)
    acc_use, jerk_use = _limit_use(displacement, limits)
    scale = min(1.0, MAX_LIMIT_USE / max(float(acc_use.max()), float(jerk_use.max())))
    q_desired = rng.uniform(-1.0, 1.0, n_axes) + scale * displacement
    reversal_middle = reversal_start + 0.5 * reversal_time

    def at(time: float) -> int:
        return _index(time, cycle_time, n_samples)

    triggers = _low_speed_triggers(rng, ramp, duration, cycle_time, n_samples) + [
        ("before-reversal", at(reversal_middle - rng.uniform(0.3, 1.0) * stop)),
        ("just-before-reversal", at(reversal_middle - rng.uniform(0.0, 0.15) * stop)),
        ("in-reversal", at(reversal_start + rng.uniform(0.0, 1.0) * reversal_time)),
        ("after-reversal", at(reversal_start + reversal_time + rng.uniform(0.0, 1.0) * stop)),
    ]
    parameters: dict[str, ParameterValue] = {
        "n_axes": n_axes,
        "reversing_speed": reversing_speed * scale,
        "reversal_time": reversal_time,
        "speed": speed * scale,
        "cycle_time": cycle_time,
        "abar_over_jbar": ratio,
    }
    return _make_cases("reversal", seed, q_desired, limits, triggers, parameters)


_BUILDERS: Mapping[str, Callable[[int], list[Case]]] = MappingProxyType(
    {
        "corner": corner_cases,
        "spline": spline_cases,
        "line": line_cases,
        "reversal": reversal_cases,
    }
)


# ------------------------------------------------------------------------------------------------
# the corpus


def _trajectory_seed(seed: int, family: str, index: int) -> int:
    """Seed of trajectory ``index`` of ``family`` in the corpus of ``seed``."""
    sequence = np.random.SeedSequence([seed, FAMILIES.index(family), index])
    return int(sequence.generate_state(1, dtype=np.uint32)[0])


def _allocate(n_cases: int, families: Sequence[str]) -> dict[str, int]:
    """Cases per family in proportion to :data:`FAMILY_WEIGHTS` (largest remainder)."""
    total = sum(FAMILY_WEIGHTS[f] for f in families)
    exact = {f: n_cases * FAMILY_WEIGHTS[f] / total for f in families}
    counts = {f: int(math.floor(x)) for f, x in exact.items()}
    by_remainder = sorted(families, key=lambda f: (counts[f] - exact[f], FAMILIES.index(f)))
    for family in by_remainder[: n_cases - sum(counts.values())]:
        counts[family] += 1
    return counts


def generate(n_cases: int, seed: int = 0, families: Sequence[str] | None = None) -> list[Case]:
    """Generate ``n_cases`` stops of the corpus, deterministically for ``seed``.

    Parameters
    ----------
    n_cases
        Number of cases (stops), ``>= 0``.
    seed
        Seed of the corpus; each trajectory gets its own seed derived from it.
    families
        Families to draw from (default: all of :data:`FAMILIES`), shared in proportion to
        :data:`FAMILY_WEIGHTS`.

    Returns
    -------
    list of Case
        Family by family in the order of :data:`FAMILIES`; cases of one trajectory share its
        (read-only) ``q_desired``. A prefix of the cases of each family does not depend on
        ``n_cases``.

    Examples
    --------
    >>> from pathstop import corpus
    >>> cases = corpus.generate(20, seed=1)
    >>> len(cases), sorted({case.family for case in cases})
    (20, ['corner', 'line', 'reversal', 'spline'])
    """
    n_cases = check_index(n_cases, "n_cases", 0, 10**7)
    seed = check_index(seed, "seed", 0, 2**63 - 1)
    chosen = list(FAMILIES if families is None else families)
    if isinstance(families, str) or not chosen:
        raise InvalidInputError(f"families must be a non-empty list of names, got {families!r}")
    for family in chosen:
        check_choice(family, "family", FAMILIES)
    chosen = [f for f in FAMILIES if f in chosen]
    cases: list[Case] = []
    for family, count in _allocate(n_cases, chosen).items():
        built: list[Case] = []
        index = 0
        while len(built) < count:
            built.extend(_BUILDERS[family](_trajectory_seed(seed, family, index)))
            index += 1
        cases.extend(built[:count])
    return cases


def straight_lines(n_cases: int, seed: int = 0) -> list[Case]:
    """``n_cases`` stops on straight lines: :func:`generate` with the ``line`` family only."""
    return generate(n_cases, seed, families=("line",))


def curved(n_cases: int, seed: int = 0) -> list[Case]:
    """``n_cases`` stops on curved paths: corners, splines and reversals."""
    return generate(n_cases, seed, families=("corner", "spline", "reversal"))
