"""The kernel over flat float64 buffers (``array.array("d")``), typed as C arrays when compiled.

Uncompiled, ``array.array`` indexes as fast as a list; compiled, the same file reads the
buffers as C arrays. The segment's six coefficient rows lie one after the other.
"""

import cython


@cython.cfunc
@cython.boundscheck(False)
@cython.wraparound(False)
def _check(seg: cython.double[::1], n: cython.Py_ssize_t, t: cython.double,
           q1: cython.double[::1], v1: cython.double[::1], a1: cython.double[::1],
           acc: cython.double[::1], jerk: cython.double[::1]) -> cython.bint:  # fmt: skip
    i: cython.Py_ssize_t
    qi: cython.double
    ac: cython.double
    for i in range(n):
        qi = seg[i] + t * (seg[n + i] + t * (seg[2 * n + i] + t * (seg[3 * n + i] + t * (
            seg[4 * n + i] + t * seg[5 * n + i]))))  # fmt: skip
        ac = (qi - q1[i]) - v1[i]
        if abs(ac) > acc[i] or abs(ac - a1[i]) > jerk[i]:
            return True
    return False


def bisect(seg: cython.double[::1], good: cython.double, bad: cython.double,
           q1: cython.double[::1], v1: cython.double[::1], a1: cython.double[::1],
           acc: cython.double[::1], jerk: cython.double[::1]) -> cython.double:  # fmt: skip
    """The feasible ``t`` nearest to ``bad`` between ``good`` and ``bad``: 30 halvings."""
    n: cython.Py_ssize_t = len(q1)
    mid: cython.double
    for _ in range(30):
        mid = 0.5 * (good + bad)
        if _check(seg, n, mid, q1, v1, a1, acc, jerk):
            bad = mid
        else:
            good = mid
    return good
