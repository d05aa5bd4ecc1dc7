"""The kernel over C arrays (typed memoryviews of float64 arrays): a core in C's data layout."""

import cython


@cython.cfunc
@cython.boundscheck(False)
@cython.wraparound(False)
def _check(seg: cython.double[:, ::1], t: cython.double, q1: cython.double[::1],
           v1: cython.double[::1], a1: cython.double[::1], acc: cython.double[::1],
           jerk: cython.double[::1]) -> cython.bint:  # fmt: skip
    i: cython.Py_ssize_t
    qi: cython.double
    ac: cython.double
    for i in range(seg.shape[1]):
        qi = seg[0, i] + t * (seg[1, i] + t * (seg[2, i] + t * (seg[3, i] + t * (
            seg[4, i] + t * seg[5, i]))))  # fmt: skip
        ac = (qi - q1[i]) - v1[i]
        if abs(ac) > acc[i] or abs(ac - a1[i]) > jerk[i]:
            return True
    return False


def bisect(seg: cython.double[:, ::1], good: cython.double, bad: cython.double,
           q1: cython.double[::1], v1: cython.double[::1], a1: cython.double[::1],
           acc: cython.double[::1], jerk: cython.double[::1]) -> cython.double:  # fmt: skip
    """The feasible ``t`` nearest to ``bad`` between ``good`` and ``bad``: 30 halvings."""
    mid: cython.double
    for _ in range(30):
        mid = 0.5 * (good + bad)
        if _check(seg, mid, q1, v1, a1, acc, jerk):
            bad = mid
        else:
            good = mid
    return good
