"""The paper's two KR 16-2 scenarios: geometry, timing, trigger placement and limit margins."""

import math

import numpy as np
import pytest

import pathstop
from pathstop.scenarios import blended_lin, sine_overlay, smoothstep_distance

# The margins documented in docs/experiments.md: the desired trajectories use at most this
# fraction of any default acceleration or jerk limit.
DOCUMENTED_MARGIN = 0.7


@pytest.fixture(scope="module")
def blend():
    return blended_lin()


@pytest.fixture(scope="module")
def sine():
    return sine_overlay()


def test_smoothstep_distance_matches_numerical_integration():
    duration = 0.4
    t = np.linspace(-0.1, 0.6, 7001)
    u = np.clip(t / duration, 0.0, 1.0)
    speed = u * u * (3.0 - 2.0 * u)
    numeric = np.concatenate([[0.0], np.cumsum(0.5 * (speed[1:] + speed[:-1]) * np.diff(t))])
    np.testing.assert_allclose(smoothstep_distance(t, duration), numeric, atol=1e-8)


@pytest.mark.parametrize("name", ["blend", "sine"])
def test_desired_trajectory_is_within_the_default_limits_with_margin(name, request):
    scenario = request.getfixturevalue(name)
    use = scenario.desired_limit_use()
    assert use.ok
    assert use.max_acc_ratio < DOCUMENTED_MARGIN
    assert use.max_jerk_ratio < DOCUMENTED_MARGIN


@pytest.mark.parametrize("name", ["blend", "sine"])
def test_joint_samples_reproduce_the_cartesian_samples(name, request):
    scenario = request.getfixturevalue(name)
    robot = scenario.robot
    poses = robot.fk(scenario.q)
    assert np.abs(poses[:, :3, 3] - scenario.tcp).max() <= 1e-9
    np.testing.assert_allclose(
        poses[:, :3, :3],
        np.broadcast_to(robot.tool_orientation, poses[:, :3, :3].shape),
        atol=1e-12,
    )
    np.testing.assert_allclose(scenario.tcp[:, 0], 1.0, atol=0.0)  # the plane x = 1.0 m
    assert np.all(scenario.q > robot.lower) and np.all(scenario.q < robot.upper)
    # starts and ends at rest: in the first and last step of a smoothstep ramp the TCP moves
    # about ramp * u^3 with u = T0 / ramp = 0.01, i.e. 4e-7 m
    for first, second in ((0, 1), (-1, -2)):
        assert np.linalg.norm(scenario.tcp[first] - scenario.tcp[second]) < 1e-6


def test_blend_keeps_the_sum_of_the_speeds_during_the_blend(blend):
    step = np.diff(blend.tcp, axis=0) / blend.cycle_time
    horizontal, vertical = step[:, 1], -step[:, 2]
    assert np.all(horizontal >= -1e-12) and np.all(vertical >= -1e-12)
    both = (horizontal > 1e-9) & (vertical > 1e-9)  # steps inside the blend
    np.testing.assert_allclose((horizontal + vertical)[both], 1.0, atol=1e-9)
    blend_steps = np.flatnonzero(both)
    # maximum blending with the defaults: no cruise phase, the blend lasts 0.6 s
    assert (blend_steps[-1] - blend_steps[0] + 1) * blend.cycle_time == pytest.approx(0.6)
    # the trigger lies inside the blend, a quarter of the way in
    assert blend_steps[0] < blend.trigger < blend_steps[-1]
    fraction = (blend.trigger - blend_steps[0]) / (blend_steps[-1] + 1 - blend_steps[0])
    assert fraction == pytest.approx(0.25, abs=1.0 / blend_steps.size)


def test_blend_geometry(blend):
    np.testing.assert_allclose(blend.tcp[0], [1.0, -0.25, 1.05])
    np.testing.assert_allclose(blend.tcp[-1], [1.0, 0.25, 0.55], atol=1e-12)
    assert blend.n_samples == 351


def test_sine_trigger_is_on_a_rising_slope(sine):
    z0 = sine.tcp[0, 2]
    k = sine.trigger
    assert abs(sine.tcp[k, 2] - z0) < 0.01 * 0.05  # within 5 % of the amplitude of zero
    slope = (sine.tcp[k + 1, 2] - sine.tcp[k - 1, 2]) / (sine.tcp[k + 1, 1] - sine.tcp[k - 1, 1])
    # the steepest slope of z = A sin(2 pi d / L) is 2 pi A / L
    assert slope == pytest.approx(2 * math.pi * 0.01 / 0.5, rel=0.01)


def test_sine_geometry(sine):
    distance = sine.tcp[:, 1] - sine.tcp[0, 1]
    np.testing.assert_allclose(
        sine.tcp[:, 2], 0.8 + 0.01 * np.sin(2 * math.pi * distance / 0.5), atol=1e-15
    )
    speed = np.diff(sine.tcp[:, 1]) / sine.cycle_time
    assert speed.max() == pytest.approx(1.0)
    assert distance[-1] == pytest.approx(1.0)


def test_arrays_are_read_only(blend):
    with pytest.raises(ValueError):
        blend.q[0, 0] = 1.0


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"speed": 0.0}, "speed"),
        ({"blend_time": 0.9}, "blend_time"),
        ({"ramp_time": 2.0}, "ramp_time"),
        ({"trigger_fraction": 1.0}, "trigger_fraction"),
        ({"start": (1.0, 0.0)}, "start"),
    ],
)
def test_blended_lin_rejects_bad_parameters(kwargs, field):
    with pytest.raises(pathstop.InvalidInputError, match=field):
        blended_lin(**kwargs)


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [({"amplitude": -0.01}, "amplitude"), ({"trigger_distance": 1.5}, "trigger_distance")],
)
def test_sine_overlay_rejects_bad_parameters(kwargs, field):
    with pytest.raises(pathstop.InvalidInputError, match=field):
        sine_overlay(**kwargs)


def test_unreachable_scenario_names_the_row():
    with pytest.raises(pathstop.InvalidInputError, match="positions row"):
        sine_overlay(start=(2.0, -0.5, 0.8))
