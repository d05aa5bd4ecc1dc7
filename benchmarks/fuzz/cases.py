"""Seeded random stop cases: a feasible desired trajectory, limits, a trigger, faults.

A case is drawn in two stages so that a failure can be stored small and replayed exactly:

1. :func:`draw_case` turns a seed into :class:`CaseParams`, a handful of numbers (axis count,
   path and speed-profile coefficients, limit ratios, trigger, faults). Drawing uses
   ``numpy.random.default_rng(seed)`` only, so case ``i`` of a sweep with base seed ``b`` is
   ``draw_case(b + i)`` on its own.
2. :func:`build_case` turns the parameters into arrays deterministically, without any random
   numbers. A regression file stores the parameters (JSON), not the arrays.

The desired trajectory is feasible by construction: a smooth path in joint space is timed by a
smooth speed profile, then the per-step limits are scaled so that the desired itself uses a drawn
share (30-95 %) of the binding limit, and the result is verified with
:func:`pathstop.check_limits` (from sample 0 when the program starts at rest, from sample 3
when it starts in motion). A draw that fails the verification is redrawn from the same stream.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

import pathstop

__all__ = [
    "BUILD_VERSION",
    "DRAW_VERSION",
    "PROFILES",
    "Profile",
    "CaseParams",
    "Correction",
    "InvalidSample",
    "Case",
    "draw_case",
    "draw_sweep_case",
    "build_case",
    "JERK_FLOOR",
]

BUILD_VERSION = 1
"""Bumped whenever :func:`build_case` changes the arrays made from the same parameters (a
regression file stores parameters, so it stays valid while this is unchanged)."""

DRAW_VERSION = 3
"""Bumped whenever :func:`draw_sweep_case` changes the parameters drawn from a seed (a sweep's
digest and the seeds named in regression files refer to one draw version)."""

JERK_FLOOR = 1e-7
"""Smallest per-step jerk limit relative to ``max(1, |q|)`` [1/step^3]: below it the rounding
of positions (about 1e-15 rad for a few radians, times 8 in a third difference) approaches the
stopper's margin of 1e-7 of a limit and the 1e-6 tolerance of the check."""

METHOD_WEIGHTS = (("ali", 0.5), ("ali-paper", 0.25), ("dpi", 0.25))
INVALID_KINDS = ("nan", "inf", "-inf", "short", "long", "2d", "none")
CORRECTION_SHAPES = ("offset", "ramp", "smooth", "noise")
BAD_REVISIONS = ("behind", "ahead", "nonfinite", "shape")
CYCLE_TIMES = (0.001, 0.002, 0.004, 0.008, 0.012)
TRIGGER_RULES = (
    ("1", 0.06),
    ("2", 0.03),
    ("3", 0.03),
    ("last", 0.06),
    ("last-1", 0.03),
    ("uniform", 0.79),
)
PATH_FAMILIES = ("fourier", "corners", "line")


@dataclass(frozen=True)
class Profile:
    """Size of the drawn programs: samples of the base trajectory (log-uniform in the range)."""

    name: str
    min_samples: int
    max_samples: int


PROFILES = {
    "full": Profile("full", 60, 2000),
    "short": Profile("short", 30, 400),
}


@dataclass(frozen=True)
class InvalidSample:
    """A sample replaced by a bad value in the online stream (never in an offline array)."""

    index: int
    kind: str


@dataclass(frozen=True)
class Correction:
    """A sensor correction of the path while braking.

    At cycle ``trigger + after`` (before its update) the samples from ``floor(s) + lead`` on are
    shifted by ``delta(m - start) = shape(m - start) * magnitude * direction`` [rad]; received
    ones through :meth:`pathstop.Stopper.revise_path`, later ones as they arrive. With DPI (no
    path parameter) or when nothing received lies ahead of ``s``, only later samples change.
    ``bad`` names an invalid ``revise_path`` call attempted first, which must raise
    :class:`pathstop.InvalidInputError` and change nothing.
    """

    after: int
    lead: int
    shape: str
    magnitude: float
    direction: tuple[float, ...]
    length: int
    noise_seed: int
    bad: str | None


