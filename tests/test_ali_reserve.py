"""The reserve of "ali" for the unreceived path, and its check of the next step.

Beyond the newest sample the final ramp plans with a bound on how much a desired trajectory
within the limits can steepen the curve (``AliOptions.beyond_reserve``); a step after which no next
step passes the check, on the path continued by its extrapolation, is replaced by one that
brakes less (``Ali._viable``, ``Ali._rescue``).
"""

from unittest.mock import patch

import numpy as np
import pytest
from benchmarks.bench_stop_map import kr16_limits, ptp_program
from benchmarks.fuzz.cases import draw_case
from benchmarks.fuzz.invariants import run_case

import pathstop
from ali_tuning import tuned
from pathstop import AliOptions, corpus
from pathstop.curve import segment, tangent
from pathstop.methods import METHODS
from pathstop.methods.ali import Ali
from pathstop.methods.ali.tuning import TUNING
from pathstop.path import DesiredPath

RESCUED = ("spline", 3152769989, "spline/3152769989/inside@874")
"""A corpus stop (`make bench`, seed 0) that left the path before the check of the next step."""


def _slope_weights(s, n_increments=20, newest=10):
    """Weights of ``q'(s) - T(newest)`` on the second differences of the samples.

    The curve is linear in the samples, so its slope at ``s`` minus the tangent at the newest
    sample is a weighted sum of the second differences ``q(j) - 2 q(j-1) + q(j-2)``.
    """
    m, t = int(np.floor(s)), s - np.floor(s)

    def slope_minus_tangent(increments):
        q = np.cumsum(np.cumsum(increments))
        path = DesiredPath(1)
        for x in q:
            path.append([float(x)])
        c = [x[0] for x in segment(path, m)]
        slope = c[1] + t * (2 * c[2] + t * (3 * c[3] + t * (4 * c[4] + t * 5 * c[5])))
        return slope - tangent(path, newest)[0]

    base = slope_minus_tangent(np.zeros(n_increments))
    return np.array(
        [slope_minus_tangent(np.eye(n_increments)[j]) - base for j in range(n_increments)]
    )


@pytest.mark.parametrize(
    ("d", "growth"), [(1, 10.0 / 3.0), (2, 11.0 / 3.0), (3, 14.0 / 3.0), (5, 20.0 / 3.0)]
)
def test_the_slope_grows_by_at_most_a_times_d_plus_five_thirds_at_the_samples(d, growth):
    # d + 5/3 from two samples on; d + 7/3 one sample on (the tangent's weights, 11/6 ... 2/6)
    total = np.abs(_slope_weights(10.0 + d)).sum()
    assert total == pytest.approx(growth, abs=1e-9)


def test_between_the_samples_the_slope_grows_by_at_most_a_times_d_plus_2_62():
    excess = [np.abs(_slope_weights(s)).sum() - (s - 10.0) for s in np.linspace(10, 13, 121)]
    assert max(excess) <= 2.62
    assert max(excess) > 2.6  # the quintic overshoots between samples: the constant is needed
    assert (
        AliOptions().beyond_reserve * 1.0 >= 2.62
    )  # the planned bound, reserve * A (d + 1), covers it


STAGE_3B_OFF = {"recoverable": False, "capacity_window": 5}
"""The checks of the next step are measured by themselves: stage 3b (on by default) keeps these
stops from braking into the dead ends they guard against (``test_stage_3b_...`` below). Without
it the final approach plans with the smallest capacity of the last five steps, which stage 3b
makes unnecessary (``Tuning.capacity_window``)."""


def _rescued_case():
    family, seed, name = RESCUED
    return next(c for c in corpus.spline_cases(seed) if c.name == name)


def test_a_stop_that_had_no_next_step_is_rescued_on_the_path():
    case = _rescued_case()
    with tuned(**STAGE_3B_OFF):
        result = pathstop.simulate_stop(case.q_desired, case.trigger, case.limits, method="ali")
    assert result.status is pathstop.StopStatus.STOPPED
    report = result.check()
    assert report.limits.ok and not report.rebound
    # without the check of the next step the same stop ends off the path (within the limits)
    with patch.object(Ali, "_viable", lambda *args: True), tuned(**STAGE_3B_OFF):
        without = pathstop.simulate_stop(case.q_desired, case.trigger, case.limits, "ali")
    assert without.left_path
    assert without.check().limits.ok


