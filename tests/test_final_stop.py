import math

import pytest

from pathstop.final_stop import final_stop_steps, reduced_acceleration_limits


@pytest.mark.parametrize(
    ("speed_in_jbar", "kappa"),
    # (6): |v| <= (kappa + 2)(kappa + 1)/2 jbar, smallest integer kappa
    [(0.0, -1), (0.5, 0), (1.0, 0), (1.01, 1), (3.0, 1), (3.5, 2), (6.0, 2), (10.0, 3), (55.0, 9)],
)
def test_kappa_is_the_smallest_integer_of_eq_7(speed_in_jbar, kappa):
    jbar = 2e-6
    assert final_stop_steps(speed_in_jbar * jbar, jbar) == kappa
    assert final_stop_steps(-speed_in_jbar * jbar, jbar) == kappa


def test_kappa_satisfies_eq_6_at_every_speed():
    jbar = 1.3e-6
    for i in range(2000):
        v = i * 0.137 * jbar
        kappa = final_stop_steps(v, jbar)
        assert v <= (kappa + 2) * (kappa + 1) / 2 * jbar
        assert kappa == -1 or v > (kappa + 1) * kappa / 2 * jbar


@pytest.mark.parametrize("ratio", [1e20, 1e29, 1e40, 1e50, 1e60, 1e200])
def test_kappa_of_huge_speed_ratios_is_found_and_nearly_eq_7(ratio):
    # for ratios of 1e40-1e60 the settling loops of (6) never ended before
    kappa = final_stop_steps(ratio, 1.0)
    root = -1.5 + math.sqrt(0.25 + 2.0 * ratio)  # (7) before rounding up
    assert abs(kappa - root) <= 1.0 + 1e-12 * root


def test_eq_9_with_common_kappa():
    jbar = [1.0, 1.0]
    abar = [10.0, 10.0]
    v = [6.0, 3.0]  # kappa_0 = 2 (6 <= 6), kappa_1 = 1; kappa = 2
    a = [-1.0, -0.5]
    reduced = reduced_acceleration_limits(v, a, abar, jbar)
    assert reduced == pytest.approx([6.0 / 3 + 1.0, 3.0 / 3 + 1.0])  # (9)


def test_eq_10_when_the_reduced_limit_is_unreachable():
    # (9) gives 6/3 + 1 = 3 for axis 0, but |a| - jbar = 4.5 > 3: the fastest final stop is (10)
    reduced = reduced_acceleration_limits([6.0, 0.0], [-5.5, 0.0], [10.0, 10.0], [1.0, 1.0])
    assert reduced[0] == pytest.approx(4.5)


def test_limit_is_unmodified_when_the_ramp_did_not_begin():
    # large speed: (9) exceeds abar, so abar is kept
    abar = [2.0]
    assert reduced_acceleration_limits([100.0], [0.0], abar, [1.0]) == abar
    # kappa <= 0: at rest or stoppable within one step
    assert reduced_acceleration_limits([0.5], [0.0], abar, [1.0]) == abar
    # kappa = 1 for v = 3 jbar: (9) gives 3/2 + 1/2 = 2
    assert math.isclose(reduced_acceleration_limits([3.0], [0.0], [5.0], [1.0])[0], 2.0)
