import pytest

from pathstop.methods.ali_paper import AliPaper, _point, _smallest_s
from pathstop.methods.base import StepLimits
from pathstop.path import DesiredPath
from pathstop.status import ConstraintKind


def _path(samples):
    path = DesiredPath(len(samples[0]))
    for sample in samples:
        path.append([float(x) for x in sample])
    return path


def _limits(acc, jerk):
    return StepLimits(list(acc), list(jerk), list(acc), list(jerk))


SAMPLES = [[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [2.0, 1.0], [2.0, 2.0]]  # a right-angle corner


def test_eq_19_first_piece_starts_at_the_command():
    samples = [list(s) for s in SAMPLES]
    q1 = [1.5, 0.0]  # s(k-1) = 1.5 on the first leg
    assert _point(1.75, 1.5, 2, q1, samples, 0, 4) == [1.75, 0.0]


def test_eq_18_later_pieces_join_samples():
    samples = [list(s) for s in SAMPLES]
    assert _point(2.25, 1.5, 2, [1.5, 0.0], samples, 0, 4) == [2.0, 0.25]
    assert _point(4.0, 1.5, 2, [1.5, 0.0], samples, 0, 4) == [2.0, 2.0]


def test_eq_15_and_16_find_the_smallest_s():
    samples = [list(s) for s in SAMPLES]
    q1 = [1.5, 0.0]
    # axis 0 reaches 1.8 on the first piece (15)
    assert _smallest_s(0, 1.8, 1.5, 1.5, 2, q1, samples, 0, 4) == pytest.approx(1.8)
    # axis 1 reaches 0.5 on segment 2 -> 3 (16)
    assert _smallest_s(1, 0.5, 1.5, 1.5, 2, q1, samples, 0, 4) == pytest.approx(2.5)
    # (22): not below the lower bound
    assert _smallest_s(1, 0.5, 2.7, 1.5, 2, q1, samples, 0, 4) == pytest.approx(4.0)
    # unreachable target: s = k, the paper's "at the latest"
    assert _smallest_s(0, 5.0, 1.5, 1.5, 2, q1, samples, 0, 4) == 4.0


def test_step_on_a_straight_segment_hits_the_binding_constraint():
    # one axis on a line q = m, moving at v = 1 per step; abar = 0.25 gives v_c(k) = 0.75
    path = _path([[0.0], [1.0], [2.0], [3.0]])
    out = AliPaper().step(path, [2.0], [1.0], [0.0], 2.0, _limits([0.25], [9.0]))
    assert out.q == [pytest.approx(2.75)]
    assert out.s == pytest.approx(2.75)  # (11)
    assert out.active.kind is ConstraintKind.ACCELERATION and out.feasible


def test_stopping_within_the_step_keeps_s():
    path = _path([[0.0], [0.1], [0.2], [0.3]])
    out = AliPaper().step(path, [0.2], [0.1], [0.0], 2.0, _limits([0.5], [0.5]))
    assert out.q == [0.2] and out.s == 2.0 and out.iterations == 1


def test_no_feasible_s_jumps_to_the_newest_sample_and_says_so():
    # moving at v = 1 but the jerk limit forbids any change: nothing on the path fits
    path = _path([[0.0], [1.0], [2.0], [2.0 + 1e-9]])
    out = AliPaper().step(path, [2.0], [1.0], [0.0], 2.0, _limits([1e-3], [1e-3]))
    assert not out.feasible
    assert out.s == 3.0 and out.q == [2.0 + 1e-9]
