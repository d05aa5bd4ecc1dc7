"""The search of "ali" for a step within the limits when the planned one fails the check.

Newton steps on the linearised feasible range come first, then a search on both sides of the
plan; if that finds nothing, ``TUNING.wide_search`` searches the whole range up to the newest
sample. Where the desired trajectory slows down, the only steps within the limits can lie well
ahead of a plan that brakes: the robot has to speed up along the path for a step.
"""

from unittest.mock import patch

import pytest

import pathstop
from ali_tuning import tuned
from pathstop import corpus
from pathstop.methods import METHODS
from pathstop.methods.ali import Ali

SPEEDS_UP = "spline/1705479427/slowing-down@776"
"""A stop of corpus seed 1 that, with ``arrival_credit`` 0.5, meets a step of that kind."""

CREDIT = {"arrival_credit": 0.5, "reach_floor": 1.0, "recoverable": False}
"""Measured without stage 3b, which does not brake into that step (see the last test)."""


def _case() -> corpus.Case:
    return next(c for c in corpus.spline_cases(1705479427) if c.name == SPEEDS_UP)


@pytest.mark.parametrize("python", [True, False], ids=["python", "registered"])
def test_the_wide_search_keeps_a_slowing_stop_on_the_path(python):
    case = _case()
    methods = {"ali": Ali} if python else {}
    with patch.dict(METHODS, methods), tuned(**CREDIT):
        found = pathstop.simulate_stop(case.q_desired, case.trigger, case.limits, "ali")
        with tuned(wide_search=False):
            narrow = pathstop.simulate_stop(case.q_desired, case.trigger, case.limits, "ali")
    assert found.status is pathstop.StopStatus.STOPPED
    report = found.check()
    assert report.limits.ok and not report.rebound
    # without it, no step near the plan passes the check and the stop leaves the path
    assert narrow.left_path
    assert narrow.check().limits.ok


def test_the_step_found_lies_beyond_both_sides_of_the_plan():
    case = _case()
    settled = []
    original = Ali._settle

    def recording(self, path, s_plan, s1, *args):
        out = original(self, path, s_plan, s1, *args)
        settled.append((s_plan, s1, out[0], out[2]))
        return out

    with (
        patch.dict(METHODS, {"ali": Ali}),
        tuned(**CREDIT),
        patch.object(Ali, "_settle", recording),
    ):
        pathstop.simulate_stop(case.q_desired, case.trigger, case.limits, "ali")
    wide = [
        (s_plan, s1, s)
        for s_plan, s1, s, feasible in settled
        if feasible and s > s_plan + max(2.0 * (s_plan - s1), 1e-6)
    ]
    assert wide, "no step was found only by the wide search"
    # the plan braked to a halt within the step; the step found moves on by most of a sample
    assert any(s_plan == s1 and s - s1 > 0.5 for s_plan, s1, s in wide)


def test_with_stage_3b_the_stop_stays_on_the_path_without_the_wide_search():
    case = _case()
    with tuned(**{**CREDIT, "recoverable": True, "wide_search": False}):
        result = pathstop.simulate_stop(case.q_desired, case.trigger, case.limits, "ali")
    assert result.status is pathstop.StopStatus.STOPPED and not result.left_path
    assert result.check().limits.ok
