"""Stop cases drawn from the physical space robot programs live in, not from a window of ratios.

Each seed gives one program (a desired joint trajectory sampled at its cycle time, ending at
rest) and a few triggers along its motion. The space:

- cycle time log-uniform in 0.5-12 ms;
- 1-12 axes (six and seven most often); per axis an acceleration limit ``A`` log-uniform in
  0.5-30 rad/s² and a jerk limit ``J = r A`` with ``r`` log-uniform in 1-1000 1/s, drawn
  independently per axis;
- joint offsets uniform in ±2π, strokes per axis log-uniform in 0.02-2 rad;
- the program uses a drawn share ``usage`` (30-99 %) of the limits at most;
- five families of motion: ``ptp`` (chained point-to-point motions with via velocities, each
  timed by Ruckig with ``usage`` of every limit: the path bends where segments meet), ``line``
  (collinear point-to-point motions along one line, timed by one profile: a straight path),
  ``reversal`` (a line that turns back along itself), ``blend`` (LIN segments overlapped by a
  blend share, then time scaled to ``usage``) and ``spline`` (a smooth random curve through the
  stroke, timed by a jerk-limited rest-to-rest profile, then time scaled to ``usage``).

Every program is verified: its backward differences stay within ``usage`` of each limit (up to
the rounding of its samples) from sample 0, a program failing that is drawn again from the
same stream. The seeds are split into two halves by parity: ``tune`` (even) and ``held-out``
(odd). A change of the method is tuned on the first and reported on both.

Needs Ruckig (the ``bench`` extra).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

import pathstop

__all__ = [
    "FAMILIES",
    "HALVES",
    "SpaceProgram",
    "SpaceStop",
    "draw_program",
    "half_of",
    "stops",
]

FAMILIES = ("ptp", "line", "reversal", "blend", "spline")
FAMILY_WEIGHTS = (0.35, 0.15, 0.1, 0.2, 0.2)
HALVES = ("tune", "held-out")
AXIS_COUNTS = tuple(range(1, 13))
AXIS_WEIGHTS = (1.0, 1.0, 1.0, 1.0, 1.0, 4.0, 3.0, 1.0, 0.5, 0.5, 0.5, 0.5)
CYCLE_TIME_RANGE = (0.0005, 0.012)  # [s]
ACCELERATION_RANGE = (0.5, 30.0)  # [rad/s^2]
JERK_RATIO_RANGE = (1.0, 1000.0)  # J / A [1/s]
USAGE_RANGE = (0.30, 0.99)
STROKE_RANGE = (0.02, 2.0)  # [rad]
VELOCITY_RANGE = (0.3, 4.0)  # [rad/s], the programs' velocity limits
HOLD_SAMPLES = 3
MAX_SAMPLES = 40_000
TRIGGERS_PER_PROGRAM = 4


def half_of(seed: int) -> str:
    """``"tune"`` for even seeds, ``"held-out"`` for odd ones."""
    return HALVES[seed % 2]


@dataclass(frozen=True, eq=False)
class SpaceProgram:
    """One drawn program: samples, limits, and what it was drawn from."""

    seed: int
    family: str
    q_desired: np.ndarray
    """Desired joint positions [rad], shape ``(N, n_axes)``, ending at rest."""
    limits: pathstop.Limits
    usage: float
    """Drawn share of the limits the program may use."""
    measured_usage: float
    """Largest ratio of a backward difference of the program to its limit."""
    triggers: tuple[int, ...]
    parameters: dict[str, Any] = field(default_factory=dict)

    @property
    def half(self) -> str:
        """The half of the space this program belongs to."""
        return half_of(self.seed)

    @property
    def n_axes(self) -> int:
        """Number of axes."""
        return int(self.q_desired.shape[1])


@dataclass(frozen=True, eq=False)
class SpaceStop:
    """One stop: a program and the index of its first braking step."""

    program: SpaceProgram
    trigger: int

    @property
    def name(self) -> str:
        """``family/seed@trigger``."""
        return f"{self.program.family}/{self.program.seed}@{self.trigger}"


def _log_uniform(rng: np.random.Generator, bounds: tuple[float, float], size: Any = None) -> Any:
    lo, hi = bounds
    return np.exp(rng.uniform(math.log(lo), math.log(hi), size))


def _ruckig() -> Any:
    try:
        import ruckig
    except ImportError as error:  # pragma: no cover - the bench extra is a dev dependency
        raise pathstop.MissingExtraError(
            "the physical-space cases need Ruckig: pip install pathstop[bench]"
        ) from error
    return ruckig


def _ptp_chain(
    waypoints: np.ndarray,
    via_velocities: np.ndarray,
    velocity: np.ndarray,
    acceleration: np.ndarray,
    jerk: np.ndarray,
) -> list[Any] | None:
    """Ruckig trajectories from waypoint to waypoint, arriving with the via velocities."""
    ruckig = _ruckig()
    n_axes = waypoints.shape[1]
    otg = ruckig.Ruckig(n_axes)
    chain = []
    state_v = np.zeros(n_axes)
    for k in range(waypoints.shape[0] - 1):
        inp = ruckig.InputParameter(n_axes)
        inp.current_position = waypoints[k].tolist()
        inp.current_velocity = state_v.tolist()
        inp.current_acceleration = [0.0] * n_axes
        inp.target_position = waypoints[k + 1].tolist()
        inp.target_velocity = via_velocities[k + 1].tolist()
        inp.target_acceleration = [0.0] * n_axes
        inp.max_velocity = velocity.tolist()
        inp.max_acceleration = acceleration.tolist()
        inp.max_jerk = jerk.tolist()
        trajectory = ruckig.Trajectory(n_axes)
        result = otg.calculate(inp, trajectory)
        if result not in (ruckig.Result.Working, ruckig.Result.Finished):
            return None
        chain.append(trajectory)
        state_v = via_velocities[k + 1]
    return chain


def _chain_with_fallback(
    waypoints: np.ndarray,
    via: np.ndarray,
    velocity: np.ndarray,
    acceleration: np.ndarray,
    jerk: np.ndarray,
) -> list[Any] | None:
    """:func:`_ptp_chain`, with the via velocities halved where Ruckig finds no motion."""
    for _ in range(4):
        chain = _ptp_chain(waypoints, via, velocity, acceleration, jerk)
        if chain is not None:
            return chain
        via = 0.5 * via
    return None


def _sample_chain(chain: list[Any], cycle_time: float) -> np.ndarray:
    durations = [t.duration for t in chain]
    total = float(sum(durations))
    n = int(math.ceil(total / cycle_time)) + 1
    rows = []
    starts = np.concatenate([[0.0], np.cumsum(durations)])
    index = 0
    for k in range(n):
        t = min(k * cycle_time, total)
        while index < len(chain) - 1 and t > starts[index + 1]:
            index += 1
        rows.append(chain[index].at_time(min(t - starts[index], durations[index]))[0])
    return np.asarray(rows, dtype=float)


def _rest_profile(length: float, velocity: float, acceleration: float, jerk: float) -> Callable1D:
    """A jerk-limited rest-to-rest motion from 0 to ``length`` (Ruckig, one axis)."""
    ruckig = _ruckig()
    otg = ruckig.Ruckig(1)
    inp = ruckig.InputParameter(1)
    inp.current_position = [0.0]
    inp.current_velocity = [0.0]
    inp.current_acceleration = [0.0]
    inp.target_position = [length]
    inp.target_velocity = [0.0]
    inp.target_acceleration = [0.0]
    inp.max_velocity = [velocity]
    inp.max_acceleration = [acceleration]
    inp.max_jerk = [jerk]
    trajectory = ruckig.Trajectory(1)
    otg.calculate(inp, trajectory)
    return Callable1D(trajectory)


class Callable1D:
    """Position of a one-axis Ruckig trajectory at any time, held before and after."""

    def __init__(self, trajectory: Any) -> None:
        self.trajectory = trajectory
        self.duration = float(trajectory.duration)

    def __call__(self, times: np.ndarray) -> np.ndarray:
        clipped = np.clip(times, 0.0, self.duration)
        return np.array([self.trajectory.at_time(float(t))[0][0] for t in clipped])


def _usage(q: np.ndarray, limits: pathstop.Limits) -> float:
    v, a, j = pathstop.backward_differences(q)
    return float(max(np.max(np.abs(a) / limits.abar), np.max(np.abs(j) / limits.jbar)))


def _time_scaled(
    positions: Any, duration: float, cycle_time: float, limits: pathstop.Limits, usage: float
) -> np.ndarray | None:
    """Sample ``positions(t)`` on ``[0, duration]`` with time scaled to use ``usage``."""
    scale = 1.0  # program time per real time
    q = None
    for _ in range(8):
        n = int(math.ceil(duration / (scale * cycle_time))) + 1
        if n > MAX_SAMPLES:
            return None
        times = np.minimum(np.arange(n) * cycle_time * scale, duration)
        q = positions(times)
        used = _usage(q, limits)
        if used <= 0.0:
            return None
        if usage * (1.0 - 1e-3) <= used <= usage:
            return q
        scale *= min((usage / used) ** 0.5, (usage / used) ** (1.0 / 3.0))
    if q is not None and _usage(q, limits) <= usage:
        return q
    return None


def _draw_limits(rng: np.random.Generator, n_axes: int) -> pathstop.Limits:
    cycle_time = float(_log_uniform(rng, CYCLE_TIME_RANGE))
    acceleration = _log_uniform(rng, ACCELERATION_RANGE, n_axes)
    jerk = acceleration * _log_uniform(rng, JERK_RATIO_RANGE, n_axes)
    return pathstop.Limits(acceleration.tolist(), jerk.tolist(), cycle_time)


def _waypoints(
    rng: np.random.Generator, n_axes: int, offsets: np.ndarray, strokes: np.ndarray, count: int
) -> np.ndarray:
    steps = rng.uniform(-1.0, 1.0, (count, n_axes)) * strokes
    return offsets + np.vstack([np.zeros(n_axes), np.cumsum(steps, axis=0)])


def _via_velocities(
    rng: np.random.Generator, waypoints: np.ndarray, velocity: np.ndarray
) -> np.ndarray:
    """Per via, each axis moving on in the direction of both adjacent moves, else 0."""
    via = np.zeros_like(waypoints)
    for k in range(1, waypoints.shape[0] - 1):
        before = waypoints[k] - waypoints[k - 1]
        after = waypoints[k + 1] - waypoints[k]
        same = np.sign(before) == np.sign(after)
        share = rng.uniform(0.0, 1.0, waypoints.shape[1])
        via[k] = np.where(same, np.sign(after) * share * velocity, 0.0)
    return via


def _build(
    rng: np.random.Generator, family: str, limits: pathstop.Limits, usage: float
) -> tuple[np.ndarray, dict[str, Any]] | None:
    n_axes = limits.n_axes
    cycle_time = limits.cycle_time
    acceleration = np.asarray(limits.max_acceleration)
    jerk = np.asarray(limits.max_jerk)
    offsets = rng.uniform(-2.0 * math.pi, 2.0 * math.pi, n_axes)
    strokes = _log_uniform(rng, STROKE_RANGE, n_axes)
    velocity = _log_uniform(rng, VELOCITY_RANGE, n_axes)
    parameters: dict[str, Any] = {}
    if family == "ptp":
        count = int(rng.integers(2, 7))
        waypoints = _waypoints(rng, n_axes, offsets, strokes, count)
        via = _via_velocities(rng, waypoints, velocity)
        parameters["waypoints"] = count + 1
        chain = _chain_with_fallback(waypoints, via, velocity, usage * acceleration, usage * jerk)
        if chain is None:
            return None
        return _sample_chain(chain, cycle_time), parameters
    if family in ("line", "reversal"):
        # one profile along the line, timed with the limits of the axis that binds
        direction = rng.uniform(-1.0, 1.0, n_axes) * strokes
        if family == "line":
            count = int(rng.integers(1, 4))
            along = np.concatenate([[0.0], np.cumsum(rng.uniform(0.2, 1.0, count))])
        else:
            along = np.array([0.0, 1.0, float(rng.uniform(0.0, 0.9))])
        scale = np.maximum(np.abs(direction), 1e-300)
        speed = float(np.min(velocity / scale))
        via_along = np.zeros(along.size)
        if family == "line":
            via_along[1:-1] = rng.uniform(0.0, 1.0, along.size - 2) * speed
        parameters["waypoints"] = int(along.size)
        chain = _chain_with_fallback(
            along[:, None],
            via_along[:, None],
            np.array([speed]),
            np.array([float(np.min(usage * acceleration / scale))]),
            np.array([float(np.min(usage * jerk / scale))]),
        )
        if chain is None:
            return None
        return offsets + _sample_chain(chain, cycle_time) * direction, parameters
    if family == "blend":
        count = int(rng.integers(2, 6))
        waypoints = _waypoints(rng, n_axes, offsets, strokes, count)
        blend = float(rng.uniform(0.1, 0.9))
        parameters.update(waypoints=count + 1, blend=blend)
        moves = []
        start = 0.0
        for k in range(count):
            d = waypoints[k + 1] - waypoints[k]
            scale = np.maximum(np.abs(d), 1e-300)
            profile = _rest_profile(
                1.0,
                float(np.min(velocity / scale)),
                float(np.min(usage * acceleration / scale)),
                float(np.min(usage * jerk / scale)),
            )
            moves.append((start, d, profile))
            start += (1.0 - blend) * profile.duration if k < count - 1 else profile.duration
        duration = start

        def blended(times: np.ndarray) -> np.ndarray:
            q = np.tile(waypoints[0], (times.size, 1))
            for begin, d, profile in moves:
                q += profile(times - begin)[:, None] * d
            return q

        q = _time_scaled(blended, duration, cycle_time, limits, usage)
        return None if q is None else (q, parameters)
    # spline: a smooth random curve p(u), u in [0, 1], timed by a rest-to-rest profile
    terms = int(rng.integers(1, 5))
    amplitudes = rng.normal(0.0, 1.0, (terms, n_axes)) * strokes / np.arange(1, terms + 1)[:, None]
    phases = rng.uniform(0.0, 2.0 * math.pi, (terms, n_axes))
    frequencies = np.arange(1, terms + 1)[:, None] * float(rng.uniform(0.5, 2.0))
    parameters.update(terms=terms)
    timing = _rest_profile(1.0, 1.0, 4.0, 40.0)

    def spline(times: np.ndarray) -> np.ndarray:
        u = timing(times)[:, None, None]
        wave = np.sin(2.0 * math.pi * frequencies[None] * u + phases[None]) - np.sin(phases)[None]
        return np.asarray(offsets + (amplitudes[None] * wave).sum(axis=1))

    q = _time_scaled(spline, timing.duration, cycle_time, limits, usage)
    return None if q is None else (q, parameters)


def draw_program(seed: int, triggers: int = TRIGGERS_PER_PROGRAM) -> SpaceProgram:
    """The program of ``seed``: drawn with ``numpy.random.default_rng(seed)`` only."""
    rng = np.random.default_rng(seed)
    for _ in range(50):
        family = str(rng.choice(FAMILIES, p=FAMILY_WEIGHTS))
        weights = np.asarray(AXIS_WEIGHTS) / sum(AXIS_WEIGHTS)
        n_axes = int(rng.choice(AXIS_COUNTS, p=weights))
        limits = _draw_limits(rng, n_axes)
        usage = float(rng.uniform(*USAGE_RANGE))
        built = _build(rng, family, limits, usage)
        if built is None:
            continue
        q, parameters = built
        q = np.vstack([q, np.repeat(q[-1:], HOLD_SAMPLES, axis=0)])
        measured = _usage(q, limits)
        if not measured <= usage * (1.0 + 1e-9) + _rounding_ratio(q, limits):
            continue
        moving = np.flatnonzero(np.any(np.diff(q, axis=0) != 0.0, axis=1)) + 1
        if moving.size < 4:
            continue
        first, last = max(3, int(moving[0])), int(moving[-1])
        if last <= first:
            continue
        picks = np.sort(rng.integers(first, last + 1, triggers))
        q.setflags(write=False)
        return SpaceProgram(
            seed=seed,
            family=family,
            q_desired=q,
            limits=limits,
            usage=usage,
            measured_usage=measured,
            triggers=tuple(int(t) for t in np.unique(picks)),
            parameters=parameters,
        )
    raise RuntimeError(f"no program could be drawn from seed {seed}")


def _rounding_ratio(q: np.ndarray, limits: pathstop.Limits) -> float:
    """Largest rounding of a third difference of ``q`` relative to a jerk limit."""
    ulp = np.spacing(np.max(np.abs(q), axis=0))
    return float(np.max(8.0 * ulp / np.asarray(limits.jbar)))


def stops(seeds: range | list[int]) -> list[SpaceStop]:
    """Every stop of the programs of ``seeds``."""
    result = []
    for seed in seeds:
        program = draw_program(seed)
        result.extend(SpaceStop(program, t) for t in program.triggers)
    return result
