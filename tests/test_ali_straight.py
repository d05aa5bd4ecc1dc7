"""The joint-space final ramp of ``ali`` on a path straight at the trigger."""

from __future__ import annotations

import contextlib
from unittest.mock import patch

import numpy as np
import pytest
from benchmarks.bench_stop_map import kr16_limits, ptp_program
from benchmarks.fuzz.cases import draw_case
from benchmarks.fuzz.invariants import run_case

import pathstop
from ali_tuning import make, tuned
from pathstop import AliOptions, corpus
from pathstop.methods.ali import Ali
from pathstop.methods.ali.tuning import TUNING
from pathstop.methods.base import StepLimits
from pathstop.path import DesiredPath


def _path(rows: np.ndarray) -> DesiredPath:
    path = DesiredPath(rows.shape[1])
    path.samples = [list(map(float, row)) for row in rows]
    return path


def _line_case(name: str) -> corpus.Case:
    """The corpus line stop ``line/SEED/phase@trigger``, rebuilt from its trajectory seed."""
    return next(c for c in corpus.line_cases(int(name.split("/")[1])) if c.name == name)


def _ali_steps(case: corpus.Case, **changes: object) -> int:
    """Stop steps of ``ali`` on ``case`` with the ``Ali`` tunables ``changes``; the stop must
    reach standstill on the path and within the limits."""
    with tuned(**changes) if changes else contextlib.nullcontext():
        result = pathstop.simulate_stop(case.q_desired, case.trigger, case.limits, "ali")
    assert result.status is pathstop.StopStatus.STOPPED, (case.name, changes)
    assert result.check().limits.ok, (case.name, changes)
    return result.stop_steps


def _paper_steps(case: corpus.Case) -> int:
    """Stop steps of ``ali-paper`` on ``case``."""
    return pathstop.simulate_stop(case.q_desired, case.trigger, case.limits, "ali-paper").stop_steps


def _optimal_paper_steps(case: corpus.Case) -> int:
    """Stop steps of ``ali-paper`` on ``case``, which must be the per-axis lower bound."""
    paper = _paper_steps(case)
    assert paper == pathstop.lower_bound_steps(case.q_desired, case.trigger, case.limits)
    return paper


def _straight(rows: np.ndarray, tolerance: float = 1e-9) -> bool:
    method = Ali(AliOptions(straight_tolerance=tolerance))
    return method._straight(_path(rows), float(len(rows) - 2))


def test_a_line_with_any_speed_profile_is_straight_and_a_bend_is_not():
    t = np.arange(12.0)
    direction = np.array([0.3, -0.5, 0.81])
    line = 0.2 + np.outer(0.01 * t + 0.002 * t**2, direction)  # speeding up along one line
    assert _straight(line)
    bent = line.copy()
    bent[-1, 0] += 1e-5  # the newest sample leaves the line by 1e-5 rad
    assert not _straight(bent)
    arc = np.column_stack([np.cos(0.05 * t), np.sin(0.05 * t), 0.0 * t])
    assert not _straight(arc)
    assert not _straight(np.ones((12, 3)))  # no motion: no line
    assert not _straight(line, tolerance=-1.0)  # negative: never


def test_the_default_plans_stops_on_lines_in_joint_space():
    assert AliOptions().straight_tolerance == 1e-9
    assert TUNING.joint_newton_steps == 1
    assert TUNING.rest_margin == 1.0


def test_linearising_the_joint_ramp_again_keeps_stops_at_the_end_of_a_line_on_the_path():
    # programs straight at the trigger whose desired timing slows to rest within a few samples
    # (a line and two corner programs of the CI fuzz sweep): the linearisation at the zero-jerk
    # continuation alone brakes the slowest axis into a dead end, which it leaves per axis (off
    # the path, with a rebound)
    # (the desired comes to rest there, so by default these keep the ramp in s: rest_margin 0
    # lets the joint-space ramp run them; the exact line stop runs these 2-step stops from
    # their first step, so the ramp is measured with the line stop waiting for one more
    # sample, line_samples_after 1)
    for seed in (702, 1150, 1355):
        params = draw_case(seed, "short")
        with tuned(rest_margin=0.0, line_samples_after=1):
            with tuned(joint_newton_steps=0):
                once = run_case(params)
            again = run_case(params)
        assert once.left_path and once.rebound, seed
        assert again.status == "stopped" and not again.failures, (seed, again.failures)
        assert again.limits_ok and again.stop_steps <= once.stop_steps
        with tuned(rest_margin=0.0, joint_newton_steps=0):
            line_stop = run_case(params)
        assert line_stop.status == "stopped" and not line_stop.failures, seed
        assert line_stop.stop_steps == again.stop_steps


