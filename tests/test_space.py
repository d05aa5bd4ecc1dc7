"""benchmarks.space: the physical-space programs, the certificate, and the sweep's verdicts."""

import math

import numpy as np
import pytest

import pathstop

pytest.importorskip("ruckig")  # the programs are timed by Ruckig (bench extra)
pytest.importorskip("scipy")  # the certificate's optimiser

from benchmarks.space import cases, certificate, sweep  # noqa: E402


@pytest.fixture(scope="module")
def programs() -> list[cases.SpaceProgram]:
    return [cases.draw_program(seed) for seed in range(24)]


def test_programs_are_reproducible_and_split_by_parity() -> None:
    a, b = cases.draw_program(7), cases.draw_program(7)
    assert np.array_equal(a.q_desired, b.q_desired) and a.triggers == b.triggers
    assert a.limits.cycle_time == b.limits.cycle_time
    assert [cases.half_of(s) for s in (0, 1, 2, 3)] == ["tune", "held-out", "tune", "held-out"]
    assert a.half == "held-out"


def test_programs_stay_within_their_usage_and_the_space(programs) -> None:
    for p in programs:
        v, a, j = pathstop.backward_differences(p.q_desired)
        used = max(np.max(np.abs(a) / p.limits.abar), np.max(np.abs(j) / p.limits.jbar))
        rounding = np.max(8 * np.spacing(np.abs(p.q_desired).max(axis=0)) / p.limits.jbar)
        assert used <= p.usage * (1 + 1e-9) + rounding, p.seed
        assert cases.USAGE_RANGE[0] <= p.usage <= cases.USAGE_RANGE[1]
        assert 1 <= p.n_axes <= 12
        assert 0.0005 <= p.limits.cycle_time <= 0.012
        jerk_ratio = p.limits.max_jerk / p.limits.max_acceleration
        assert np.all((jerk_ratio >= 1.0 - 1e-9) & (jerk_ratio <= 1000.0 * (1 + 1e-9)))
        assert np.all(np.abs(p.q_desired[0]) <= 2 * math.pi + 1e-12)
        assert np.array_equal(p.q_desired[-1], p.q_desired[-cases.HOLD_SAMPLES])  # at rest
        assert all(3 <= t < p.q_desired.shape[0] for t in p.triggers)
        moving = np.any(np.diff(p.q_desired, axis=0) != 0.0, axis=1)
        assert moving[min(p.triggers) - 1 :].any()


def test_every_family_is_drawn(programs) -> None:
    assert {p.family for p in programs} == set(cases.FAMILIES)


def test_lines_are_straight(programs) -> None:
    for p in programs:
        if p.family not in ("line", "reversal"):
            continue
        rel = p.q_desired - p.q_desired[0]
        far = rel[np.argmax(np.linalg.norm(rel, axis=1))]
        unit = far / np.linalg.norm(far)
        across = rel - np.outer(rel @ unit, unit)
        assert np.abs(across).max() <= 1e-9 * max(1.0, np.abs(p.q_desired).max()), p.seed


def _one_axis(speed: float, samples: int) -> np.ndarray:
    """A single axis ramped up to ``speed`` [rad/step] with a smooth profile, then held."""
    k = np.arange(samples, dtype=float)
    ramp = np.clip(k / 40.0, 0.0, 1.0)
    velocity = speed * ramp**3 * (10 - 15 * ramp + 6 * ramp**2)
    return np.cumsum(velocity)[:, None] + 1.0


def test_certificate_finds_a_warp_and_checks_it_independently() -> None:
    q = np.vstack([_one_axis(0.01, 600), np.full((3, 1), _one_axis(0.01, 600)[-1, 0])])
    limits = pathstop.Limits.from_per_step([2e-3], [2e-4], 0.004)
    trigger = 100
    bound = pathstop.lower_bound_steps(q, trigger, limits)
    found = certificate.certify(q, trigger, limits, bound)
    assert found.found and found.kind == "warp"
    assert found.steps is not None and found.steps >= bound
    s = found.s
    assert s is not None and np.all(np.diff(s) >= 0) and np.all(s <= np.arange(s.size))
    # rebuild on a straight path: the curve through collinear samples is the same line
    positions = np.interp(s, np.arange(q.shape[0]), q[:, 0])[:, None]
    assert pathstop.check_limits(positions, limits, start=trigger).ok
    assert pathstop.standstill_index(positions, start=trigger) == trigger + found.steps


