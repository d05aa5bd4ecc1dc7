"""Stops whose axes need hundreds of steps to change their acceleration (1 ms, soft jerk).

At ``abar / jbar`` of 100-400 steps the exact line stop and the joint-space ramp follow eq. (9)
for hundreds of steps, and each step rounds the commanded positions. If (10) keeps an axis
that a rounding left braking slightly harder than its profile there, the excess adds up to
``(kappa + 1)`` times a step's rounding, the last steps cannot land within the jerk limit, and
the stop ends off the path with a rebound. (10) with the whole jerk of the step eases the axis
back onto its profile at once.
"""

import numpy as np
import pytest

import pathstop
from pathstop.final_stop import reduced_acceleration_limit, reduced_acceleration_limits
from pathstop.methods.ali.final_approach import eased_limit, eased_limits


def _smooth(u):
    u = np.clip(u, 0.0, 1.0)
    return u**3 * (10 - 15 * u + 6 * u**2)


def soft_jerk_line(ratio, n_axes):
    """A line from rest to rest at 1 ms, using 80 % of limits with ``abar / jbar = ratio``."""
    direction = np.array([0.8, -0.5, 0.3][:n_axes])
    offset = np.array([4.1, -2.3, 5.9][:n_axes])
    speed, ramp = 2e-3, 4 * ratio  # [rad/step], [steps]
    samples = 2 * ramp + 3 * ratio
    k = np.arange(samples, dtype=float)
    velocity = speed * (_smooth(k / ramp) - _smooth((k - samples + ramp) / ramp))
    q = offset + np.outer(np.cumsum(velocity), direction)
    q = np.vstack([q, np.repeat(q[-1:], 3, axis=0)])
    jbar = speed * 5.7735 / ramp**2 * np.abs(direction) / 0.8  # the profile's peak jerk / 0.8
    abar = np.maximum(jbar * ratio, speed * 1.875 / ramp * np.abs(direction) / 0.8)
    limits = pathstop.Limits.from_per_step(abar, jbar, 0.001)
    assert pathstop.check_limits(q, limits).ok
    return q, limits, ramp


@pytest.mark.parametrize(("ratio", "n_axes"), [(100, 1), (400, 1), (400, 3)])
def test_soft_jerk_line_stops_land_on_the_line_without_rebound(ratio, n_axes):
    q, limits, ramp = soft_jerk_line(ratio, n_axes)
    for trigger in (ramp + 10, ramp + ratio, ramp + 2 * ratio):
        result = pathstop.simulate_stop(q, trigger, limits)
        check = result.check()
        assert result.status is pathstop.StopStatus.STOPPED, (ratio, n_axes, trigger)
        assert not any(i.status is pathstop.StepStatus.OFF_PATH for i in result.steps)
        assert check.limits.ok and not check.rebound
        assert check.max_path_deviation <= 1e-12
        assert result.stop_steps >= pathstop.lower_bound_steps(q, trigger, limits)


def test_eq_10_eases_back_with_the_whole_jerk():
    abar, jbar, share = 1e-2, 1e-4, 0.99
    v = 300.0 * jbar
    profile = reduced_acceleration_limit(v, 0.0, abar, share * jbar)  # (9)
    # eased off last step by almost a jerk, more than the planning jerk: still a little ahead
    ahead = profile + 0.995 * jbar
    # the paper's (10) with the planning jerk keeps part of the excess ...
    assert reduced_acceleration_limit(v, ahead, abar, share * jbar) > profile
    # ... with the whole jerk of the step the axis is back on its profile
    assert eased_limit(v, ahead, abar, share * jbar, jbar) == profile
    # beyond one jerk it eases as fast as the jerk allows, never faster
    far = profile + 3.0 * jbar
    assert eased_limit(v, far, abar, share * jbar, jbar) == far - jbar
    # where (9) leaves the limit unmodified, so does the eased one
    assert eased_limit(1e-9, 0.0, abar, share * jbar, jbar) == abar
    # the common kappa of (8) for every axis, as reduced_acceleration_limits
    vs, accs = [v, 0.5 * v], [ahead, 0.0]
    planned = reduced_acceleration_limits(vs, [0.0, 0.0], [abar] * 2, [share * jbar] * 2)
    assert reduced_acceleration_limits(vs, accs, [abar] * 2, [share * jbar] * 2) != planned
    assert eased_limits(vs, accs, [abar] * 2, [share * jbar] * 2, [jbar] * 2) == planned