def test_on_lines_the_joint_space_ramp_is_at_the_bound_and_never_over_a_limit():
    cases = corpus.straight_lines(60, seed=4)

    def run(method, tolerance):
        with tuned(straight_tolerance=tolerance):
            return [pathstop.simulate_stop(c.q_desired, c.trigger, c.limits, method) for c in cases]

    joint, default, paper = run("ali", 1e-9), run("ali", -1.0), run("ali-paper", -1.0)
    bounds = [pathstop.lower_bound_steps(c.q_desired, c.trigger, c.limits) for c in cases]
    for result in joint:
        assert result.check().limits.ok
        assert result.status is pathstop.StopStatus.STOPPED
    ratio = [r.stop_steps / b for r, b in zip(joint, bounds) if b > 0]
    paper_ratio = [r.stop_steps / b for r, b in zip(paper, bounds) if b > 0]
    assert np.median(ratio) <= np.median(paper_ratio)  # no slower than ali-paper on lines
    default_ratio = [r.stop_steps / b for r, b in zip(default, bounds) if b > 0]
    assert np.median(ratio) == 1.0  # at the per-axis bound
    # every kind of line trigger, slowing down and three steps after the start too (measured
    # 1.015 / 1.040: the stops a step slower than ali-paper's are speeding-up ones)
    assert np.percentile(ratio, 95) <= 1.05 and max(ratio) <= 1.1
    assert np.mean(ratio) < np.mean(default_ratio) - 0.03
    # a step slower than ali-paper in 5 of 60 (20 of 60 if a look-ahead plan whose last step
    # needs the whole jerk is rejected)
    slower = sum(a.stop_steps > p.stop_steps for a, p in zip(joint, paper))
    assert slower <= 8, slower


def test_the_exact_line_stop_stops_every_line_as_fast_as_ali_paper():
    # opt-in (TUNING.line_share): each axis' own final stop, solved exactly on the curve, with no
    # ramp in s and no look-ahead plan while it ends on a received line; 0 of these 60 lines a
    # step slower than ali-paper, against 5 of 60 without it
    cases = corpus.straight_lines(60, seed=4)
    paper = [pathstop.simulate_stop(c.q_desired, c.trigger, c.limits, "ali-paper") for c in cases]
    for share, most_slower in ((0.0, 8), (TUNING.line_share, 0)):
        with tuned(line_share=share):
            results = [
                pathstop.simulate_stop(c.q_desired, c.trigger, c.limits, "ali") for c in cases
            ]
        for result in results:
            assert result.check().limits.ok
            assert result.status is pathstop.StopStatus.STOPPED
        slower = sum(a.stop_steps > p.stop_steps for a, p in zip(results, paper))
        assert slower <= most_slower, (share, slower)
        if share == 0.0:
            assert slower > 0  # the test can tell the two apart (5 of 60)


def test_the_exact_line_stop_runs_to_the_end_once_it_runs():
    # blended PTP moves of the stop-map benchmark: these stops ran the line stop for a step while
    # their end was on the newest sample, then the blend beyond it arrived and the ramp in s took
    # over from a state it could not finish (off the path; measured before the line stop waited
    # for the sample after the stop's end to be received)
    limits = kr16_limits()
    q = ptp_program(10001, limits)
    for trigger in (760, 921, 1078, 4328, 8176, 9460):
        result = pathstop.simulate_stop(q[: trigger + 400], trigger, limits, "ali")
        assert result.status is pathstop.StopStatus.STOPPED, trigger
        assert result.check().limits.ok


