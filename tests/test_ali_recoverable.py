"""Stage 3b of ``"ali"``: braking no harder than a state that can be held or eased off."""

from __future__ import annotations

import math

import numpy as np
import pytest

import pathstop
from pathstop import AliOptions, corpus
from pathstop.curve import SegmentCache
from pathstop.methods import ALI_COMPILED, make_method
from pathstop.methods.ali.recoverable import SegmentBounds, recoverable_braking
from pathstop.path import DesiredPath

RECOVERABLE = AliOptions(program_share=0.9)


def _line_samples(n: int, speed: float) -> list[list[float]]:
    return [[speed * m, -0.5 * speed * m] for m in range(n)]


def _path(samples):
    path = DesiredPath(len(samples[0]))
    for sample in samples:
        path.append(list(sample))
    return path


def _cap(samples, s1, sigma1, braking, acc, jerk, share=0.9, jerk_share=0.9):
    return recoverable_braking(
        SegmentBounds(), SegmentCache(), _path(samples), s1, sigma1, braking, acc, jerk, share,
        jerk_share,
    )  # fmt: skip


def test_on_a_line_within_reach_of_its_limits_the_braking_is_kept():
    samples = _line_samples(40, 1e-3)
    # braking 1e-3 samples/step^2 at 1e-3 rad/sample is 1e-6 rad/step^2 on axis 0
    assert _cap(samples, 38.0, 1.0, 1e-3, [1e-5, 1e-5], [1e-6, 1e-6]) == 1e-3


def test_braking_an_axis_beyond_its_share_of_acceleration_is_cut():
    samples = _line_samples(40, 1e-3)
    # a jerk limit too soft to let go of the braking before rest: at most b**2 / (2 J / |c'|)
    # of speed may go into letting go of it
    acc, jerk = [1e-6, 1e-6], [1e-10, 1e-10]
    cut = _cap(samples, 38.0, 1.0, 1e-3, acc, jerk)
    assert 0.0 < cut < 1e-3
    assert cut**2 / (2.0 * jerk[0] / 1e-3) <= 1.0 - cut
    assert _cap(samples, 38.0, 1.0, cut, acc, jerk) == cut
    stiff = _cap(samples, 38.0, 1.0, 1e-3, acc, [1e-6, 1e-6])
    assert stiff == 1e-3  # a stiff jerk limit lets go of it in one step


def test_coasting_is_always_recoverable():
    samples = [[math.sin(0.3 * m), math.cos(0.3 * m)] for m in range(30)]  # far over its limits
    assert _cap(samples, 28.0, 1.0, 0.5, [1e-6, 1e-6], [1e-7, 1e-7]) == pytest.approx(0.0, abs=1e-3)


def test_a_bend_received_ahead_limits_how_much_braking_builds_up():
    # straight, then a bend where axis 1 turns with most of its acceleration; axis 1 lets go of
    # braking slowly, so braking that would meet the bend in full is cut before it is received
    # from the samples and more once it is
    q = [[1e-3 * m, 0.0] for m in range(30)]
    for m in range(30, 60):
        q.append([q[-1][0] + 1e-3, q[-1][1] + 0.9e-6 * (m - 29)])
    acc, jerk = [1e-6, 1e-6], [1e-8, 1e-8]
    before = _cap(q[:30], 8.0, 1.0, 1e-3, acc, jerk)
    received = _cap(q, 8.0, 1.0, 1e-3, acc, jerk)
    assert received < 0.5 * before < 1e-3


def test_the_option_runs_compiled_where_the_extension_exists():
    method = make_method("ali", RECOVERABLE)
    assert getattr(method, "compiled", False) is ALI_COMPILED


def test_a_stop_of_a_desired_at_its_full_limits_still_comes_to_rest():
    # a circle run up to a speed whose centripetal acceleration is all of the limit, more than
    # the 90 % the option assumes
    cycle, radius = 0.004, 0.5
    limits = pathstop.Limits([2.0, 2.0], [40.0, 40.0], cycle_time=cycle)
    speed = math.sqrt(2.0 * radius)  # v**2 / r = A
    t = np.arange(900) * cycle
    angle = speed / radius * np.cumsum(np.clip(t / 0.6, 0.0, 1.0)) * cycle
    q = radius * np.column_stack([np.cos(angle), np.sin(angle)])
    result = pathstop.simulate_stop(q, 400, limits, method="ali", options=RECOVERABLE)
    assert result.status is pathstop.StopStatus.STOPPED
    assert result.check().ok
    plain = pathstop.simulate_stop(q, 400, limits, method="ali")
    assert plain.stop_steps <= result.stop_steps < 4 * plain.stop_steps