@dataclass(frozen=True)
class CaseParams:
    """Everything that defines a case; arrays are built from it by :func:`build_case`."""

    seed: int
    profile: str
    method: str
    n_axes: int
    cycle_time: float
    family: str
    n_base: int
    roles: tuple[str, ...]
    """Per axis: ``"moving"``, ``"reversing"`` or ``"rest"``."""
    path_coefficients: tuple[tuple[float, ...], ...]
    """Per axis, the family's coefficients (see :func:`_path_positions`)."""
    corner_fractions: tuple[float, ...]
    """``corners``: segment lengths (fractions of the path), then blend widths."""
    ramp_up: float
    ramp_down: float
    ramp_shape: str
    jerk_share: float
    """``"scurve"`` ramps: share of the ramp in which the acceleration rises (and falls)."""
    modulation: tuple[tuple[float, float, float], ...]
    """Speed modulation terms ``(amplitude, frequency [1/program], phase [rad])``."""
    stroke: float
    """Largest range of motion of an axis [rad]."""
    offsets: tuple[float, ...]
    window_start: int
    window_end: int
    hold: int
    ratios: tuple[float, ...]
    """Per axis ``abar / jbar`` [steps]."""
    weights: tuple[float, ...]
    """Per axis relative jerk limit."""
    usage: float
    """Share of the binding limit the desired trajectory uses."""
    trigger_rule: str
    trigger_draw: float
    invalid: tuple[InvalidSample, ...] = ()
    corrections: tuple[Correction, ...] = ()
    held_steps: int = 4
    sample_type: str = "ndarray"
    """How samples are passed to ``update`` online: ``"ndarray"`` or ``"list"``."""
    causality_draw: float = 0.5
    causality_tail: int = 0
    causality_shift: float = 1e-3
    draws: int = 1
    """Draws from the seed's stream until one passed verification (1 = the first)."""
    late: tuple[int, ...] = ()
    """Cycles at which the online stream sends the sample of the cycle before again (a late
    packet: the sample of that cycle is lost)."""
    velocity_share: float = 0.0
    """With a velocity limit: the desired's largest speed per axis as a share of the limit
    (0: no velocity limit)."""
    position_share: float = 0.0
    """With position limits: the desired's range per axis, widened on either side by this
    share of it (at least ``16 abar`` of the axis) (0: no position limits)."""
    late_stays: bool = False
    """After the first late packet the stream stays one cycle late (each later cycle sends the
    sample of the cycle before); ``False``: the late sample is lost."""
    ends_stream: bool = False
    """Online (cases with faults): the stream ends with :meth:`pathstop.Stopper.end_path` after
    its last row; ``False``: it repeats the last row instead, as the streams of draw version 2
    did (plain cases always end it, as :func:`pathstop.simulate_stop` does)."""

    def to_json(self) -> dict[str, Any]:
        """Plain JSON-able dict (floats keep every bit through ``repr``)."""
        return dataclasses.asdict(self)

    @classmethod
    def from_json(cls, data: dict[str, Any]) -> CaseParams:
        """Inverse of :meth:`to_json`."""
        values = dict(data)
        values["invalid"] = tuple(InvalidSample(**x) for x in data.get("invalid", ()))
        values["corrections"] = tuple(
            Correction(**{**x, "direction": tuple(x["direction"])})
            for x in data.get("corrections", ())
        )
        for name in ("roles", "corner_fractions", "offsets", "ratios", "weights"):
            values[name] = tuple(data[name])
        values["path_coefficients"] = tuple(tuple(c) for c in data["path_coefficients"])
        values["modulation"] = tuple(tuple(m) for m in data["modulation"])
        values["late"] = tuple(data.get("late", ()))
        return cls(**values)

    @property
    def starts_moving(self) -> bool:
        """True if the program starts in motion (a window cut out of a longer motion)."""
        return self.window_start > 0

    @property
    def ends_moving(self) -> bool:
        """True if the program ends in motion (cut before the motion's end)."""
        return self.window_end < self.n_base - 1