@pytest.mark.parametrize(
    "name",
    [
        "line/2118917626/slowing-down@184",  # corpus seed 0
        "line/3500155050/slowing-down@286",  # corpus seed 0
        "line/1707675476/start+3@3",  # corpus seed 1: the line stop runs from the first step
    ],
)
def test_the_line_stop_runs_as_soon_as_the_sample_after_its_end_is_received(name):
    # the curve up to a received sample is final: the line stop need not wait for one more
    # sample (line_samples_after 1), and these stops are then as fast as
    # ali-paper's instead of a step slower (measured with the joint-space ramp at
    # joint_final_share 0.9 and its range linearised once: with 0.99 the first two are as fast
    # either way, with the range linearised again the third)
    case = _line_case(name)
    assert name.endswith(f"@{case.trigger}")
    paper = _paper_steps(case)
    then = {"joint_final_share": 0.9, "joint_straight_share": 0.9, "joint_range_newton_steps": 0}
    steps = {after: _ali_steps(case, line_samples_after=after, **then) for after in (0, 1)}
    assert TUNING.line_samples_after == 0
    assert steps == {0: paper, 1: paper + 1}


def test_the_joint_space_ramp_starts_its_ramp_down_late_enough_for_the_line_stop():
    # corpus seed 0: with final_share 0.9 the joint-space ramp started its ramp-down at step 8,
    # before the line stop fitted at step 9, and the stop took a step more than ali-paper's
    name = "line/2100181339/slowing-down@269"
    case = _line_case(name)
    paper = _paper_steps(case)
    then = _ali_steps(case, joint_final_share=0.9, joint_straight_share=0.9)
    assert (then, _ali_steps(case)) == (paper + 1, paper)


def test_where_the_desired_comes_to_rest_the_line_stop_runs_once_it_fits():
    # corpus seed 0: slowing-down lines whose desired comes to rest within the stop keep the ramp
    # in s (rest_margin), 1-2 steps slower than ali-paper without the line stop there
    for name, before, now in (
        ("line/2720427543/slowing-down@117", 9, 8),
        ("line/3797367295/slowing-down@156", 13, 11),
    ):
        case = _line_case(name)
        # (measured without the joint-space ramp there, rest_stop_share 0)
        steps = {
            at_rest: _ali_steps(case, line_stop_at_rest=at_rest, rest_stop_share=0.0)
            for at_rest in (False, True)
        }
        assert steps == {False: before, True: now}, name
        assert now >= _paper_steps(case)


@pytest.mark.parametrize(
    "name",
    [
        "line/2720427543/slowing-down@117",  # corpus seed 0
        "line/2454611994/slowing-down@152",  # corpus seed 0
        "line/3797367295/slowing-down@156",  # corpus seed 0
    ],
)
def test_the_joint_space_ramp_runs_once_the_desired_can_no_longer_turn_back_first(name):
    # the desired comes to rest within these stops: the ramp in s braked less than each axis
    # may, and the stops took a step more than ali-paper's. At the first step each axis' own
    # stop would end 6-12 % beyond the least distance the desired needs to turn back; one
    # sample later it ends before it, and the joint-space ramp takes over
    case = _line_case(name)
    paper = _optimal_paper_steps(case)
    # (measured before the onset steps of the ramp, rest_onset_ramp False)
    settings = ((0.0, False), (TUNING.rest_stop_share, False), (TUNING.rest_stop_share, True))
    steps = {
        (share, recheck): _ali_steps(
            case, rest_stop_share=share, rest_stop_recheck=recheck, rest_onset_ramp=False
        )
        for share, recheck in settings
    }
    assert TUNING.rest_stop_recheck
    assert steps == {
        (0.0, False): paper + 1,
        (TUNING.rest_stop_share, False): paper + 1,  # not at the first step
        (TUNING.rest_stop_share, True): paper,
    }
    assert _ali_steps(case, rest_onset_ramp=True) == paper


def test_past_its_onset_the_joint_space_ramp_waits_for_the_desired():
    # clean fuzz programs whose desired turns back within the stop (see the test below): the
    # onset steps keep them on the path. Run the joint-space ramp wherever each axis could
    # still halt before the desired could turn back, also where its own stop eases its
    # deceleration, and two of them leave the path: a ramp-down cannot take a turn back
    for seed in (20345793, 20348048):
        params = draw_case(seed, "full")
        assert run_case(params).status == "stopped", seed
        with patch.object(Ali, "_onset_brakes_first", lambda self, v1, a1, limits: True):
            assert run_case(params).left_path, seed


