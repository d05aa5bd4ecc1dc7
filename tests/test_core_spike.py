"""The spike kernels of benchmarks/core_spike agree bit for bit, uncompiled (the compiled ones
are checked by ``python -m benchmarks.core_spike``, which needs Cython and a compiler)."""

from __future__ import annotations

import random
from array import array

import numpy as np
import pytest

pytest.importorskip("cython")  # the kernels in Cython's pure-Python mode import it uncompiled

from benchmarks.core_spike import kernel_arrays, kernel_flat, kernel_lists, kernel_typed


def _case(seed: int, n: int):
    rng = random.Random(seed)
    seg = tuple([rng.uniform(-1.0, 1.0) for _ in range(n)] for _ in range(6))

    def at(s):
        return [a + s * (b + s * (c + s * (d + s * (e + s * f)))) for a, b, c, d, e, f in zip(*seg)]

    q1, q2, q3 = at(0.0), at(-0.5), at(-1.0)
    v1 = [x - y for x, y in zip(q1, q2)]
    a1 = [(x - y) - (y - z) for x, y, z in zip(q1, q2, q3)]
    acc = [rng.uniform(0.01, 1.0) for _ in range(n)]
    jerk = [rng.uniform(0.01, 1.0) for _ in range(n)]
    return seg, q1, v1, a1, acc, jerk


@pytest.mark.parametrize("seed", range(20))
def test_the_kernels_find_the_same_bits(seed):
    n = 1 + seed % 8
    seg, q1, v1, a1, acc, jerk = _case(seed, n)
    reference = kernel_lists.bisect(seg, 0.0, 1.0, q1, v1, a1, acc, jerk)
    assert kernel_typed.bisect(seg, 0.0, 1.0, q1, v1, a1, acc, jerk) == reference
    rows = [np.array(x) for x in (q1, v1, a1, acc, jerk)]
    assert kernel_arrays.bisect(np.array(seg), 0.0, 1.0, *rows) == reference
    flat = [array("d", x) for x in (q1, v1, a1, acc, jerk)]
    assert kernel_flat.bisect(array("d", [x for r in seg for x in r]), 0.0, 1.0, *flat) == reference
    if reference > 0.0:  # a point the bisection found feasible
        assert not kernel_lists.check(seg, reference, q1, v1, a1, acc, jerk)
