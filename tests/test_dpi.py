import math

import pytest

from pathstop.methods.base import StepLimits
from pathstop.methods.dpi import Dpi
from pathstop.path import DesiredPath
from pathstop.status import ConstraintKind


def _path(*samples):
    path = DesiredPath(len(samples[0]))
    for sample in samples:
        path.append(list(sample))
    return path


def _limits(acc, jerk):
    return StepLimits(list(acc), list(jerk), list(acc), list(jerk))


def test_eq_2_acceleration_bound_scales_the_increment():
    # one axis, v = 1.0, abar = 0.25, jerk unbounded: v_c(k) = v - abar = 0.75
    path = _path([0.0], [1.0], [2.0])
    out = Dpi().step(path, q1=[1.0], v1=[1.0], a1=[0.0], s_prev=1.0, limits=_limits([0.25], [9]))
    assert out.q == [pytest.approx(1.75)]  # alpha = (1 - 0.25) / (2 - 1) = 0.75, eq. (2), (1)
    assert out.active.axis == 0 and out.active.kind is ConstraintKind.ACCELERATION
    assert math.isnan(out.s)


def test_eq_3_jerk_bound_with_previous_acceleration():
    # v = 1.0, a = -0.2, jbar = 0.1: v_c(k) >= v + a - jbar = 0.7
    path = _path([0.0], [1.0], [2.0])
    out = Dpi().step(path, [1.0], [1.0], [-0.2], 1.0, _limits([9.0], [0.1]))
    assert out.q == [pytest.approx(1.7)]
    assert out.active.kind is ConstraintKind.JERK


def test_eq_4_takes_the_most_critical_axis():
    # axis 0 needs alpha 0.5, axis 1 needs alpha 0.8: alpha = 0.8 for both
    path = _path([0.0, 0.0], [1.0, 1.0], [2.0, 2.0])
    out = Dpi().step(path, [1.0, 1.0], [1.0, 1.0], [0.0, 0.0], 1.0, _limits([0.5, 0.2], [9, 9]))
    assert out.q == [pytest.approx(1.8), pytest.approx(1.8)]
    assert out.active.axis == 1


def test_stop_within_one_step_when_slow():
    path = _path([0.0], [0.1], [0.2])
    out = Dpi().step(path, [0.1], [0.1], [0.0], 1.0, _limits([0.5], [0.5]))
    assert out.q == [0.1] and out.active is None and out.feasible


def test_alpha_is_truncated_to_one_and_the_overshoot_is_reported():
    # the desired pose is closer than the braking bound allows: alpha would be 2, truncated to 1
    path = _path([0.0], [1.0], [1.25])
    out = Dpi().step(path, [1.0], [1.0], [0.0], 1.0, _limits([0.5], [9]))
    assert out.q == [1.25]
    assert not out.feasible  # acceleration 0.25 - 1 = -0.75 exceeds 0.5
