"""Hypothesis properties of every method on random straight lines and gentle curves."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import pathstop
from lp_bound import lp_stop_steps
from trajectories import gentle_curve

METHODS = ("dpi", "ali-paper", "ali")


@st.composite
def straight_cases(draw):
    n_axes = draw(st.integers(1, 6))
    abar = np.array(draw(st.lists(st.floats(1e-5, 1e-3), min_size=n_axes, max_size=n_axes)))
    ratio = draw(st.floats(1.0, 20.0))  # abar / jbar in steps
    jbar = abar / ratio
    direction = np.array(draw(st.lists(st.floats(-1, 1), min_size=n_axes, max_size=n_axes)))
    if np.linalg.norm(direction) < 1e-3:
        direction[0] = 1.0
    direction /= np.abs(direction).max()
    # per-step speed: up to the distance covered in 40 steps of full braking
    speed = (
        draw(st.floats(1e-3, 1.0)) * 40 * float(np.min(abar / np.maximum(np.abs(direction), 1e-9)))
    )
    offset = np.array(draw(st.lists(st.floats(-3, 3), min_size=n_axes, max_size=n_axes)))
    trigger = draw(st.integers(3, 60))
    k = np.arange(trigger + 400, dtype=float)
    q = offset + np.outer(speed * k, direction)
    return q, trigger, pathstop.Limits.from_per_step(abar, jbar, cycle_time=0.004)


def binding_axis_bound(q, trigger, limits):
    """LP bound under limits slightly inside the true ones.

    The stopper aims 2e-7 inside every limit (the paper's epsilon) and HiGHS accepts constraint
    violations of about 1e-9 in the scaled problem, so the bound is computed 1e-6 inside:
    otherwise a stop whose speed is an exact multiple of abar looks one step slower than it.
    """
    history = q[trigger - 3 : trigger]
    inside = 1.0 - 1e-6
    return max(
        lp_stop_steps(history[:, i], limits.abar[i] * inside, limits.jbar[i] * inside)
        for i in range(q.shape[1])
    )


@given(straight_cases())
def test_straight_lines_stop_on_the_line_within_limits_nearly_time_optimally(case):
    q, trigger, limits = case
    results = {m: pathstop.simulate_stop(q, trigger, limits, method=m) for m in METHODS}
    bound = binding_axis_bound(q, trigger, limits)
    scale = max(1.0, float(np.abs(q).max()))
    for method, result in results.items():
        report = result.check()
        assert result.status is pathstop.StopStatus.STOPPED, method
        assert report.limits.ok, (method, report.limits.worst_ratio)
        assert not report.rebound
        assert report.max_path_deviation <= 1e-12 * scale, method
        assert result.stop_steps >= bound
    # the paper's methods: the per-axis time-optimal stop of the binding axis, within 2 %
    for method in ("dpi", "ali-paper"):
        assert results[method].stop_steps <= 1.02 * bound, (method, results[method].stop_steps)
    # the robust ALI does not assume that the unknown path ahead stays straight, so it may be
    # slower here; its stop time is a benchmark figure (see test_ali.py for a fixed sample)
    # DPI and the paper's ALI give the same stop on a straight line
    ref = results["dpi"]
    assert results["ali-paper"].stop_index == ref.stop_index
    np.testing.assert_allclose(results["ali-paper"].q, ref.q, rtol=0, atol=1e-12 * scale)


@st.composite
def curve_cases(draw):
    n_axes = draw(st.integers(2, 6))
    seed = draw(st.integers(0, 10**6))
    speed = draw(st.floats(1e-4, 4e-3))
    curvature = draw(st.floats(1e-4, 1e-2))
    q = gentle_curve(n_axes, speed, curvature, n_samples=300, seed=seed)
    _, a, j = pathstop.backward_differences(q)
    # limits above what the desired trajectory uses (after its start)
    use_a = np.abs(a[3:]).max(axis=0) + 1e-9
    use_j = np.abs(j[3:]).max(axis=0) + 1e-12
    factor = draw(st.floats(1.1, 5.0))
    abar = np.maximum(use_a * factor, 2e-6)
    jbar = np.maximum(use_j * factor, abar / draw(st.floats(2.0, 20.0)))
    # the numeric floor of DESIGN.md (also the fuzz harness's): a per-step jerk limit below
    # 1e-7 |q| is within a few ulps of the rounding of a third difference of positions, where
    # the stopper's margin of 1e-7 of a limit no longer separates rounding from motion
    jbar = np.maximum(jbar, 1e-7 * max(1.0, float(np.abs(q).max())))
    trigger = draw(st.integers(3, 200))
    return q, trigger, pathstop.Limits.from_per_step(abar, jbar, cycle_time=0.004)


@pytest.mark.parametrize("method", METHODS)
@given(case=curve_cases())
def test_curves_online_equals_offline_causal_monotone_and_held(method, case):
    q, trigger, limits = case
    result = pathstop.simulate_stop(q, trigger, limits, method=method, extra_steps=2000)
    assert np.all(np.isfinite(result.q))
    assert result.status is not pathstop.StopStatus.NOT_STOPPED
    # standstill reached and held
    assert pathstop.standstill_index(result.q, start=trigger) == result.stop_index
    stopper = pathstop.Stopper(limits, method=method)
    for k in range(result.stop_index + 5):
        if k == trigger:
            stopper.trigger()
        out = stopper.update(q[min(k, q.shape[0] - 1)])
        if k <= result.stop_index:
            assert np.array_equal(out, result.q[k])
        else:
            assert np.array_equal(out, result.q[-1])
    if method != "dpi":
        assert np.all(np.diff(result.s) >= 0.0)
    # causality: changing samples after the stop's last used one changes nothing
    cut = min(result.stop_index, q.shape[0] - 1)
    changed = q.copy()
    changed[cut + 1 :] += 1.0
    again = pathstop.simulate_stop(changed, trigger, limits, method=method, extra_steps=2000)
    assert np.array_equal(again.q[: cut + 1], result.q[: cut + 1])


@pytest.mark.parametrize("method", ("dpi", "ali-paper"))
@pytest.mark.parametrize("n", [1, 2, 3, 5, 10])
def test_one_axis_jerk_limited_stop_takes_2n_minus_1_steps(method, n):
    # closed form: with an unreachable acceleration limit, jerk -jbar for n steps then +jbar for
    # n steps removes v = n^2 jbar; v reaches 0 after 2n - 1 steps and holds, so standstill
    # (q(k) = q(k-1) = q(k-2)) is 2n - 1 steps after the trigger
    jbar = 1e-3
    limits = pathstop.Limits.from_per_step([1.0], [jbar])
    speed = n * n * jbar * (1 - 1e-6)
    q = (np.arange(300) * speed).reshape(-1, 1)
    result = pathstop.simulate_stop(q, 50, limits, method=method)
    assert result.stop_steps == 2 * n - 1
    assert result.check().ok


@pytest.mark.parametrize("method", ("dpi", "ali-paper"))
@pytest.mark.parametrize("m", [1, 2, 5, 10])
def test_one_axis_acceleration_limited_stop_takes_v_over_abar_steps(method, m):
    # closed form: with jbar >= abar the deceleration can jump to abar, so v = m abar stops in m
    abar = 1e-3
    limits = pathstop.Limits.from_per_step([abar], [10 * abar * m])
    speed = m * abar * (1 - 1e-6)
    q = (np.arange(300) * speed).reshape(-1, 1)
    result = pathstop.simulate_stop(q, 50, limits, method=method)
    assert result.stop_steps == m
    assert result.check().ok


@pytest.mark.parametrize("n", [1, 2, 3, 5, 10])
def test_robust_ali_on_the_closed_form_stop_is_within_limits_and_not_faster(n):
    # ali reserves braking capacity for path it has not received yet, so it is slower here
    # than the closed form (measured: 7, 9, 14, 28 steps against 3, 5, 9, 19); it must still
    # stop within the limits and can never beat the closed form
    jbar = 1e-3
    limits = pathstop.Limits.from_per_step([1.0], [jbar])
    q = (np.arange(300) * n * n * jbar * (1 - 1e-6)).reshape(-1, 1)
    result = pathstop.simulate_stop(q, 50, limits, method="ali")
    assert result.status is pathstop.StopStatus.STOPPED
    assert result.check().ok
    assert result.stop_steps >= 2 * n - 1