def test_online_equals_offline_with_the_option():
    limits = pathstop.Limits([2.0, 3.0], [20.0, 60.0], cycle_time=0.004)
    t = np.arange(300) * 0.004
    q = np.column_stack([0.3 * np.sin(2.0 * t), 0.2 * np.cos(3.0 * t)])
    offline = pathstop.simulate_stop(q, 150, limits, method="ali", options=RECOVERABLE)
    stopper = pathstop.Stopper(limits, method="ali", options=RECOVERABLE)
    rows = [stopper.update(q[0])]
    for k in range(1, 300):
        if k == 150:
            stopper.trigger()
        rows.append(stopper.update(q[k]))
    assert np.array_equal(np.array(rows)[: len(offline.q)], offline.q)


def test_a_chained_point_to_point_stop_that_leaves_the_path_without_it_stays_with_it():
    # six axes, 1.66 ms, J/A from 1 to 60 1/s: the braking that builds up through the softest
    # axes cannot be let go when the segments meet, and the plain stop leaves the path there
    pytest.importorskip("ruckig")
    from benchmarks.evaluate import polyline_distance
    from benchmarks.space.cases import draw_program

    program = draw_program(32)
    q, limits = program.q_desired, program.limits
    plain = pathstop.simulate_stop(q, 458, limits, method="ali")
    kept = pathstop.simulate_stop(q, 458, limits, method="ali", options=RECOVERABLE)
    assert program.measured_usage <= 0.9
    assert polyline_distance(plain.q[458:], q).max() > 1e-3
    assert polyline_distance(kept.q[458:], q).max() < 1e-5
    assert kept.check().ok


def test_the_bounds_of_a_segment_hold_between_its_samples():
    # the curve overshoots the sample differences between the samples (where a third difference
    # jumps); its slope and bend stay within their Bernstein bounds at every point of a segment
    rng = np.random.default_rng(5)
    k = np.arange(14, dtype=float)
    jerk = np.where(k < 8, 1.0, -0.5) * 1e-4
    q = np.column_stack([np.cumsum(np.cumsum(np.cumsum(jerk))), rng.normal(0.0, 1e-3, 14)])
    path = _path(q.tolist())
    cache = SegmentCache()
    bounds = SegmentBounds()
    t = np.linspace(0.0, 1.0, 201)
    for m in range(3, 13):
        c = np.array(cache.get(path, m))  # power x axis
        lo1, hi1, lo2, hi2, lo3, hi3 = map(np.array, bounds.at(cache, path, m))
        for axis in range(2):
            p = np.polynomial.Polynomial(c[:, axis])
            for (lo, hi), order in (((lo1, hi1), 1), ((lo2, hi2), 2)):
                values = p.deriv(order)(t)
                scale = np.abs(values).max() + 1e-30
                assert values.min() >= lo[axis] - 1e-12 * scale, (m, axis, order)
                assert values.max() <= hi[axis] + 1e-12 * scale, (m, axis, order)
        third = q[m + 1] - 3.0 * q[m] + 3.0 * q[m - 1] - q[m - 2]
        assert lo3 == pytest.approx(third, abs=1e-15) and list(lo3) == list(hi3)
    # where the third difference jumps the curve's jerk leaves the sample differences' range,
    # which the jerk of a step spanning about three samples averages out
    top = max(
        np.abs(np.polynomial.Polynomial(np.array(cache.get(path, m))[:, 0]).deriv(3)(t)).max()
        for m in range(3, 13)
    )
    assert top > 2.0 * np.abs(jerk).max()


def test_a_stop_whose_bend_the_sample_differences_underestimate_stays_on_the_path():
    # nine axes of chained point-to-point motions using 87 % of their limits: between the
    # samples of a bend the curve asks an axis for more acceleration than the sample
    # differences show, and a braking state judged on them could neither be held nor eased off
    seed, trigger = 242, 597
    pytest.importorskip("ruckig")
    from benchmarks.evaluate import polyline_distance
    from benchmarks.space.cases import draw_program

    program = draw_program(seed)
    q, limits = program.q_desired, program.limits
    assert program.measured_usage <= 0.9
    kept = pathstop.simulate_stop(q, trigger, limits, method="ali", options=RECOVERABLE)
    assert kept.status is pathstop.StopStatus.STOPPED
    assert kept.check().ok
    assert polyline_distance(kept.q[trigger:], q).max() < 1e-5


# -- the share seen in the received samples (``program_share=None``) ------------------------


