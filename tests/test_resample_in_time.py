import math

import numpy as np
import pytest

import pathstop
from pathstop.resample import resample_in_time, resample_program


def smoothstep(t, duration):
    tau = t / duration
    return tau * tau * (3.0 - 2.0 * tau)  # a cubic at rest at both ends


def test_even_stamps_are_resample_program_at_the_cycle_over_the_spacing():
    rng = np.random.default_rng(1)
    q = rng.normal(size=(9, 3))
    times = 0.125 * np.arange(9)
    cycle = 1.0 / 256.0  # 32 cycles per step: the override 1/32 exactly
    out = resample_in_time(times + 3.0, q, cycle)
    np.testing.assert_array_equal(out, resample_program(q, cycle / 0.125))
    assert out.shape == (8 * 32 + 1, 3)
    np.testing.assert_array_equal(resample_in_time(times, q, 0.125), q)


def test_uneven_stamps_reproduce_a_cubic_at_rest_at_both_ends():
    # the clamped spline with zero end slopes is exact on such a cubic, whatever the knots
    times = np.array([0.0, 0.1, 0.35, 0.4, 0.72, 1.0])
    q = np.stack([smoothstep(times, 1.0), -2.0 * smoothstep(times, 1.0)], axis=1)
    cycle = 0.004
    out = resample_in_time(times, q, cycle)
    assert out.shape == (251, 2)
    t = np.arange(251) * cycle
    t[-1] = 1.0
    expected = np.stack([smoothstep(t, 1.0), -2.0 * smoothstep(t, 1.0)], axis=1)
    assert np.abs(out - expected).max() <= 4 * np.finfo(float).eps


def test_points_on_a_cycle_are_kept_bit_for_bit_and_the_last_point_ends_it():
    times = np.array([0.0, 0.125, 0.5, 0.53])
    q = np.array([[0.0], [0.3], [0.1], [0.7]])
    out = resample_in_time(times, q, 0.0625)
    assert out.shape == (math.ceil(0.53 / 0.0625) + 1, 1)
    assert out[2, 0] == 0.3 and out[8, 0] == 0.1 and out[-1, 0] == 0.7 and out[0, 0] == 0.0


def test_a_finer_plan_than_the_cycle_is_sampled_down():
    times = 0.001 * np.arange(1001)
    q = smoothstep(times, 1.0)[:, None]
    out = resample_in_time(times, q, 0.004)
    assert out.shape == (251, 1)
    np.testing.assert_array_equal(out[:, 0], q[::4, 0])


@pytest.mark.parametrize(
    ("times", "message"),
    [
        ([0.0, 0.1, 0.1, 0.2], r"times\[2\] = 0.1 s is not after times\[1\] = 0.1 s"),
        ([0.0, 0.2, 0.1], r"times\[2\] = 0.1 s is not after times\[1\] = 0.2 s"),
        ([0.0, math.nan, 0.1], "times"),
    ],
)
def test_stamps_must_increase(times, message):
    q = np.zeros((len(times), 2))
    with pytest.raises(pathstop.InvalidInputError, match=message):
        resample_in_time(times, q, 0.004)
