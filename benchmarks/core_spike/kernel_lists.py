"""The kernel as the Python reference writes it: lists of floats, no types."""


def check(seg, t, q1, v1, a1, acc, jerk):  # type: ignore[no-untyped-def]
    """True if the curve at ``t`` after ``q1`` (velocity ``v1``, acceleration ``a1``) exceeds."""
    c0, c1, c2, c3, c4, c5 = seg
    q = [a + t * (b + t * (c + t * (d + t * (e + t * f))))
         for a, b, c, d, e, f in zip(c0, c1, c2, c3, c4, c5)]  # fmt: skip
    for i, qi in enumerate(q):
        ac = (qi - q1[i]) - v1[i]
        if abs(ac) > acc[i] or abs(ac - a1[i]) > jerk[i]:
            return True
    return False


def bisect(seg, good, bad, q1, v1, a1, acc, jerk):  # type: ignore[no-untyped-def]
    """The feasible ``t`` nearest to ``bad`` between ``good`` and ``bad``: 30 halvings."""
    for _ in range(30):
        mid = 0.5 * (good + bad)
        if check(seg, mid, q1, v1, a1, acc, jerk):
            bad = mid
        else:
            good = mid
    return good