@dataclass(frozen=True)
class Case:
    """A built case: arrays and the derived quantities the invariants need."""

    params: CaseParams
    q_desired: np.ndarray = field(repr=False)
    """Desired positions [rad], shape ``(N, n_axes)``."""
    limits: pathstop.Limits = field(repr=False)
    trigger: int
    check_from: int
    """First sample from which the desired itself is within the limits (0 or 3)."""
    desired_usage: float
    """Largest ``|a|/abar`` or ``|j|/jbar`` of the desired from ``check_from`` on."""

    @property
    def feasible_history(self) -> bool:
        """True if the commanded history at the trigger is within the limits.

        The stopper's state at the trigger is ``a(trigger - 1)``, within the limits from
        ``check_from`` on; at trigger 1 the history is the first sample at rest.
        """
        return self.trigger == 1 or self.trigger >= self.check_from + 1

    @property
    def plain(self) -> bool:
        """True if the input is a plain array: no invalid or late samples, no corrections."""
        return not self.params.invalid and not self.params.corrections and not self.params.late

    @property
    def clean(self) -> bool:
        """Plain, feasible history, program ending at rest: the strict invariants apply."""
        return self.plain and self.feasible_history and not self.params.ends_moving

    @property
    def kind(self) -> str:
        """``"clean"``; ``"cut"`` (plain, feasible history, the program ends in motion);
        ``"history"`` (plain, the commanded history at the trigger exceeds the limits: a
        program that starts in motion, triggered at sample 1-3); ``"faults"`` (invalid samples
        or corrections)."""
        if not self.plain:
            return "faults"
        if not self.feasible_history:
            return "history"
        return "cut" if self.params.ends_moving else "clean"


# ----------------------------------------------------------------------------------------------
# drawing


def _log_uniform(rng: np.random.Generator, low: float, high: float) -> float:
    return float(math.exp(rng.uniform(math.log(low), math.log(high))))


def _choose(rng: np.random.Generator, weighted: tuple[tuple[str, float], ...]) -> str:
    names = [w[0] for w in weighted]
    p = np.array([w[1] for w in weighted])
    return str(names[int(rng.choice(len(names), p=p / p.sum()))])


def _draw_roles(rng: np.random.Generator, n_axes: int, family: str) -> tuple[str, ...]:
    roles = []
    for _ in range(n_axes):
        u = rng.uniform()
        roles.append("rest" if u < 0.15 else "reversing" if u < 0.4 else "moving")
    if all(r == "rest" for r in roles) and rng.uniform() > 0.05:
        roles[int(rng.integers(n_axes))] = "moving"
    if family == "line":
        roles = ["rest" if r == "rest" else "moving" for r in roles]
    return tuple(roles)


def _draw_path(
    rng: np.random.Generator, family: str, roles: tuple[str, ...]
) -> tuple[tuple[tuple[float, ...], ...], tuple[float, ...]]:
    """Per-axis coefficients and (corners) the segment and blend fractions."""
    coefficients: list[tuple[float, ...]] = []
    fractions: tuple[float, ...] = ()
    if family == "fourier":
        # q_i(u) = lin u + sum_h amp_h (sin(2 pi f_h u + phase_h) - sin(phase_h))
        for role in roles:
            if role == "rest":
                coefficients.append(())
                continue
            lin = 0.0 if role == "reversing" else float(rng.uniform(0.3, 1.0) * rng.choice([-1, 1]))
            terms: list[float] = [lin]
            for _ in range(int(rng.integers(1, 4))):
                freq = float(rng.choice([0.5, 1.0, 1.5, 2.0, 3.0]))
                amp = float(rng.normal(0.0, 0.25 if role == "moving" else 0.5) / freq)
                terms += [amp, freq, float(rng.uniform(0.0, 2.0 * math.pi))]
            coefficients.append(tuple(terms))
    elif family == "corners":
        n_segments = int(rng.integers(1, 6))
        lengths = rng.uniform(0.2, 1.0, n_segments)
        lengths /= lengths.sum()
        blends = rng.uniform(0.05, 1.0, n_segments - 1)
        fractions = tuple(float(x) for x in lengths) + tuple(float(x) for x in blends)
        for role in roles:
            if role == "rest":
                coefficients.append(())
                continue
            base = float(rng.uniform(-1.0, 1.0))
            if role == "moving":
                values = base + 0.5 * rng.uniform(-1.0, 1.0, n_segments)
            else:  # reversing: signs alternate between some segments
                values = rng.uniform(0.2, 1.0, n_segments) * rng.choice([-1.0, 1.0], n_segments)
            coefficients.append(tuple(float(x) for x in values))
    else:  # line
        for role in roles:
            coefficients.append(() if role == "rest" else (float(rng.uniform(-1.0, 1.0)),))
    return tuple(coefficients), fractions


