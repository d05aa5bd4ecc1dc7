"""The kernel with Cython's pure-Python-mode types on the same lists of floats."""

import cython


@cython.boundscheck(False)
@cython.wraparound(False)
def check(seg: tuple, t: cython.double, q1: list, v1: list, a1: list, acc: list,
          jerk: list) -> cython.bint:  # fmt: skip
    """True if the curve at ``t`` after ``q1`` (velocity ``v1``, acceleration ``a1``) exceeds."""
    c0: list = seg[0]
    c1: list = seg[1]
    c2: list = seg[2]
    c3: list = seg[3]
    c4: list = seg[4]
    c5: list = seg[5]
    i: cython.Py_ssize_t
    qi: cython.double
    ac: cython.double
    for i in range(len(c0)):
        qi = c0[i] + t * (c1[i] + t * (c2[i] + t * (c3[i] + t * (c4[i] + t * c5[i]))))
        ac = (qi - q1[i]) - v1[i]
        if abs(ac) > acc[i] or abs(ac - a1[i]) > jerk[i]:
            return True
    return False


def bisect(seg: tuple, good: cython.double, bad: cython.double, q1: list, v1: list, a1: list,
           acc: list, jerk: list) -> cython.double:  # fmt: skip
    """The feasible ``t`` nearest to ``bad`` between ``good`` and ``bad``: 30 halvings."""
    mid: cython.double
    for _ in range(30):
        mid = 0.5 * (good + bad)
        if check(seg, mid, q1, v1, a1, acc, jerk):
            bad = mid
        else:
            good = mid
    return good