def _share_by_hand(q: np.ndarray, limits: pathstop.Limits, jerk_only: bool = False) -> float:
    """The largest ``|a|/abar``, ``|j|/jbar`` of the backward differences of ``q``."""
    padded = np.concatenate((np.repeat(q[:1], 3, axis=0), q))
    a = np.diff(padded, 2, axis=0)[1:]
    j = np.diff(padded, 3, axis=0)
    jerk = float(np.max(np.abs(j) / limits.jbar))
    return jerk if jerk_only else max(float(np.max(np.abs(a) / limits.abar)), jerk)


def test_the_stopper_keeps_the_largest_share_of_the_limits_the_samples_used():
    case = corpus.generate(12, seed=2)[7]
    q, limits = case.q_desired, case.limits
    online = pathstop.Stopper(limits, method="ali")
    for row in q[:200]:
        online.update(row)
    offline = pathstop.Stopper(limits, method="ali")
    offline.follow(q[:120])
    offline.follow(q[120:200])
    seen = online.desired_share
    assert seen == online._path.share
    assert seen == offline.desired_share  # follow() gives the bits update() gives
    assert seen == pytest.approx(_share_by_hand(q[:200], limits), rel=1e-12)
    assert 0.0 < seen < 1.0
    jerk = online._path.jerk_share
    assert jerk == offline._path.jerk_share
    assert jerk == pytest.approx(_share_by_hand(q[:200], limits, jerk_only=True), rel=1e-12)
    assert 0.0 < jerk <= seen


def test_the_jerk_share_is_kept_apart_from_the_share_of_acceleration():
    # a tenth of the jerk limit builds up half the acceleration limit, then holds it
    limits = pathstop.Limits([10.0, 10.0], [100.0, 100.0], cycle_time=0.004)
    ramp = 0.5 * limits.abar[0] / (0.1 * limits.jbar[0])  # samples to build it up
    m = np.arange(300.0)
    acc = 0.1 * limits.jbar[0] * np.minimum(m, ramp)
    along = np.cumsum(np.cumsum(acc))
    q = np.column_stack((along, 0.5 * along))
    stopper = pathstop.Stopper(limits, method="ali")
    stopper.follow(q)
    assert stopper.desired_share == pytest.approx(0.5, rel=1e-6)
    assert stopper._path.jerk_share == pytest.approx(0.1, rel=1e-6)


def test_a_revision_counts_into_the_share():
    limits = pathstop.Limits([10.0, 10.0], [100.0, 100.0], cycle_time=0.004)
    m = np.arange(80.0)
    along = 0.1 * limits.jbar[0] * m**3 / 6.0  # a tenth of the jerk limit, from rest
    q = np.column_stack((along, -0.5 * along))
    stopper = pathstop.Stopper(limits, method="ali")
    for row in q[:50]:
        stopper.update(row)
    stopper.trigger()
    for row in q[50:66]:
        stopper.update(row)
    before = stopper._path.share
    start = math.floor(stopper.last_step.s) + 1
    m = np.arange(66 - start)
    bent = q[start:66].copy()
    bent[:, 1] += 0.5 * limits.jbar[1] * m**3 / 6.0  # half the jerk limit
    stopper.revise_path(start, bent)
    assert before == pytest.approx(0.256)  # the acceleration at sample 65, 0.1 J (65 - 1)
    assert stopper._path.share == pytest.approx(0.45)  # axis 1's jerk, -0.05 + 0.5 of it
    assert stopper._path.jerk_share == pytest.approx(0.45)


def test_by_default_the_seen_share_is_the_one_assumed():
    # a stated share below the one seen changes nothing; one above it brakes more gently
    for case in corpus.generate(40, seed=3)[::4]:
        stop = (case.q_desired, case.trigger, case.limits, "ali")
        seen = _share_by_hand(case.q_desired[: case.trigger + 1], case.limits)
        default = pathstop.simulate_stop(*stop)
        below = pathstop.simulate_stop(*stop, options=AliOptions(program_share=0.5 * seen))
        assert default.q.tobytes() == below.q.tobytes(), case.name
        above = pathstop.simulate_stop(*stop, options=AliOptions(program_share=0.99))
        assert above.stop_steps >= default.stop_steps - 1, case.name


def test_without_the_final_approach_the_stage_stays_out_and_the_stops_end():
    # the continuations of stage 3b end in the final approach of Section II-B; without it the
    # stage would let the braking coast at a creeping speed
    for case in corpus.generate(40, seed=6)[3:6]:
        result = pathstop.simulate_stop(
            case.q_desired, case.trigger, case.limits, "ali", final_stop=False
        )
        assert result.status is not pathstop.StopStatus.NOT_STOPPED, case.name
        assert result.stop_steps < 400, case.name  # (its last step jumps to rest)
