"""The robust ALI on a blended corner (vertical to horizontal line), where the paper's ALI fails."""

import numpy as np
import pytest

import pathstop
from ali_tuning import tuned
from pathstop import AliOptions, corpus
from pathstop.final_stop import reduced_acceleration_limit
from pathstop.methods.ali import Ali
from pathstop.methods.base import StepLimits
from pathstop.path import DesiredPath
from trajectories import blended_corner, corner_limits

TRIGGERS = range(130, 380, 25)


@pytest.fixture(scope="module")
def corner():
    return blended_corner(speed=0.004, blend_steps=125, n_samples=500), corner_limits()


def test_paper_ali_fails_inside_the_blend(corner):
    q, limits = corner
    worst = max(
        pathstop.simulate_stop(q, t, limits, method="ali-paper").check().limits.worst_ratio
        for t in TRIGGERS
    )
    assert worst > 10.0  # infeasible steps jump to q_d(k): many times the limits


def test_robust_ali_stays_within_limits_on_the_path_and_stops(corner):
    q, limits = corner
    for trigger in TRIGGERS:
        result = pathstop.simulate_stop(q, trigger, limits, method="ali")
        report = result.check()
        assert result.status is pathstop.StopStatus.STOPPED, trigger
        assert report.limits.ok, (trigger, report.limits.worst_ratio)
        assert not report.rebound
        assert np.all(np.diff(result.s) >= 0.0)


def test_commands_lie_on_the_curve_through_the_samples(corner):
    q, limits = corner
    trigger = 230
    result = pathstop.simulate_stop(q, trigger, limits, method="ali")
    path = DesiredPath(2)
    for row in q:
        path.append(row.tolist())
    curve = Ali()
    on_curve = np.array([curve._point(path, s) for s in result.s[trigger:]])
    np.testing.assert_array_equal(on_curve, result.q[trigger:])
    # and no farther from the sample polyline than the curve itself is
    dense = np.array(
        [curve._point(path, s) for s in np.linspace(trigger - 1, q.shape[0] - 2, 40_000)]
    )
    curve_gap = pathstop.path_deviation(dense, q).max()
    assert pathstop.path_deviation(result.q[trigger:], q).max() <= curve_gap + 1e-12


def test_stop_time_on_straight_lines_against_the_per_axis_bound():
    # a fixed, seeded sample of straight lines in 1-6 axes: within the limits, never faster than
    # the bound, and within twice it (the stop time itself is a benchmark figure: its target is
    # median <= 1.05; ali measures about 1.07 on lines, benchmarks/RESULTS.md)
    from lp_bound import lp_stop_steps

    rng = np.random.default_rng(7)
    ratios = []
    for _ in range(30):
        n = int(rng.integers(1, 7))
        abar = rng.uniform(1e-5, 1e-3, n)
        jbar = abar / rng.uniform(1, 25)
        direction = rng.uniform(-1, 1, n)
        direction /= np.abs(direction).max()
        speed = rng.uniform(0.05, 1) * 40 * np.min(abar / np.maximum(np.abs(direction), 1e-9))
        trigger = int(rng.integers(3, 60))
        q = np.outer(speed * np.arange(trigger + 500), direction)
        limits = pathstop.Limits.from_per_step(abar, jbar, 0.004)
        result = pathstop.simulate_stop(q, trigger, limits, method="ali")
        assert result.check().ok
        bound = max(
            lp_stop_steps(q[trigger - 3 : trigger, i], abar[i] * (1 - 1e-6), jbar[i] * (1 - 1e-6))
            for i in range(n)
        )
        ratios.append(result.stop_steps / bound)
    assert min(ratios) >= 1.0
    assert max(ratios) <= 2.0


def test_a_plan_whose_stop_ends_a_rounding_over_its_jerk_is_kept():
    # The stop of (7)-(10) ends, in exact arithmetic, with a step of exactly its jerk; in floats
    # about half the states exceed it by ~1e-13 (here 5e-13). A plan must not be dropped for
    # that alone: its exact check on the positions decides.
    acc_s, jerk_s, sigma, alpha = 0.05, 0.01, 0.25, -0.02
    s0 = 10.0
    s1, s2 = s0 - sigma, s0 - sigma - (sigma - alpha)
    sa, sb, sc, needed = s0, s1, s2, 0.0
    while (sa - sb, (sa - sb) - (sb - sc)) != (0.0, 0.0):
        step, accel = sa - sb, (sa - sb) - (sb - sc)
        nxt = max(
            step - reduced_acceleration_limit(step, accel, acc_s, jerk_s),
            step + accel - jerk_s,
            0.0,
        )
        needed = max(needed, nxt - (step + accel))
        sc, sb, sa = sb, sa, sa + nxt
    assert jerk_s < needed <= jerk_s / AliOptions().final_share  # the premise: a hair over its jerk

    h = 1e-3  # rad per sample, one axis on a line
    path = DesiredPath(1)
    path.samples = [[h * m] for m in range(40)]
    method = Ali()
    q0, q1, q2 = (method._point(path, s) for s in (s0, s1, s2))
    v1 = [q1[0] - q2[0]]
    limits = StepLimits([acc_s * h], [jerk_s * h], [1.5 * acc_s * h], [1.5 * jerk_s * h], True)
    plan = method._braking_plan(path, s0, q0, s1, s2, q1, v1, acc_s, jerk_s, limits)
    assert plan is not None and plan[-1] == plan[-2]  # to standstill, and held
    q = np.array([q2[0], q1[0], q0[0]] + [method._point(path, s)[0] for s in plan])
    a = np.diff(q, 2)
    assert np.all(np.abs(a) <= 1.5 * acc_s * h) and np.all(np.abs(np.diff(a)) <= 1.5 * jerk_s * h)


def test_look_ahead_plans_shorten_the_slow_curved_stops():
    # the checked plans of stage 6 let a stop brake at the final approach's jerk once the rest
    # of it lies on received samples; without them the last steps follow the final approach
    # alone; measured on these 800 curved stops: p90 1.143 of the per-axis bound, 1.156 without
    # them, p95 1.250 either way
    cases = [c for c in corpus.generate(1000, seed=0) if c.family != "line"]
    bounds = [pathstop.lower_bound_steps(c.q_desired, c.trigger, c.limits) for c in cases]

    def tail() -> tuple[float, float]:
        ratios = []
        for case, bound in zip(cases, bounds):
            result = pathstop.simulate_stop(case.q_desired, case.trigger, case.limits, "ali")
            assert result.status is pathstop.StopStatus.STOPPED, case.name
            if bound > 0:
                ratios.append(result.stop_steps / bound)
        return float(np.percentile(ratios, 90)), float(np.percentile(ratios, 95))

    harder = tail()
    with tuned(plan_jerk_factors=()):
        before = tail()
    assert harder[0] < before[0] and harder[1] <= before[1], (harder, before)