def test_the_rescue_takes_a_step_that_brakes_less():
    case = _rescued_case()
    taken = []
    original = Ali._rescue

    def recording(self, path, s, q, s1, *args):
        out = original(self, path, s, q, s1, *args)
        taken.append((s1, s, out[0]))
        return out

    with patch.object(Ali, "_rescue", recording), tuned(**STAGE_3B_OFF):
        pathstop.simulate_stop(case.q_desired, case.trigger, case.limits, method="ali")
    assert taken, "the check of the next step never failed"
    assert any(s_new > s for _, s, s_new in taken)
    assert all(s_new >= s for _, s, s_new in taken)


def test_the_predicted_segments_are_not_kept():
    case = _rescued_case()
    seen = []
    original = Ali._viable

    def checking(self, path, *args):
        out = original(self, path, *args)
        k = path.newest
        seen.append(
            any(m in self._cache._segments for m in range(k, k + AliOptions().viable_depth + 1))
        )
        return out

    with patch.object(Ali, "_viable", checking), patch.dict(METHODS, {"ali": Ali}):
        pathstop.simulate_stop(case.q_desired, case.trigger, case.limits, method="ali")
    assert seen and not any(seen)


NO_CREDIT = {"arrival_credit": 0.0, "reach_floor": 2.0, "cubic_depth": 0}
"""The reserve without the arrival credit, with which the two-step checks were measured."""


def test_the_bound_from_the_acceleration_limit_speeds_up_stops_on_lines():
    cases = corpus.straight_lines(40, seed=3)

    def steps(beyond_reserve):
        # the ramp in s, which plans with the reserve (the joint-space ramp that lines get by
        # default plans without one: tests/test_ali_straight.py)
        # (without the arrival credit of the defaults, which leaves the reserve
        # less to do: with it the bound saves 0.2 % of these steps, 3,538 -> 3,530)
        with (
            tuned(beyond_reserve=beyond_reserve),
            tuned(straight_tolerance=-1.0),
            tuned(**NO_CREDIT),
        ):
            return [
                pathstop.simulate_stop(c.q_desired, c.trigger, c.limits, "ali").stop_steps
                for c in cases
            ]

    with_bound = steps(AliOptions().beyond_reserve)
    jerk_only = steps(float("inf"))  # the jerk bound alone, as before
    # not stop by stop (a different braking history can end a step later), but overall
    assert sum(with_bound) < 0.98 * sum(jerk_only)
    assert sum(a < b for a, b in zip(with_bound, jerk_only)) >= len(cases) // 2
    assert all(a <= b + 1 for a, b in zip(with_bound, jerk_only))


# Blended PTP moves of the KR 16-2 stop-map benchmark: the stop-map stops that go off the path
# with a one-step check (viable_depth 1, no rescue_halvings, no viable_margin), and 1381, which the
# halvings sent off the path when they were tried before the evenly spaced points. Each has an
# on-path stop within the limits (found with hindsight by the solver of
# benchmarks/onpath_optimum.py, with s(m) <= m), but the axes run near their limits through a
# reversal of axis 2, so the steps that keep a next step within the limits form a corridor a few
# 1e-3 samples wide.
NARROW_CORRIDOR = (226, 408, 409, 1381, 1382, 1526, 4065, 7624)


@pytest.mark.parametrize(
    ("viable_depth", "rescue_halvings", "viable_margin", "off_path"),
    [
        (
            1,
            0,
            0.0,
            {226, 408, 409, 1382, 1526, 4065, 7624},
        ),  # one step checked, no halvings, no margin
        (2, 8, 0.0, {1382, 4065}),  # the margin: predicted samples are not the ones that arrive
        (1, 8, 0.03, {1526, 7624}),  # two steps checked: the dead end shows a step earlier
        (2, 0, 0.03, {408, 409, 4065}),  # the halvings find the corridor between the points
        (2, 8, 0.03, set()),  # two steps, the halvings and the margin
    ],
)
def test_a_narrow_corridor_needs_two_steps_checked_with_a_margin_and_a_finer_rescue(
    viable_depth, rescue_halvings, viable_margin, off_path
):
    limits = kr16_limits()
    program = ptp_program(10001, limits)
    off = set()
    changes = {
        "viable_depth": viable_depth,
        "rescue_halvings": rescue_halvings,
        "viable_margin": viable_margin,
    }
    with tuned(**NO_CREDIT, **changes, **STAGE_3B_OFF):
        for trigger in NARROW_CORRIDOR:
            result = pathstop.simulate_stop(program[: trigger + 400], trigger, limits, "ali")
            assert result.check().limits.ok, trigger  # off the path or not: within the limits
            if result.status is not pathstop.StopStatus.STOPPED or result.left_path:
                assert result.left_path, trigger
                off.add(trigger)
    assert off == off_path