def test_each_axis_own_stop_builds_up_its_braking_until_its_ramp_down():
    acc, jerk = 1e-3, 2e-4  # rad/step^2, rad/step^3
    limits = StepLimits([acc] * 2, [jerk] * 2, [acc] * 2, [jerk] * 2, True)
    builds = Ali()._onset_brakes_first
    # at speed, no deceleration yet: each axis' own stop brakes harder this step, either sign
    assert builds([0.05, -0.05], [0.0, 0.0], limits)
    # at the acceleration limit with speed left: it holds it (an axis at rest does not count)
    assert builds([0.05, 0.0], [-acc, 0.0], limits)
    # near the end of its stop, braking hard: its ramp-down eases the deceleration, either sign
    # (1e-3 rad/step at -6e-4 rad/step^2: (7)-(10) allow 5.3e-4)
    assert not builds([1e-3, 0.05], [-3.0 * jerk, 0.0], limits)
    assert not builds([0.05, -1e-3], [0.0, 3.0 * jerk], limits)
    unbuilt = make(Ali, rest_onset_ramp=False)._onset_brakes_first
    assert not unbuilt([0.05, -0.05], [0.0, 0.0], limits)


@pytest.mark.parametrize(
    ("name", "tunable", "before"),
    [
        # the desired comes to rest within these stops, and at the first step (seed 1: the
        # first three) each axis' own stop would end beyond the least distance the desired
        # needs to turn back. But each axis' own stop still builds up its deceleration there,
        # and each axis could still halt before that point: the onset steps of the joint-space
        # ramp brake as hard as ali-paper's, where the ramp in s braked less
        ("line/2578740782/slowing-down@255", "rest_onset_ramp", False),  # corpus seed 1
        ("line/2279665034/slowing-down@112", "rest_onset_ramp", False),  # corpus seed 2
        ("line/3010676861/slowing-down@137", "rest_onset_ramp", False),  # corpus seed 3
        # the joint-space ramp runs from the first step on these lines; the feasible range
        # linearised at the zero-jerk continuation alone gave its onset 0.989-0.999 of the jerk
        ("line/2143797940/slowing-down@914", "joint_range_newton_steps", 0),  # corpus seed 4
        ("line/2173828887/speeding-up@9", "joint_range_newton_steps", 0),  # corpus seed 5
        ("line/1057384552/speeding-up@15", "joint_range_newton_steps", 0),  # corpus seed 7
        # the joint-space ramp from the first step, its stop ends beyond the newest
        # sample when the ramp-down starts, and ali-paper's stop fits by 1e-4 of its velocity:
        # with 0.99 of the jerk the ramp eased off too soon
        ("line/3631064111/slowing-down@121", "joint_straight_share", 0.99),  # corpus seed 0
        ("line/4093627276/slowing-down@175", "joint_straight_share", 0.99),  # corpus seed 6
        ("line/2465223254/slowing-down@266", "joint_straight_share", 0.99),  # corpus seed 7
    ],
)
def test_with_the_joint_space_ramp_at_full_jerk_these_lines_stop_time_optimally(
    name, tunable, before
):
    # without the change, each took a step more than ali-paper's stop, the lower bound
    case = _line_case(name)
    paper = _optimal_paper_steps(case)
    now = getattr(TUNING, tunable)
    assert now != before
    steps = {value: _ali_steps(case, **{tunable: value}) for value in (before, now)}
    assert steps == {before: paper + 1, now: paper}


def _stop_map_status(trigger: int) -> pathstop.StopStatus:
    limits = kr16_limits()
    q = ptp_program(10001, limits)
    result = pathstop.simulate_stop(q[: trigger + 400], trigger, limits, "ali")
    if result.status is pathstop.StopStatus.STOPPED:
        assert result.check().limits.ok, trigger
    if result.left_path:  # off the method's curve, within the path tolerance or not
        return pathstop.StopStatus.OFF_PATH
    return result.status


def test_where_a_line_bends_ahead_the_joint_space_ramp_lands_on_the_path():
    # blended PTP moves of the stop-map benchmark: the line bends into a blend just beyond the
    # newest sample while the ramp eases off, also where it already eases off faster than 0.99
    # of the jerk can follow (762): (10) eases it off with the whole jerk. With
    # joint_final_share from the first step of the bend on, and with joint_straight_share
    # throughout, all three stay on the path
    stopped = pathstop.StopStatus.STOPPED
    for share in (TUNING.joint_final_share, TUNING.joint_straight_share):
        with tuned(joint_final_share=share):
            statuses = {trigger: _stop_map_status(trigger) for trigger in (762, 764, 765)}
        assert set(statuses.values()) == {stopped}, share


