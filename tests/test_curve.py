import numpy as np

from pathstop.curve import SegmentCache, segment
from pathstop.path import DesiredPath


def _path(values):
    path = DesiredPath(len(values[0]))
    for row in values:
        path.append([float(x) for x in row])
    return path


def _eval(seg, t, order=0):
    coeffs = np.array([[c[i] for c in seg] for i in range(len(seg[0]))])  # axis x power
    poly = [np.polynomial.Polynomial(c).deriv(order) for c in coeffs]
    return np.array([p(t) for p in poly])


def test_curve_passes_through_samples_and_is_c2():
    k = np.arange(12)
    values = np.stack([np.sin(0.3 * k), np.cos(0.2 * k) + 0.1 * k], axis=1)
    path = _path(values)
    for m in range(3, 10):
        a, b = segment(path, m), segment(path, m + 1)
        np.testing.assert_allclose(_eval(a, 0.0), values[m], atol=1e-15)
        np.testing.assert_allclose(_eval(a, 1.0), values[m + 1], atol=1e-14)
        for order in (1, 2):  # C1 and C2 at the shared sample
            np.testing.assert_allclose(_eval(a, 1.0, order), _eval(b, 0.0, order), atol=1e-13)


def test_curve_reproduces_a_quadratic_motion():
    # the backward tangent and curvature are exact for a quadratic, so the quintic through its
    # samples is the quadratic itself
    k = np.arange(10, dtype=float)
    values = (0.5 + 0.2 * k - 0.03 * k**2).reshape(-1, 1)
    path = _path(values)
    seg = segment(path, 5)
    for t in (0.25, 0.5, 0.75):
        s = 5 + t
        assert abs(_eval(seg, t)[0] - (0.5 + 0.2 * s - 0.03 * s**2)) < 1e-14


def test_curve_through_a_cubic_motion_keeps_its_jerk_between_the_samples():
    # constant jerk, as a jerk-limited desired has between its switches: the backward tangent
    # and curvature are exact for a cubic, so the curve's third derivative is the jerk itself
    k = np.arange(10, dtype=float)
    jerk = 2e-6
    values = (0.1 + 0.01 * k + 3e-4 * k**2 + jerk / 6.0 * k**3).reshape(-1, 1)
    seg = segment(_path(values), 6)
    for t in np.linspace(0.0, 1.0, 11):
        assert abs(_eval(seg, t, 3)[0] - jerk) < 1e-9 * jerk / 2e-6
        s = 6 + t
        assert abs(_eval(seg, t, 2)[0] - (6e-4 + jerk * s)) < 1e-12


def test_segment_depends_only_on_samples_up_to_its_end():
    k = np.arange(10, dtype=float)
    values = np.sin(0.4 * k).reshape(-1, 1)
    short, longer = _path(values[:7]), _path(values)
    longer.samples[9] = [5.0]
    assert segment(short, 5) == segment(longer, 5)


def test_cache_is_cleared_by_a_revision():
    path = _path(np.arange(8, dtype=float).reshape(-1, 1))
    cache = SegmentCache()
    before = cache.get(path, 4)
    path.replace(5, [[7.0]])
    assert cache.get(path, 4) != before
