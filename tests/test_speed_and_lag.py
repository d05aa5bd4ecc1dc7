"""Stopper.speed and Stopper.lag: the command's speed along the path and how far it is behind."""

from __future__ import annotations

import math

import numpy as np

import pathstop


def _program() -> tuple[np.ndarray, pathstop.Limits]:
    limits = pathstop.Limits([2.0, 3.0], [20.0, 60.0], cycle_time=0.004)
    t = np.arange(400) * 0.004
    return np.column_stack([0.3 * np.sin(2.0 * t), 0.2 * np.cos(3.0 * t)]), limits


def test_before_the_first_sample_and_while_following():
    q, limits = _program()
    stopper = pathstop.Stopper(limits)
    assert (stopper.speed, stopper.lag) == (0.0, 0.0)
    for row in q[:50]:
        stopper.update(row)
        assert (stopper.speed, stopper.lag) == (1.0, 0.0)
    stopper.follow(q[50:100])
    assert (stopper.speed, stopper.lag) == (1.0, 0.0)


def test_while_braking_they_are_the_path_parameters_of_the_commands():
    method = "ali"
    q, limits = _program()
    offline = pathstop.simulate_stop(q, 150, limits, method=method)
    stopper = pathstop.Stopper(limits, method=method)
    speeds, lags = [], []
    for k in range(400):
        if k == 150:
            stopper.trigger()
        stopper.update(q[k])
        speeds.append(stopper.speed)
        lags.append(stopper.lag)
    s = offline.s
    end = offline.stop_index
    assert offline.status is pathstop.StopStatus.STOPPED
    for k in range(150, end):
        assert speeds[k] == s[k] - s[k - 1], k
        assert lags[k] == k - s[k], k
    assert 0.0 < speeds[150] < 1.0 and speeds[end - 1] < 0.1
    assert all(x == 0.0 for x in speeds[end:])  # at rest
    assert lags[-1] == 399 - s[end]  # the stream went on while the robot stood
    stopper.reset()
    assert (stopper.speed, stopper.lag) == (0.0, 0.0)


def test_dpi_has_no_path_parameter_while_braking():
    q, limits = _program()
    stopper = pathstop.Stopper(limits, method="dpi")
    stopper.follow(q[:150])
    stopper.trigger()
    stopper.update(q[150])
    assert math.isnan(stopper.speed) and math.isnan(stopper.lag)
