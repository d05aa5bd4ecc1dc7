"""What a stopper at rest keeps of a stream that goes on: bounded, or what a resume needs."""

from __future__ import annotations

import numpy as np

import pathstop
from pathstop.path import KEEP_BEHIND

# forget_before drops samples in batches of at least this many (pathstop.path._TRIM_SLACK)
_BATCH = 256


def _stopped(method):
    limits = pathstop.Limits([2.0, 3.0], [20.0, 60.0], cycle_time=0.001)
    t = np.arange(4000) * 0.001
    q = np.column_stack([0.3 * np.sin(2.0 * t), 0.2 * np.cos(3.0 * t)])
    stopper = pathstop.Stopper(limits, method=method)
    for k in range(300):
        if k == 200:
            stopper.trigger()
        stopper.update(q[k])
    k = 300
    while stopper.state is not pathstop.StopperState.STOPPED:
        stopper.update(q[k])
        k += 1
    return stopper, q, k


def test_ali_at_rest_keeps_the_samples_a_resume_runs_over():
    stopper, q, k = _stopped("ali")
    for j in range(k, 3000):
        stopper.update(q[j])
    kept = len(stopper.path.samples)
    ahead = stopper.path.newest - int(stopper.s)
    assert ahead <= kept <= ahead + KEEP_BEHIND + 1 + _BATCH
    stopper.resume()
    for j in range(3000, 4000):
        stopper.update(q[j])
        if stopper.speed == 1.0:
            break
    assert stopper.state is pathstop.StopperState.OVERRIDE
    assert stopper.speed == 1.0


def test_a_method_without_resume_keeps_a_bounded_window_at_rest():
    stopper, q, k = _stopped("dpi")
    rest = stopper.update(q[k]).copy()
    # an hour at 1 kHz would be 3.6 million samples; 20,000 of a desired still moving show it
    for j in range(20_000):
        command = stopper.update(q[2999] + 1e-4 * np.sin(1e-3 * j))
        assert np.array_equal(command, rest)
        assert stopper.last_step.status is pathstop.StepStatus.STOPPED
    assert stopper.path.newest == k + 20_000
    assert len(stopper.path.samples) <= KEEP_BEHIND + 1 + _BATCH
    stopper.end_path()  # still possible: it reads the newest samples only
    assert np.array_equal(stopper.update(q[2999]), rest)