def _delay(rng: np.random.Generator) -> int:
    """Cycles after the trigger: mostly within the first steps, since many stops are short."""
    u = rng.uniform()
    if u < 0.5:
        return int(rng.integers(0, 4))
    if u < 0.85:
        return int(rng.integers(4, 15))
    return int(rng.integers(15, 40))


def _draw_faults(
    rng: np.random.Generator, n_axes: int, trigger_hint: int
) -> tuple[tuple[InvalidSample, ...], tuple[Correction, ...]]:
    invalid: list[InvalidSample] = []
    if rng.uniform() < 0.2:
        for _ in range(int(rng.integers(1, 4))):
            where = rng.uniform()
            if where < 0.3:  # before or at the trigger: starts the stop
                index = int(rng.integers(1, max(trigger_hint, 1) + 1))
            else:  # while braking or after standstill
                index = trigger_hint + _delay(rng)
            invalid.append(InvalidSample(index, str(rng.choice(INVALID_KINDS))))
    corrections: list[Correction] = []
    if rng.uniform() < 0.25:
        for _ in range(int(rng.integers(1, 4))):
            direction = rng.normal(0.0, 1.0, n_axes)
            direction /= max(float(np.abs(direction).max()), 1e-12)
            corrections.append(
                Correction(
                    after=_delay(rng),
                    lead=int(rng.integers(1, 5)),
                    shape=str(rng.choice(CORRECTION_SHAPES)),
                    magnitude=float(10.0 ** rng.uniform(-2.0, 2.5)),
                    direction=tuple(float(x) for x in direction),
                    length=int(rng.integers(1, 30)),
                    noise_seed=int(rng.integers(0, 2**31)),
                    bad=str(rng.choice(BAD_REVISIONS)) if rng.uniform() < 0.3 else None,
                )
            )
    return tuple(invalid), tuple(corrections)


def draw_case(seed: int, profile: str = "full") -> CaseParams:
    """Draw the parameters of case ``seed``; a draw that fails verification is redrawn.

    Parameters
    ----------
    seed
        Seed of ``numpy.random.default_rng``; case ``i`` of a sweep uses ``base_seed + i``.
    profile
        ``"full"`` (programs of 60-2000 samples, log-uniform) or ``"short"`` (30-400, for CI).
    """
    rng = np.random.default_rng(seed)
    size = PROFILES[profile]
    method = _choose(rng, METHOD_WEIGHTS)
    for attempt in range(50):
        params = _draw_once(rng, seed, size, method)
        if _verified(params):
            return dataclasses.replace(params, draws=attempt + 1)
    raise RuntimeError(f"case {seed}: no feasible trajectory in 50 draws")  # pragma: no cover


def draw_sweep_case(seed: int, profile: str = "full") -> CaseParams:
    """Case ``seed`` of a sweep: :func:`draw_case`, then the stream contract's parameters.

    Late packets, velocity and position limits and how the online stream ends are drawn from a
    stream of their own, ``default_rng([seed, 1])``, so every other parameter of a seed is that
    of :func:`draw_case` (and of draw version 2), which the tests name by seed.
    """
    return _draw_stream_contract(draw_case(seed, profile), np.random.default_rng([seed, 1]))


def _draw_stream_contract(params: CaseParams, rng: np.random.Generator) -> CaseParams:
    """Late packets, velocity and position limits, how the stream ends (see draw_sweep_case)."""
    n = params.window_end - params.window_start + 1 + params.hold
    trigger = _trigger(params.trigger_rule, params.trigger_draw, n)
    late: list[int] = []
    if rng.uniform() < 0.15:
        for _ in range(int(rng.integers(1, 4))):
            where = rng.uniform()
            index = (
                int(rng.integers(1, max(trigger, 1) + 1)) if where < 0.3 else trigger + _delay(rng)
            )
            late.append(index)
    velocity_share = float(rng.uniform(0.5, 0.99)) if rng.uniform() < 0.25 else 0.0
    position_share = float(10.0 ** rng.uniform(-3.0, 0.0)) if rng.uniform() < 0.25 else 0.0
    ends_stream = bool(rng.uniform() < 0.7)
    return dataclasses.replace(
        params,
        late=tuple(sorted(set(late))),
        velocity_share=velocity_share,
        position_share=position_share,
        ends_stream=ends_stream,
        late_stays=bool(late) and bool(rng.uniform() < 0.5),
    )