def test_a_line_near_standstill_is_straight_within_the_rounding_of_its_samples():
    # three samples after the start the chord per sample is ~5e-7 rad, and 1e-9 of it is below
    # the rounding of joint values near 1 rad: corpus seed 9's line/3469732347/start+3@3 was not
    # straight at the trigger, and its ramp in s took 5 steps against ali-paper's 2
    t = np.arange(6.0)
    direction = np.array([-0.32, 0.49, 0.0, 0.68, 0.44, -0.06])
    offset = np.array([1.3, -0.7, 0.2, 2.1, -1.9, 0.4])
    start = offset + np.outer(1e-7 * t**2, direction)  # speeding up from rest along one line
    assert _straight(start)
    bent = start.copy()
    bent[-1, 2] += 1e-12  # far above the rounding (~2e-14 rad here), far below any real bend
    assert not _straight(bent)
    assert not _straight(start, tolerance=-1.0)  # negative: never straight
    case = _line_case("line/3469732347/start+3@3")
    assert _paper_steps(case) == _ali_steps(case, straight_tolerance=1e-9) == 2


def test_a_desired_within_its_jerk_limit_turns_back_no_sooner_than_the_least_distance():
    # _least_distance_to_turn: braking with the whole jerk from the start gives every later
    # velocity its least value, so no jerk sequence within the limit turns back sooner
    from pathstop.methods.ali.final_approach import least_distance_to_turn

    assert least_distance_to_turn(10.0, 0.0, 1.0, 100) == 9.0 + 7.0 + 4.0
    assert least_distance_to_turn(1.0, -2.0, 1.0, 100) == 0.0
    assert least_distance_to_turn(1.0, 0.0, 0.0, 100) == np.inf
    # within an acceleration limit of 2 as well
    assert least_distance_to_turn(10.0, 0.0, 1.0, 100, 2.0) == 9.0 + 7.0 + 5.0 + 3.0 + 1.0
    rng = np.random.default_rng(7)
    for _ in range(2000):
        speed, jbar = rng.uniform(0.1, 10.0), rng.uniform(0.01, 1.0)
        acc = rng.uniform(-3.0, 3.0) * jbar
        least = least_distance_to_turn(speed, acc, jbar, 10_000)
        v, a, distance = speed, acc, 0.0
        for _ in range(10_000):
            a += jbar * rng.choice([-1.0, rng.uniform(-1.0, 1.0), 1.0], p=[0.5, 0.3, 0.2])
            v += a
            if v <= 0.0:
                break
            distance += v
        assert distance >= least * (1.0 - 1e-12), (speed, acc, jbar)


@pytest.mark.parametrize("margin", [0.0, 1e-7, 1e-3])
def test_the_turn_back_bound_takes_at_least_the_jerk_limit_itself(margin, monkeypatch):
    # the desired may use each jerk limit (with the 1e-6 tolerance of a check), whatever margin
    # the stopper keeps inside it: the bound's jerk is never below that
    from pathstop.methods.ali import method as ali_module

    jbar, abar = [2.0e-6, 5.0e-6], [1e-4, 2e-4]
    limits = StepLimits(
        [a * (1 - 2 * margin) for a in abar],
        [j * (1 - 2 * margin) for j in jbar],
        [a * (1 - margin) for a in abar],
        [j * (1 - margin) for j in jbar],
        True,
    )
    seen = []
    least = ali_module.least_distance_to_turn

    def spy(speed: float, acc: float, jerk: float, most: int) -> float:
        seen.append(jerk)
        return least(speed, acc, jerk, most)

    monkeypatch.setattr(ali_module, "least_distance_to_turn", spy)
    t = np.arange(8.0)
    rows = np.outer(1e-3 * t - 1e-5 * t**2, [1.0, 2.0])  # one line, slowing down
    method = Ali()
    v1 = list(rows[-2] - rows[-3])
    a1 = list((rows[-2] - rows[-3]) - (rows[-3] - rows[-4]))
    method._stop_ends_before_rest(_path(rows), list(rows[-2]), v1, a1, limits)
    assert seen  # axis by axis, until one axis' stop does not fit
    for jerk, limit in zip(seen, jbar):
        assert jerk >= limit * (1 + 1e-6)
        assert jerk <= limit * (1 + 1e-6) * (1 + 1e-5)


