"""How much a step on the curve through the samples can take of the samples' differences."""

import numpy as np
import pytest
from benchmarks.curve_between_samples import _on_quintic, _quintic, switch_gain, worst_gain


@pytest.mark.parametrize("sigma", [1.0, 0.9, 0.5, 0.2])
def test_a_step_on_the_b_spline_never_takes_more_than_the_samples(sigma):
    # its step differences are averages of its derivatives, which lie within the samples'
    for order in (2, 3):
        assert worst_gain(order, sigma, "bspline", phases=16) == pytest.approx(1.0, abs=1e-9)


def test_a_step_on_the_quintic_can_take_more_than_the_samples():
    # where the samples' jerk switches every sample, a step between them exceeds it
    assert worst_gain(3, 1.0, "quintic", phases=16) > 2.7
    assert worst_gain(2, 1.0, "quintic", phases=16) > 2.7
    assert worst_gain(3, 0.5, "quintic", phases=16) > worst_gain(3, 0.9, "quintic", phases=16)


def test_on_a_cubic_the_quintic_is_the_cubic_and_a_step_takes_its_jerk():
    k = np.arange(40.0)
    q = (2e-4 * k**3 - 3e-3 * k**2 + 0.1 * k)[:, None]  # third difference 1.2e-3
    coefficients = _quintic(q)
    for sigma in (1.0, 0.7):
        s = 20.3 + np.arange(6) * sigma
        jerk = np.diff(_on_quintic(coefficients, s)[:, 0], 3)
        assert jerk == pytest.approx(np.full(3, 1.2e-3 * sigma**3), rel=1e-6)


def test_one_switch_of_the_jerk_is_overshot_between_the_samples_of_the_quintic_only():
    # the start or end of a jerk phase: the samples' third difference goes from 0 to 1
    assert switch_gain(1.0, "quintic", phases=16) > 1.4
    assert switch_gain(0.9, "quintic", phases=16) > switch_gain(1.0, "quintic", phases=16)
    assert switch_gain(0.9, "bspline", phases=16) == pytest.approx(1.0, abs=1e-9)


def test_the_excess_at_a_switch_depends_on_how_far_behind_the_samples_a_step_runs():
    # a small fraction of a sample behind, a step takes little more than the samples' jerk
    near = switch_gain(0.97, "quintic", behind=0.07)
    assert 1.0 < near < 1.02
    assert switch_gain(0.97, "quintic", behind=0.3) > 1.25
    assert switch_gain(0.97, "quintic") >= switch_gain(0.97, "quintic", behind=0.3)
