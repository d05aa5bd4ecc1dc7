import numpy as np
import pytest

import pathstop
from pathstop import InvalidInputError, Limits


def test_per_step_units_follow_the_appendix():
    limits = Limits([5.0, 10.0], [50.0, 100.0], cycle_time=0.004)
    np.testing.assert_allclose(limits.abar, [5.0 * 0.004**2, 10.0 * 0.004**2])
    np.testing.assert_allclose(limits.jbar, [50.0 * 0.004**3, 100.0 * 0.004**3])
    assert limits.n_axes == 2


def test_limits_are_read_only():
    limits = Limits([1.0], [2.0], 0.01)
    with pytest.raises(ValueError):
        limits.abar[0] = 3.0


def test_scalar_limits_need_axis_count():
    assert Limits(2.0, 3.0, 0.01, n_axes=3).n_axes == 3
    with pytest.raises(InvalidInputError, match="n_axes"):
        Limits(2.0, 3.0, 0.01)


def test_from_per_step_round_trips():
    limits = Limits.from_per_step([1e-4, 2e-4], [1e-6, 3e-6], cycle_time=0.004)
    np.testing.assert_allclose(limits.abar, [1e-4, 2e-4])
    np.testing.assert_allclose(limits.jbar, [1e-6, 3e-6])


@pytest.mark.parametrize(
    ("acc", "jerk", "t0", "pattern"),
    [
        ([1.0, -2.0], [1.0, 1.0], 0.004, r"max_acceleration of axis 1 must be positive, got -2"),
        ([1.0, 2.0], [1.0, 0.0], 0.004, r"max_jerk of axis 1 must be positive, got 0"),
        ([1.0, np.nan], [1.0, 1.0], 0.004, r"max_acceleration must be finite: axis 1 is nan"),
        ([1.0, 1.0], [np.inf, 1.0], 0.004, r"max_jerk must be finite: axis 0 is inf"),
        ([1.0, 1.0], [1.0, 1.0], 0.0, r"cycle_time must be a positive finite number, got 0.0"),
        ([1.0, 1.0], [1.0, 1.0], np.nan, r"cycle_time"),
        ([1.0, 1.0], [1.0, 1.0, 1.0], 0.004, r"max_jerk must have 2 entries"),
        ([[1.0]], [1.0], 0.004, r"max_acceleration must be a non-empty 1-D"),
        (["a"], [1.0], 0.004, r"max_acceleration must be numeric"),
        (["5"], [1.0], 0.004, r"max_acceleration must be numeric"),
        ([True], [1.0], 0.004, r"max_acceleration must be numeric"),
        ([1.0], [2 + 0j], 0.004, r"max_jerk must be numeric"),
    ],
)
def test_bad_limits_name_field_axis_and_value(acc, jerk, t0, pattern):
    with pytest.raises(InvalidInputError, match=pattern):
        Limits(acc, jerk, t0)


def test_invalid_input_error_is_a_value_error():
    assert issubclass(pathstop.InvalidInputError, ValueError)
    assert issubclass(pathstop.InvalidInputError, pathstop.PathstopError)