def _draw_once(rng: np.random.Generator, seed: int, size: Profile, method: str) -> CaseParams:
    n_axes = int(rng.integers(1, 13))
    family = str(rng.choice(PATH_FAMILIES, p=[0.45, 0.4, 0.15]))
    roles = _draw_roles(rng, n_axes, family)
    coefficients, fractions = _draw_path(rng, family, roles)
    n_base = int(round(_log_uniform(rng, size.min_samples, size.max_samples)))
    ramp_up = float(rng.uniform(0.05, 0.45))
    ramp_down = float(rng.uniform(0.05, 0.45))
    modulation = tuple(
        (float(rng.uniform(0.0, 0.2)), float(rng.uniform(0.5, 4.0)), float(rng.uniform(0, 6.3)))
        for _ in range(int(rng.integers(0, 4)))
    )
    start_moving = rng.uniform() < 0.3
    end_moving = rng.uniform() < 0.3
    window_start = int(rng.integers(1, max(2, n_base // 2))) if start_moving else 0
    window_end = n_base - 1
    if end_moving and window_end - window_start > 8:
        window_end = int(rng.integers(window_start + 6, n_base - 2))
    hold = 0 if window_end < n_base - 1 else int(rng.integers(0, 6))
    n_window = window_end - window_start + 1 + hold
    trigger_rule = _choose(rng, TRIGGER_RULES)
    trigger_draw = float(rng.uniform())
    trigger_hint = _trigger(trigger_rule, trigger_draw, n_window)
    invalid, corrections = _draw_faults(rng, n_axes, trigger_hint)
    ratios = tuple(_log_uniform(rng, 1.0, 30.0) for _ in range(n_axes))
    weights = tuple(_log_uniform(rng, 0.3, 3.0) for _ in range(n_axes))
    stroke = _log_uniform(rng, 1e-3, 3.0)
    offsets = tuple(float(x) for x in rng.uniform(-3.0, 3.0, n_axes))
    params = CaseParams(
        seed=seed,
        profile=size.name,
        method=method,
        n_axes=n_axes,
        cycle_time=float(rng.choice(CYCLE_TIMES)),
        family=family,
        n_base=n_base,
        roles=roles,
        path_coefficients=coefficients,
        corner_fractions=fractions,
        ramp_up=ramp_up,
        ramp_down=ramp_down,
        ramp_shape=str(
            rng.choice(["scurve", "smoothstep", "smootherstep", "cosine"], p=[0.4, 0.2, 0.2, 0.2])
        ),
        jerk_share=float(rng.uniform(0.03, 0.5)),
        modulation=modulation,
        stroke=stroke,
        offsets=offsets,
        window_start=window_start,
        window_end=window_end,
        hold=hold,
        ratios=ratios,
        weights=weights,
        usage=float(rng.uniform(0.3, 0.95)),
        trigger_rule=trigger_rule,
        trigger_draw=trigger_draw,
        invalid=invalid,
        corrections=corrections,
        held_steps=int(rng.integers(2, 9)),
        sample_type="list" if rng.uniform() < 0.3 else "ndarray",
        causality_draw=float(rng.uniform()),
        causality_tail=int(rng.integers(0, 4)),
        causality_shift=float(10.0 ** rng.uniform(-9.0, 0.0)) * float(rng.choice([-1.0, 1.0])),
    )
    return _fit_scale(params)


def _trigger(rule: str, draw: float, n_samples: int) -> int:
    last = n_samples - 1
    fixed = {"1": 1, "2": 2, "3": 3, "last": last, "last-1": last - 1}
    if rule in fixed:
        return max(1, min(fixed[rule], last))
    return 1 + min(int(draw * last), last - 1)


def _fit_scale(params: CaseParams) -> CaseParams:
    """Raise the stroke, then shrink offsets, where the jerk floor would fail.

    The per-step limits scale with the stroke; positions grow with stroke and offsets. A shape
    whose jerk limit is below the floor even relative to its own stroke cannot be fixed here and
    is redrawn by :func:`draw_case`.
    """
    shape = _shape(params)
    jbar, _ = _per_step_limits(params, shape)
    stroke = params.stroke
    smallest = float(jbar.min())
    if smallest < JERK_FLOOR:
        stroke = min(3.0, stroke * 1.01 * JERK_FLOOR / smallest)
        jbar = jbar * (stroke / params.stroke)
    ranges = np.abs(shape).max(axis=0) * stroke
    offsets = []
    for i, offset in enumerate(params.offsets):
        allowed = max(float(jbar[i]) / JERK_FLOOR - float(ranges[i]), 0.0)
        offsets.append(float(np.clip(offset, -allowed, allowed)))
    return dataclasses.replace(params, stroke=stroke, offsets=tuple(offsets))


def _verified(params: CaseParams) -> bool:
    """The desired passes check_limits at the drawn usage, above the jerk floor."""
    if params.window_end - params.window_start + 1 + params.hold < 4:
        return False
    case = build_case(params)
    q = case.q_desired
    report = pathstop.check_limits(q, case.limits, start=case.check_from)
    if not report.ok:
        return False
    moving = bool(np.any(q != q[0]))
    if moving and not (0.3 * (1 - 1e-9) <= case.desired_usage <= 0.95 * (1 + 1e-9)):
        return False
    scale = np.maximum(1.0, np.abs(q).max(axis=0))
    return bool(np.all(case.limits.jbar >= JERK_FLOOR * scale * (1 - 1e-9)))


# ----------------------------------------------------------------------------------------------
# building


def _ramp(x: np.ndarray, shape: str, jerk_share: float = 0.25) -> np.ndarray:
    """A rest-to-one ramp on ``x`` in ``[0, 1]`` (clipped outside).

    ``"scurve"`` is the velocity of a jerk-limited move: trapezoidal acceleration whose rise and
    fall each take ``jerk_share`` of the ramp. The others are polynomial or cosine steps.
    """
    x = np.clip(x, 0.0, 1.0)
    if shape == "scurve":
        rho = jerk_share
        v = np.where(
            x < rho,
            x * x / (2.0 * rho),
            np.where(x <= 1.0 - rho, x - 0.5 * rho, 1.0 - rho - (1.0 - x) ** 2 / (2.0 * rho)),
        )
        return np.asarray(v / (1.0 - rho), dtype=np.float64)
    if shape == "smoothstep":
        return x * x * (3.0 - 2.0 * x)
    if shape == "smootherstep":
        return x * x * x * (10.0 + x * (-15.0 + 6.0 * x))
    return 0.5 - 0.5 * np.cos(math.pi * x)


def _path_parameter(params: CaseParams) -> np.ndarray:
    """u(k) in [0, 1] for the base samples: the integral of a rest-to-rest speed profile."""
    tau = np.arange(params.n_base, dtype=np.float64) / (params.n_base - 1)
    speed = _ramp(tau / params.ramp_up, params.ramp_shape, params.jerk_share) * _ramp(
        (1.0 - tau) / params.ramp_down, params.ramp_shape, params.jerk_share
    )
    for amplitude, frequency, phase in params.modulation:
        speed = speed * (1.0 + amplitude * np.sin(2.0 * math.pi * frequency * tau + phase))
    u = np.cumsum(speed)
    return np.asarray(u / u[-1], dtype=np.float64)


def _path_positions(params: CaseParams, u: np.ndarray) -> np.ndarray:
    """Positions of the unscaled path at path parameters ``u``, shape ``(len(u), n_axes)``."""
    q = np.zeros((u.size, params.n_axes))
    if params.family == "fourier":
        for i, terms in enumerate(params.path_coefficients):
            if not terms:
                continue
            column = terms[0] * u
            for h in range(1, len(terms), 3):
                amp, freq, phase = terms[h : h + 3]
                column = column + amp * (np.sin(2.0 * math.pi * freq * u + phase) - math.sin(phase))
            q[:, i] = column
    elif params.family == "corners":
        n_segments = (len(params.corner_fractions) + 1) // 2
        lengths = np.array(params.corner_fractions[:n_segments])
        blends = np.array(params.corner_fractions[n_segments:])
        ends = np.cumsum(lengths)
        # velocity direction along u: segment values, blended smoothly around each corner
        du = np.diff(u, prepend=u[0])
        # segment m has weight w_{m-1} (1 - w_m), w the smooth step around corner m; blends are
        # at most as wide as the shorter neighbour, so they never overlap and weights sum to 1
        steps = np.ones((u.size, n_segments + 1))
        steps[:, n_segments] = 0.0
        for c in range(n_segments - 1):
            width = blends[c] * min(lengths[c], lengths[c + 1])
            steps[:, c + 1] = _ramp((u - (ends[c] - 0.5 * width)) / width, "smootherstep")
        weights = steps[:, :n_segments] * (1.0 - steps[:, 1:])
        for i, values in enumerate(params.path_coefficients):
            if values:
                q[:, i] = np.cumsum(du * (weights @ np.array(values)))
    else:
        for i, terms in enumerate(params.path_coefficients):
            if terms:
                q[:, i] = terms[0] * u
    return q


def _shape(params: CaseParams) -> np.ndarray:
    """The window of the unit-stroke trajectory, held samples appended, without offsets."""
    q = _path_positions(params, _path_parameter(params))
    span = float(np.abs(q - q[0]).max())
    if span > 0.0:
        q = (q - q[0]) / span
    window = q[params.window_start : params.window_end + 1]
    if params.hold:
        window = np.concatenate([window, np.repeat(window[-1:], params.hold, axis=0)])
    return np.asarray(window, dtype=np.float64)


def _per_step_limits(params: CaseParams, shape: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """jbar and abar such that the stroke-scaled shape uses ``usage`` of the binding limit."""
    check_from = 3 if params.starts_moving else 0
    weights = np.array(params.weights)
    ratios = np.array(params.ratios)
    _, a, j = pathstop.backward_differences(shape * params.stroke)
    a, j = np.abs(a[check_from:]), np.abs(j[check_from:])
    use = 0.0
    if a.size:
        use = float(max((a / (ratios * weights)).max(), (j / weights).max()))
    scale = use / params.usage if use > 0.0 else 1e-5
    jbar = weights * scale
    return jbar, ratios * jbar


def _with_motion_range(
    params: CaseParams, q: np.ndarray, limits: pathstop.Limits
) -> pathstop.Limits:
    """``limits`` with the velocity and position limits of the shares in ``params``."""
    max_velocity = None
    if params.velocity_share > 0.0:
        v, _, _ = pathstop.backward_differences(q)
        speed = np.abs(v).max(axis=0)
        floor = 16.0 * limits.abar  # an axis at rest still gets a limit it can brake within
        max_velocity = np.maximum(speed / params.velocity_share, floor) / params.cycle_time
    position_limits = None
    if params.position_share > 0.0:
        low, high = q.min(axis=0), q.max(axis=0)
        margin = np.maximum(params.position_share * (high - low), 16.0 * limits.abar)
        position_limits = np.column_stack([low - margin, high + margin])
    return pathstop.Limits(
        limits.max_acceleration,
        limits.max_jerk,
        limits.cycle_time,
        max_velocity=max_velocity,
        position_limits=position_limits,
    )


def build_case(params: CaseParams) -> Case:
    """Arrays of a case, from its parameters alone (no random numbers)."""
    shape = _shape(params)
    jbar, abar = _per_step_limits(params, shape)
    q = np.asarray(shape * params.stroke + np.array(params.offsets), dtype=np.float64)
    limits = pathstop.Limits.from_per_step(abar, jbar, cycle_time=params.cycle_time)
    if params.velocity_share > 0.0 or params.position_share > 0.0:
        limits = _with_motion_range(params, q, limits)
    check_from = 3 if params.starts_moving else 0
    _, a, j = pathstop.backward_differences(q)
    usage = 0.0
    if q.shape[0] > check_from:
        usage = float(
            max(
                (np.abs(a[check_from:]) / limits.abar).max(),
                (np.abs(j[check_from:]) / limits.jbar).max(),
            )
        )
    q.setflags(write=False)
    trigger = _trigger(params.trigger_rule, params.trigger_draw, q.shape[0])
    return Case(params, q, limits, trigger, check_from, usage)