CREDIT = {"arrival_credit": 0.5, "reach_floor": 1.0, "viable_depth": 4, "cubic_depth": 0}
"""The arrival credit with one step on the cubic extrapolation (the defaults check more steps
there): it brakes harder early, into narrower corridors."""

CREDIT_CORRIDOR = (1522, 4229, 7620, 7621, 7622, 7624)
"""KR 16-2 stop-map triggers that leave the path with some of that setting's checks."""


@pytest.mark.parametrize(
    ("changes", "off_path"),
    [
        ({"viable_depth": 2}, {1522, 7620, 7621, 7622}),  # two steps checked
        ({}, set()),  # four steps, on the quadratic extrapolation alone
        ({"cubic_depth": 4}, set()),  # and on the cubic one too
        ({"cubic_depth": 1}, set()),
    ],
)
def test_with_the_arrival_credit_the_check_needs_four_steps(changes, off_path):
    limits = kr16_limits()
    program = ptp_program(10001, limits)
    off = set()
    with tuned(**{**CREDIT, **changes, **STAGE_3B_OFF}):
        for trigger in CREDIT_CORRIDOR:
            result = pathstop.simulate_stop(program[: trigger + 400], trigger, limits, "ali")
            assert result.check().limits.ok, trigger
            if result.status is not pathstop.StopStatus.STOPPED or result.left_path:
                assert result.left_path, trigger
                off.add(trigger)
    assert off == off_path


def test_the_cubic_extrapolation_continues_a_constant_jerk():
    # q(k) = k^3 / 6 per axis: the quadratic misses the next sample by the jerk, the cubic not
    path = DesiredPath(2)
    for k in range(6):
        path.append([k**3 / 6.0, -2.0 * k**3 / 6.0])
    assert path.predicted(cubic=True) == pytest.approx([6**3 / 6.0, -2.0 * 6**3 / 6.0])
    quadratic = path.predicted()
    assert quadratic[0] == pytest.approx(6**3 / 6.0 - 1.0)  # off by the third difference, 1


@pytest.mark.parametrize(("cubic_depth", "status"), [(1, "off_path"), (2, "stopped")])
def test_a_fuzz_stop_needs_two_steps_checked_on_the_cubic_extrapolation(cubic_depth, status):
    # clean full fuzz program 20291368 (3 axes, the 100,000-case sweep): one step on
    # the cubic extrapolation passes a step that two show to be a dead end
    with tuned(cubic_depth=cubic_depth, **STAGE_3B_OFF):
        outcome = run_case(draw_case(20291368, "full"))
    assert outcome.kind == "clean" and outcome.limits_ok
    assert ("off_path" if outcome.left_path else outcome.status) == status


def test_a_corpus_stop_needs_four_steps_checked_on_the_cubic_extrapolation():
    # corpus seed 15: with two steps on the cubic
    # extrapolation, neither the check nor its rescue finds a viable step at the second and
    # third braking steps, and the fourth has no s within the limits
    name = "corner/771287210/blend-middle@418"
    case = next(c for c in corpus.corner_cases(771287210) if c.name == name)
    for depth, status in ((2, pathstop.StopStatus.OFF_PATH), (4, pathstop.StopStatus.STOPPED)):
        with tuned(cubic_depth=depth, **STAGE_3B_OFF):
            result = pathstop.simulate_stop(case.q_desired, case.trigger, case.limits, "ali")
        assert result.check().limits.ok, depth
        assert result.status is status, depth
    assert TUNING.cubic_depth is None and AliOptions().viable_depth == 4


def test_stage_3b_keeps_the_stops_of_the_weakest_checks_on_the_path():
    # the dead ends the checks of the next step guard against, with the weakest of them: stage
    # 3b does not brake into them (within the share the received program used)
    limits = kr16_limits()
    program = ptp_program(10001, limits)
    with tuned(**NO_CREDIT, viable_depth=1, rescue_halvings=0, viable_margin=0.0):
        for trigger in NARROW_CORRIDOR:
            result = pathstop.simulate_stop(program[: trigger + 400], trigger, limits, "ali")
            assert result.check().limits.ok, trigger
            assert result.status is pathstop.StopStatus.STOPPED and not result.left_path, trigger
    with tuned(cubic_depth=1):
        outcome = run_case(draw_case(20291368, "full"))
    assert outcome.kind == "clean" and outcome.limits_ok and not outcome.left_path
    with patch.object(Ali, "_viable", lambda *args: True):
        case = _rescued_case()
        result = pathstop.simulate_stop(case.q_desired, case.trigger, case.limits, "ali")
    assert result.status is pathstop.StopStatus.STOPPED and not result.left_path