def test_margins_follow_the_rounding_of_the_positions():
    from pathstop.stopper import DEFAULT_MARGIN, ROUNDING_ULPS, rounding_margins

    # far above the rounding: the relative margin asked for
    assert rounding_margins([0.5, -6.0], [1e-3, 1e-3], DEFAULT_MARGIN) == [DEFAULT_MARGIN] * 2
    # a jerk of 1e-10 rad/step^3 near 6 rad: 16 ulp of 12 rad, about 2.8e-4 of it
    (m,) = rounding_margins([6.0], [1e-10], DEFAULT_MARGIN)
    assert m == ROUNDING_ULPS * 2.0**-49 / 1e-10
    assert 2e-4 < m < 3e-4


def test_a_jerk_limit_near_the_rounding_of_the_positions_is_kept():
    # one axis near 6 rad at 1 ms with a per-step jerk of about 1.4e-10 rad: a position's
    # rounding (8.9e-16 rad) is 6e-6 of it, beyond the check's tolerance of 1e-6; with the
    # paper's epsilon of 1e-7 only, a third of these stops exceeded a limit
    k = np.arange(1200, dtype=float)
    speed, ramp = 3e-6, 400
    velocity = speed * (_smooth(k / ramp) - _smooth((k - k.size + ramp) / ramp))
    q = 6.1 + np.cumsum(velocity)[:, None]
    q = np.vstack([q, np.repeat(q[-1:], 3, axis=0)])
    jbar = speed * 5.7735 / ramp**2 / 0.8
    limits = pathstop.Limits.from_per_step([200 * jbar], [jbar], 0.001)
    assert 1e-10 < jbar < 2e-10 and pathstop.check_limits(q, limits).ok
    for trigger in range(ramp + 5, 800, 37):
        check = pathstop.simulate_stop(q, trigger, limits).check()
        assert check.limits.ok and not check.rebound, trigger


def test_limits_float64_cannot_resolve_at_the_first_sample_are_rejected():
    limits = pathstop.Limits.from_per_step([1e-9], [1e-13], 0.001)
    stopper = pathstop.Stopper(limits)
    with pytest.raises(pathstop.InvalidInputError, match="max_jerk of axis 0 .* float64"):
        stopper.update(np.array([6.0]))
    # a jerk of 1e-11 rad/step^3 there takes 16 ulp of 12 rad, 2.8e-3 of it: accepted
    pathstop.Stopper(pathstop.Limits.from_per_step([1e-9], [1e-11], 0.001)).update([6.0])
    with pytest.raises(pathstop.InvalidInputError, match="float64"):
        pathstop.Stopper(limits).follow(np.full((5, 1), 6.0))


def test_a_reused_stopper_sets_the_margins_of_each_stop_anew():
    # near 6 rad the jerk limit needs a raised margin, near 0.2 rad it does not: a stopper
    # reused for both stops gives the bits of a new one for each
    jbar = 2e-9
    limits = pathstop.Limits.from_per_step([200 * jbar], [jbar], 0.001)
    k = np.arange(900, dtype=float)
    ramp = 300
    velocity = 2e-5 * (_smooth(k / ramp) - _smooth((k - k.size + ramp) / ramp))
    far, near = 6.1 + np.cumsum(velocity)[:, None], 0.2 + np.cumsum(velocity)[:, None]
    assert pathstop.check_limits(far, limits).ok

    def run(stopper, q, trigger=400):
        out = []
        for i in range(trigger + 400):
            if i == trigger:
                stopper.trigger()
            out.append(stopper.update(q[min(i, q.shape[0] - 1)]))
        return np.array(out)

    reused = pathstop.Stopper(limits)
    first = run(reused, far)
    reused.reset()
    second = run(reused, near)
    assert np.array_equal(first, run(pathstop.Stopper(limits), far))
    assert np.array_equal(second, run(pathstop.Stopper(limits), near))
    # near 6 rad the stop keeps 16 ulp of 12 rad (1.4e-5 of the jerk) free, near 0.2 rad 16 ulp
    # of 2 rad (3.6e-6): the second stop brakes closer to the jerk limit
    far_jerk = pathstop.check_limits(first, limits, start=400).max_jerk_ratio
    near_jerk = pathstop.check_limits(second, limits, start=400).max_jerk_ratio
    assert far_jerk < 1.0 - 1e-5 < near_jerk < 1.0