def test_certificate_reports_a_stop_no_path_leaves_room_for() -> None:
    # the program ends 4 samples after the trigger at full speed: no stop within the limits
    # fits on the path, whatever the warp or the optimiser does
    moving = _one_axis(0.02, 140)
    q = np.vstack([moving, np.repeat(moving[-1:], 3, axis=0)])
    limits = pathstop.Limits.from_per_step([1e-3], [1e-4], 0.004)
    trigger = 136
    bound = pathstop.lower_bound_steps(q, trigger, limits)
    found = certificate.certify(q, trigger, limits, bound)
    assert not found.found and found.kind == "" and "no on-path stop" in found.reason


def test_certificate_rejects_a_history_over_the_limits() -> None:
    q = np.vstack([np.zeros((5, 1)), np.full((50, 1), 1.0)])  # a jump before the trigger
    limits = pathstop.Limits.from_per_step([1e-3], [1e-4], 0.004)
    found = certificate.certify(q, 20, limits, 5)
    assert not found.found and "before the trigger" in found.reason


def test_warp_brakes_smoothly_to_rest() -> None:
    s = certificate.warp_s(trigger=10, delay=3, ramp=50)
    sigma = np.diff(s)
    assert np.all(sigma[:12] == 1.0)  # the samples, then three steps of waiting
    assert np.all(np.diff(sigma[12:]) <= 0.0) and sigma[-1] == 0.0
    assert certificate.warp_parameters(10)[0] == 10


def _record(**changes) -> sweep.StopRecord:
    values = dict(
        name="x", seed=0, half="tune", family="ptp", n_axes=6, cycle_time=0.004, usage=0.5,
        min_ratio=5.0, status="stopped", stop_steps=10, lower_bound=8, violating=False,
        worst_ratio=0.9, deviation=0.0, curve_gap=0.0, off_path=False, off_path_status=False,
        rebound=False, rebound_certified=False, certificate="", certificate_steps=None,
        reason="", seconds=0.0,
    )  # fmt: skip
    values.update(changes)
    return sweep.StopRecord(**values)


def test_sweep_counts_each_verdict_apart() -> None:
    records = [
        _record(),
        _record(stop_steps=12),
        _record(violating=True),
        _record(off_path=True, certificate="warp", deviation=2e-3),
        _record(off_path=True, certificate="none", deviation=5e-3),
        _record(rebound=True),
        _record(rebound=True, rebound_certified=True, certificate="warp"),
    ]
    s = sweep.summarize(records)
    assert (s["stops"], s["violating"], s["off_path"]) == (7, 1, 2)
    assert (s["off_path_certified"], s["off_path_unavoidable"], s["rebounds"]) == (1, 1, 2)
    assert s["rebounds_certified"] == 1
    # the violation, the certified stop off the path and the certified rebound
    assert s["failures"] == 3
    assert s["worst_deviation_mrad"] == pytest.approx(5.0)
    # ratios of the stops within the limits and on the path only: 10/8, 12/8, and the rebounds'
    assert s["ratio_median"] == pytest.approx(1.25) and s["ratio_max"] == pytest.approx(1.5)


def test_a_program_of_the_space_is_evaluated_stop_by_stop() -> None:
    program = cases.draw_program(56)  # a short program: one axis at 11 ms
    records = sweep.evaluate_program(56)
    assert [r.name for r in records] == [f"{program.family}/56@{t}" for t in program.triggers]
    for r in records:
        result = pathstop.simulate_stop(
            program.q_desired, int(r.name.split("@")[1]), program.limits
        )
        assert (r.status, r.stop_steps) == (result.status.value, result.stop_steps)
        assert r.stop_steps >= r.lower_bound > 0
        assert not r.violating and r.half == "tune"
        assert r.off_path == (r.deviation > 1.01 * r.curve_gap + 1e-12)
        assert r.certificate == ("" if not (r.off_path or r.rebound) else r.certificate)


def test_a_rebound_counts_against_the_method_only_where_a_stop_without_one_was_found() -> None:
    # program 88 (one axis) turns back 6 samples after the trigger at 143, sooner than any stop
    # can end (16 steps): the stop passes the turn on the path, and the only stop found is the
    # program's own, which passes it too
    records = {r.name: r for r in sweep.evaluate_program(88)}
    turn = records["blend/88@143"]
    assert turn.rebound and turn.lower_bound > 6 and turn.certificate == "program"
    assert pathstop.has_rebound(cases.draw_program(88).q_desired, start=143)
    assert not turn.rebound_certified and not turn.failure
    for record in records.values():
        assert record.rebound_certified <= record.rebound