def test_where_the_desired_turns_back_soon_the_joint_space_ramp_keeps_out():
    # clean fuzz programs (full) straight at the trigger whose desired turns back within the
    # stop: with the joint-space ramp from the first step (rest_margin 0) they leave the path;
    # each axis' own stop never ends before the desired could turn back, so the ramp in s keeps
    # them on it (measured with the ramp's share joint_final_share; with joint_straight_share,
    # which the ramp takes where the desired does not come to rest, 20331943 stays on it)
    for seed in (20331943, 20345793, 20348048):
        params = draw_case(seed, "full")
        assert run_case(params).status == "stopped", seed
        with tuned(rest_margin=0.0, joint_straight_share=TUNING.joint_final_share):
            assert run_case(params).left_path, seed


def test_the_line_stop_where_the_desired_comes_to_rest_keeps_a_larger_jerk_share():
    # clean fuzz program full 20329888: 4 axes, the desired rests one sample after the trigger;
    # with the straight paths' line_share the line stop leaves no step within the limits for
    # the second step, with rest_line_share it stops in 2 steps on the path
    params = draw_case(20329888, "full")
    assert TUNING.rest_line_share < TUNING.line_share
    outcome = run_case(params)
    assert outcome.status == "stopped" and not outcome.failures, outcome.failures
    assert outcome.stop_steps == 2
    with tuned(rest_line_share=TUNING.line_share):
        tight = run_case(params)
    # the samples at rest are the path's end: the tight share leaves it or rebounds there
    assert "clean_stop" in tight.failures and (tight.left_path or tight.rebound), tight.status


def test_a_line_stop_that_starts_runs_every_later_step_and_ends_before_its_end_sample(
    monkeypatch,
):
    # what the running line stop relies on when it keeps the sample its stop ends before instead
    # of simulating every axis' stop again: once it runs, it runs every later step, and the
    # command comes to rest before that sample (Python reference, the 60 lines of the line test)
    records: list[tuple[bool, int | None]] = []
    original = Ali._line_stop_fits

    def recording(self, *args):
        result = original(self, *args)
        records.append((result, self._line_end))
        return result

    monkeypatch.setattr(Ali, "_line_stop_fits", recording)
    monkeypatch.setitem(pathstop.methods.METHODS, "ali", Ali)
    limits = kr16_limits()
    program = ptp_program(10001, limits)
    stops = [(c.name, c.q_desired, c.trigger, c.limits) for c in corpus.straight_lines(60, seed=4)]
    # and stop-map stops where the line stop runs for one step without its end rule
    stops += [(f"ptp@{t}", program[: t + 400], t, limits) for t in (760, 921, 4328)]
    ran = 0
    for name, q, trigger, case_limits in stops:
        records.clear()
        result = pathstop.simulate_stop(q, trigger, case_limits, "ali")
        assert result.status is pathstop.StopStatus.STOPPED, name
        starts = [i for i, (fits, _) in enumerate(records) if fits]
        if not starts:
            continue
        ran += 1
        first = starts[0]
        assert all(fits for fits, _ in records[first:]), name
        end = records[first][1]
        assert end is not None and result.s[-1] < end, name
    assert ran >= 50, ran  # the line stop ran in most of them (measured: 58 of the 60 lines)


def _comes_to_rest(rows: np.ndarray, v1: list[float], acc: float, jerk: float) -> bool:
    n = rows.shape[1]
    limits = StepLimits([acc] * n, [jerk] * n, [acc] * n, [jerk] * n, True)
    return Ali()._comes_to_rest(_path(rows), v1, limits)


def test_a_line_whose_desired_comes_to_rest_within_the_stop_keeps_the_ramp_in_s():
    t = np.arange(12.0)
    direction = np.array([0.6, -0.8])
    cruise = np.outer(0.01 * t, direction)  # 0.01 rad/sample along the line
    v1 = list(0.01 * direction)
    # a per-axis stop from 0.008 rad/step at A = 1e-3, J = 2e-4 takes about 13 steps (6.5 samples)
    assert not _comes_to_rest(cruise, v1, 1e-3, 2e-4)
    # the same line slowing down by 2e-3 rad/sample per sample: at rest 5 samples ahead
    slowing = np.outer(0.03 * t - 1e-3 * t**2, direction)
    slowing_v1 = list(slowing[-2] - slowing[-3])
    assert _comes_to_rest(slowing, slowing_v1, 1e-3, 2e-4)
    assert not _comes_to_rest(slowing, slowing_v1, 1e-1, 1e-1)  # a stop of 2 steps: no
    # the curve has turned back by the newest sample while the command still moves forward
    assert _comes_to_rest(cruise[::-1].copy(), v1, 1e-3, 2e-4)


