"""Hypothesis properties of every method on random straight lines and gentle curves."""

import numpy as np
import pytest
from hypothesis import example, given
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


def axis_bounds(q, trigger, limits):
    """LP bound of each axis under limits slightly inside the true ones.

    The stopper aims 2e-7 inside every limit (the paper's epsilon) and HiGHS accepts constraint
    violations of about 1e-9 in the scaled problem, so the bound is computed 1e-6 inside:
    otherwise a stop whose speed is an exact multiple of abar looks one step slower than it.
    """
    history = q[trigger - 3 : trigger]
    inside = 1.0 - 1e-6
    return [
        lp_stop_steps(history[:, i], limits.abar[i] * inside, limits.jbar[i] * inside)
        for i in range(q.shape[1])
    ]


def rounding_drift(q, trigger, limits, stop_steps):
    """How far apart rounding alone may put two stops that are equal in exact arithmetic.

    A method sees a binding axis ``b`` only to one rounding, ``eps |q_b|``: in cycles of the
    line that is ``eps |q_b| / h_b`` for a step of ``h_b`` per cycle, and the braking recurrence
    sums a jerk three times, so over ``n`` steps the error grows to about ``n^3 / 6`` of it; an
    axis with the step ``h_i`` is then off by that times ``h_i``. Where the binding axis moves
    little per cycle against its coordinate this exceeds 1e-12 |q|: on the line pinned below
    (``@example``), one-ulp noise on the samples moves either method by 2e-10 and the two
    differ by 3.6e-11, while this gives 6.9e-10.
    """
    bounds = np.array(axis_bounds(q, trigger, limits))
    steps = np.abs(q[trigger] - q[trigger - 1])
    # the axes that may bind at some step: those within a step of the longest own stop
    binding = (bounds >= bounds.max() - 1) & (steps > 0.0)
    if not binding.any():
        return 0.0
    per_cycle = np.finfo(float).eps * np.abs(q[:, binding]).max(axis=0) / steps[binding]
    return stop_steps**3 / 6 * float(per_cycle.max()) * float(steps.max())


def binding_axis_bound(q, trigger, limits):
    return max(axis_bounds(q, trigger, limits))


def pinned_line():
    """The line of a falsifying example, bit for bit (found by a fresh-clone run, 2026-12-14).

    Its binding axis (5) moves 4e-4 per cycle at the coordinate 1.0, so DPI and the paper's ALI
    differ by 3.6e-11 from rounding alone, more than 1e-12 |q| (see ``rounding_drift``).
    """
    h = float.fromhex
    direction = np.array([0.0, h("0x1.7a857d8e5a82fp-1"), 0.0, 1.0, 0.0, h("0x1.78f3b6dd0a953p-7")])
    speed = h("0x1.1cd931be15dfap-5")
    k = np.arange(403, dtype=float)
    q = np.array([0.0, 0.0, 0.0, 0.0, 0.0, 1.0]) + np.outer(speed * k, direction)
    acc = [
        "0x1.415512d53225fp+5", "0x1.912316399e545p+5", "0x1.4000000000001p-1",
        "0x1.b2a4e986ac207p+5", "0x1.c41fea35460cap+3", "0x1.4000000000001p-1",
    ]  # fmt: skip
    jerk = [
        "0x1.27579ab8a871ep+9", "0x1.70b130a9a9fe6p+9", "0x1.261e1e1e1e1e2p+3",
        "0x1.8f7d388531072p+9", "0x1.9f8e4652d8daap+7", "0x1.261e1e1e1e1e2p+3",
    ]  # fmt: skip
    limits = pathstop.Limits(
        max_acceleration=np.array([h(x) for x in acc]),
        max_jerk=np.array([h(x) for x in jerk]),
        cycle_time=0.004,
    )
    return q, 3, limits


@given(straight_cases())
@example(pinned_line())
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
    # DPI and the paper's ALI give the same stop on a straight line, up to rounding
    ref = results["dpi"]
    assert results["ali-paper"].stop_index == ref.stop_index
    drift = rounding_drift(q, trigger, limits, ref.stop_steps)
    np.testing.assert_allclose(
        results["ali-paper"].q, ref.q, rtol=0, atol=max(1e-12 * scale, drift)
    )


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
    # the numeric floor of the limit check (also the fuzz harness's): a per-step jerk limit below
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
        if k == q.shape[0]:
            stopper.end_path()  # as simulate_stop does after the last row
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
    # a one-axis path is a line: the joint-space ramp and, once the rest of the stop is received,
    # the exact line stop take the closed form's steps (7, 9, 14, 28 against 3, 5, 9, 19 before
    # without the joint-space ramp); it must stop within the limits and never beat it
    jbar = 1e-3
    limits = pathstop.Limits.from_per_step([1.0], [jbar])
    q = (np.arange(300) * n * n * jbar * (1 - 1e-6)).reshape(-1, 1)
    result = pathstop.simulate_stop(q, 50, limits, method="ali")
    assert result.status is pathstop.StopStatus.STOPPED
    assert result.check().ok
    assert result.stop_steps == 2 * n - 1
