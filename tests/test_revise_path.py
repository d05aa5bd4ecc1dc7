"""Sensor corrections while braking: Stopper.revise_path replaces samples ahead of the robot."""

import numpy as np
import pytest

import pathstop
from pathstop import InvalidInputError, StopperState
from trajectories import blended_corner, corner_limits

PATH_METHODS = ("ali-paper", "ali")


def brake_with_correction(method, correction, start_after=3, trigger=200, n_extra=300):
    """Brake on the corner; ``start_after`` steps into the stop, shift every sample ahead."""
    q = blended_corner(speed=0.004, blend_steps=125, n_samples=600)
    limits = corner_limits()
    stopper = pathstop.Stopper(limits, method=method)
    stopper.follow(q[:trigger])
    stopper.trigger()
    corrected = q.copy()
    rows, infos = [], []
    for k in range(trigger, q.shape[0]):
        if k == trigger + start_after:
            start = int(np.floor(stopper.s)) + 1
            corrected[start:] = correction(q[start:], np.arange(start, q.shape[0]))
            stopper.revise_path(start, corrected[start:k])
        rows.append(stopper.update(corrected[k]))
        infos.append(stopper.last_step)
        if stopper.state is StopperState.STOPPED:
            break
    q_c = np.concatenate([q[:trigger], np.array(rows)])
    return q_c, corrected, infos, limits, trigger


@pytest.mark.parametrize("method", PATH_METHODS)
@pytest.mark.parametrize(
    "correction",
    [
        pytest.param(lambda q, k: q + np.array([1e-5, -1e-5]), id="offset"),
        pytest.param(lambda q, k: q + np.outer((k - k[0]) * 2e-7, [1.0, 1.0]), id="ramp"),
        pytest.param(
            lambda q, k: q + np.random.default_rng(0).normal(0, 1e-8, q.shape), id="noise"
        ),
    ],
)
def test_small_corrections_are_followed(method, correction):
    q_c, corrected, infos, limits, trigger = brake_with_correction(method, correction)
    assert infos[-1].status is pathstop.StepStatus.STOPPED
    if method == "ali":
        report = pathstop.check_limits(q_c, limits, start=trigger)
        assert report.ok, report.worst_ratio
    # after the join the command runs on the corrected path
    deviation = pathstop.path_deviation(q_c[-5:], corrected)
    assert deviation.max() < 2e-5


@pytest.mark.parametrize("jump", [1e-3, 1e-2])
@pytest.mark.parametrize("start_after", [1, 10])
def test_a_jump_too_large_to_follow_keeps_the_limits_and_is_reported(jump, start_after):
    # 1 mm and 10 mm in one sample at 1 m/s: far too much to reach before the next sample
    def shift(q, k):
        return q + np.array([jump, -0.5 * jump])

    q_c, corrected, infos, limits, trigger = brake_with_correction("ali", shift, start_after)
    assert pathstop.check_limits(q_c, limits, start=trigger).ok
    assert infos[-1].status is pathstop.StepStatus.STOPPED
    statuses = {info.status for info in infos}
    assert pathstop.StepStatus.OFF_PATH in statuses
    assert pathstop.StepStatus.INFEASIBLE not in statuses


def test_revisions_behind_the_path_parameter_or_ahead_of_the_samples_are_rejected():
    q = blended_corner()
    stopper = pathstop.Stopper(corner_limits())
    stopper.follow(q[:150])
    with pytest.raises(InvalidInputError, match="while following"):
        stopper.revise_path(150, q[150:151])
    stopper.trigger()
    for row in q[150:160]:
        stopper.update(row)
    behind = int(np.floor(stopper.s))
    with pytest.raises(InvalidInputError, match=f"start_index {behind} is behind"):
        stopper.revise_path(behind, q[behind : behind + 1])
    with pytest.raises(InvalidInputError, match="beyond the newest sample 159"):
        stopper.revise_path(behind + 1, q[behind + 1 : 161])
    with pytest.raises(InvalidInputError, match="samples must be finite"):
        stopper.revise_path(behind + 1, [[np.nan, 0.0]])
    dpi = pathstop.Stopper(corner_limits(), method="dpi")
    dpi.follow(q[:150])
    dpi.trigger()
    dpi.update(q[150])
    with pytest.raises(InvalidInputError, match="with DPI"):
        dpi.revise_path(151, q[151:152])
