import numpy as np
import pytest

import pathstop
from pathstop.resample import override_path_parameter, spline_slopes
from toy_robots import blended_ptp, limits_3axis, quintic
from trajectories import blended_corner_si as blended_corner


@pytest.fixture(scope="module")
def corner():
    return blended_corner()


@pytest.mark.parametrize("interpolation", ["cubic", "linear"])
def test_override_one_returns_the_program_bit_for_bit(corner, interpolation):
    replayed = pathstop.resample_program(corner, 1.0, interpolation)
    assert replayed.tobytes() == corner.tobytes()
    assert replayed is not corner


@pytest.mark.parametrize("interpolation", ["cubic", "linear"])
def test_half_speed_gives_2n_minus_1_samples_through_every_sample(corner, interpolation):
    replayed = pathstop.resample_program(corner, 0.5, interpolation)
    assert replayed.shape == (2 * corner.shape[0] - 1, 2)
    assert replayed[::2].tobytes() == corner.tobytes()


def test_linear_resampling_stays_on_the_polyline(corner):
    replayed = pathstop.resample_program(corner, 0.37, "linear")
    assert pathstop.path_deviation(replayed, corner).max() < 1e-15
    # and moves along it at the override: each step covers 0.37 of a segment's length
    step = np.linalg.norm(np.diff(replayed, axis=0), axis=1)
    full = np.linalg.norm(np.diff(corner, axis=0), axis=1)
    assert np.median(step) == pytest.approx(0.37 * np.median(full), rel=1e-3)


def test_path_parameter_ends_exactly_at_the_last_sample():
    s = override_path_parameter(101, 0.33)
    assert s[-1] == 100.0
    assert s.size == 305  # ceil(100 / 0.33) = 304 steps
    assert np.allclose(np.diff(s)[:-1], 0.33)
    assert 0 < s[-1] - s[-2] <= 0.33
    assert np.array_equal(override_path_parameter(101, 1.0), np.arange(101.0))
    assert override_path_parameter(101, 0.25).size == 401  # an exact multiple: no short step


def test_spline_slopes_make_the_second_derivative_continuous():
    rng = np.random.default_rng(7)
    q = np.cumsum(rng.normal(size=(40, 3)), axis=0)
    m = spline_slopes(q)
    assert np.all(m[0] == 0.0) and np.all(m[-1] == 0.0)
    d = np.diff(q, axis=0)
    # second derivative of the Hermite cubic on [j, j+1] at its left and right end
    left = 6 * d - 4 * m[:-1] - 2 * m[1:]
    right = -6 * d + 2 * m[:-1] + 4 * m[1:]
    assert np.allclose(right[:-1], left[1:], atol=1e-10)


def _quintic_move(t):
    """1 rad in 1 s, at rest at both ends, and its 2nd and 4th derivative bounds."""
    return quintic(t)


def test_cubic_resampling_error_is_within_the_spline_bound():
    # A smooth move at rest at both ends, sampled at 250 Hz and replayed at 40 %: the clamped
    # spline's end slopes (0) are exact, so its error is at most (5/384) h^4 max|f''''|
    # (Hall and Meyer 1976), the polyline's at most h^2/8 max|f''|. For the quintic
    # f = 10 t^3 - 15 t^4 + 6 t^5: max|f''| = 10/sqrt(3) = 5.774, max|f''''| = 360.
    h = 0.004
    t = np.arange(0.0, 1.0 + h / 2, h)
    q = _quintic_move(t)[:, None]
    s = override_path_parameter(t.size, 0.4)
    exact = _quintic_move(s * h)[:, None]
    cubic_error = np.abs(pathstop.resample_program(q, 0.4, "cubic") - exact).max()
    linear_error = np.abs(pathstop.resample_program(q, 0.4, "linear") - exact).max()
    assert cubic_error <= 5 / 384 * h**4 * 360
    assert linear_error <= h**2 / 8 * 10 / np.sqrt(3)
    assert cubic_error < linear_error / 1000


def test_cubic_override_scales_acceleration_by_its_square():
    ptp, limits = blended_ptp(), limits_3axis()
    program = pathstop.check_limits(ptp, limits)
    for override in (0.33, 0.66):
        replayed = pathstop.check_limits(pathstop.resample_program(ptp, override, "cubic"), limits)
        assert replayed.ok
        assert replayed.max_acc_ratio == pytest.approx(
            override**2 * program.max_acc_ratio, rel=0.02
        )
        # jerk scales as override^3 too, up to a few percent: the spline's third derivative is
        # constant between samples, so a third difference that straddles a sample mixes two
        assert replayed.max_jerk_ratio == pytest.approx(
            override**3 * program.max_jerk_ratio, rel=0.05
        )


def test_linear_override_turns_corners_in_single_steps():
    # documented: the polyline puts each sample's whole turn into the step that crosses it,
    # so the replayed jerk is of the order of the per-step acceleration, far above jbar
    ptp, limits = blended_ptp(), limits_3axis()
    assert pathstop.check_limits(ptp, limits).ok
    replayed = pathstop.check_limits(pathstop.resample_program(ptp, 0.5, "linear"), limits)
    assert not replayed.ok
    assert replayed.max_jerk_ratio > 2.0


@pytest.mark.parametrize("override", [0.0, -0.5, 1.01, float("nan"), "half", True])
def test_bad_override_is_named(corner, override):
    with pytest.raises(pathstop.InvalidInputError, match="speed_override"):
        pathstop.resample_program(corner, override)


def test_bad_program_is_named():
    with pytest.raises(pathstop.InvalidInputError, match="sample 1, axis 0"):
        pathstop.resample_program([[0.0], [np.nan]], 0.5)
    with pytest.raises(pathstop.InvalidInputError, match="unknown interpolation"):
        pathstop.resample_program([[0.0], [1.0]], 0.5, "quadratic")


def test_single_sample_program_resamples_to_itself():
    assert pathstop.resample_program([[1.0, 2.0]], 0.3).tolist() == [[1.0, 2.0]]