def test_one_axis_programs_turning_back_after_the_trigger_stop_on_the_path():
    # 100,000-case full fuzz sweep: with the joint-space ramp a one-axis line ending within two
    # samples ran onto the curve's overshoot of its end (PATH_END), and a one-axis reversal and
    # a corner program ran into dead ends (off the path)
    for seed, needs_margin in ((20291378, True), (20285409, False), (20329888, False)):
        params = draw_case(seed, "full")
        outcome = run_case(params)
        assert outcome.status == "stopped" and not outcome.failures, (seed, outcome.failures)
        with tuned(rest_margin=0.0):
            # without the rest test the ramp plans with joint_straight_share from the first
            # step: 20291378, whose desired comes to rest at the end of its line, then leaves
            # the path (with joint_final_share as the ramp's share it stays on it)
            assert bool(run_case(params).failures) == needs_margin, seed
            with tuned(joint_straight_share=TUNING.joint_final_share):
                assert not run_case(params).failures, seed


CREDIT = {
    "arrival_credit": 0.5,
    "reach_floor": 1.0,
    "viable_depth": 4,
    "cubic_depth": 1,
    "line_samples_after": 1,
    "line_share": 0.9999,
    "line_stop_at_rest": False,
}
"""A faster setting: it counts on samples arriving, and plans a shorter reach (with the line
stop that waits for one more sample; the default line stop keeps 20329888 on the path here)."""

STRAIGHT_TURN_BACKS = (20291378, 20327864, 20329888, 20332570)
"""Clean fuzz programs (``full``) straight at the trigger whose desired turns back or comes to
rest within a step or two of it; with that setting everywhere, they left the path."""


@pytest.mark.parametrize(
    ("straight", "off_path"),
    [
        # the defaults' reserve where the path is straight at the trigger: two still leave
        # with the faster setting's line stop
        ({}, {20291378, 20329888}),
        ({"straight_reach_floor": 1.0}, set(STRAIGHT_TURN_BACKS)),
        ({"straight_arrival_credit": 0.5}, set(STRAIGHT_TURN_BACKS)),
        ({"straight_reach_floor": 1.0, "straight_arrival_credit": 0.5}, set(STRAIGHT_TURN_BACKS)),
        # the joint-space ramp takes 20329888 (and 20332570) where each axis'
        # own stop ends before the desired can turn back: on the path with either setting
        ({"straight_reach_floor": 1.0, "rest_stop_share": 1.0}, {20291378, 20327864}),
        (
            {"straight_reach_floor": 1.0, "straight_arrival_credit": 0.5, "rest_stop_share": 1.0},
            {20291378, 20327864},
        ),
    ],
)
def test_a_path_straight_at_the_trigger_keeps_its_own_reach_floor_and_credit(straight, off_path):
    off = set()
    # (measured without the joint-space ramp where the desired comes to rest, but where given,
    # and without stage 3b, which keeps all four on the path with any of these: the test below)
    with tuned(**{**CREDIT, "rest_stop_share": 0.0, "recoverable": False, **straight}):
        for seed in STRAIGHT_TURN_BACKS:
            outcome = run_case(draw_case(seed, "full"))
            assert outcome.kind == "clean" and outcome.failures.keys() <= {"clean_stop"}, seed
            if outcome.status != "stopped" or outcome.left_path:
                assert outcome.left_path, (seed, outcome.status)
                off.add(seed)
    assert off == off_path


@pytest.mark.parametrize(
    "straight",
    [
        {},
        {"straight_reach_floor": 1.0},
        {"straight_reach_floor": 1.0, "straight_arrival_credit": 0.5},
    ],
)
def test_stage_3b_keeps_the_straight_turn_backs_on_the_path_whatever_the_reserve(straight):
    # (20327864 still rebounds at standstill with these settings, on the path)
    with tuned(**{**CREDIT, "rest_stop_share": 0.0, **straight}):
        for seed in STRAIGHT_TURN_BACKS:
            outcome = run_case(draw_case(seed, "full"))
            assert outcome.kind == "clean" and outcome.limits_ok, seed
            assert outcome.status == "stopped" and not outcome.left_path, seed
            assert outcome.failures.keys() <= {"clean_stop"}, seed
