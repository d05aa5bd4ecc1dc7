import numpy as np

import pathstop


def test_straight_line_stop_is_within_limits_and_on_path():
    limits = pathstop.Limits([5.0, 5.0], [50.0, 50.0], cycle_time=0.004)
    t = np.arange(400) * 0.004
    q = np.stack([0.6 * t, 0.8 * t], axis=1)
    for method in ("dpi", "ali-paper", "ali"):
        result = pathstop.simulate_stop(q, 100, limits, method=method)
        report = result.check()
        assert result.status is pathstop.StopStatus.STOPPED
        assert report.limits.ok
        assert report.max_path_deviation < 1e-12
        assert not report.rebound
