"""The stress corpus: deterministic, valid desired trajectories, and 300+ stops on it."""

import math

import numpy as np
import pytest
from benchmarks.evaluate import curve_chord_gap, desired_path

import pathstop
from pathstop import corpus

N_STOPS = 300


@pytest.fixture(scope="module")
def cases():
    return corpus.generate(N_STOPS, seed=0)


def hold(q):
    return np.vstack([q, q[-1:], q[-1:], q[-1:]])


def test_deterministic_for_a_seed_and_different_for_another():
    first = corpus.generate(40, seed=3)
    again = corpus.generate(40, seed=3)
    other = corpus.generate(40, seed=4)
    assert [c.name for c in first] == [c.name for c in again]
    for a, b in zip(first, again):
        assert a.trigger == b.trigger
        np.testing.assert_array_equal(a.q_desired, b.q_desired)
        np.testing.assert_array_equal(a.limits.max_jerk, b.limits.max_jerk)
    assert [c.name for c in first] != [c.name for c in other]


def test_a_case_is_rebuilt_from_its_own_seed(cases):
    builders = {
        "corner": corpus.corner_cases,
        "spline": corpus.spline_cases,
        "line": corpus.line_cases,
        "reversal": corpus.reversal_cases,
    }
    for family in corpus.FAMILIES:
        case = next(c for c in cases if c.family == family)
        rebuilt = {c.name: c for c in builders[family](case.seed)}
        np.testing.assert_array_equal(rebuilt[case.name].q_desired, case.q_desired)


def test_sizes_and_family_shares(cases):
    assert len(cases) == N_STOPS
    counts = {f: sum(1 for c in cases if c.family == f) for f in corpus.FAMILIES}
    for family, weight in corpus.FAMILY_WEIGHTS.items():
        assert abs(counts[family] - weight * N_STOPS) <= 1
    assert len({c.name for c in cases}) == N_STOPS
    assert {c.family for c in corpus.straight_lines(10)} == {"line"}
    assert "line" not in {c.family for c in corpus.curved(30)}
    assert corpus.generate(0) == []


def test_every_desired_trajectory_satisfies_its_limits_including_the_final_hold():
    for case in corpus.generate(1200, seed=1):
        report = pathstop.check_limits(hold(case.q_desired), case.limits)
        assert report.ok, (case.name, report.worst_ratio)
        assert report.worst_ratio <= corpus.MAX_LIMIT_USE * (1 + 1e-9)
        assert 3 <= case.trigger <= case.q_desired.shape[0] - 2
        ratio = float(np.max(case.limits.abar / case.limits.jbar))
        assert 2.0 <= ratio <= 20.0
        assert not case.q_desired.flags.writeable


def test_trigger_phases_cover_what_the_issue_asks_for(cases):
    phases = {(c.family, c.parameters["phase"]) for c in cases}
    for family in corpus.FAMILIES:
        assert (family, "start+3") in phases
    for phase in ("before-blend", "blend-entry", "blend-middle", "blend-exit", "after-blend"):
        assert ("corner", phase) in phases
    for phase in ("just-before-reversal", "in-reversal", "after-reversal"):
        assert ("reversal", phase) in phases
    low_speed = {p for f, p in phases if p in ("speeding-up", "slowing-down")}
    assert low_speed == {"speeding-up", "slowing-down"}
    assert {c.n_axes for c in cases if c.family == "corner"} == {2, 3, 6}


def test_corners_turn_by_their_angle(cases):
    for case in (c for c in cases if c.family == "corner"):
        if case.parameters["phase"] != "blend-middle":
            continue
        v, _, _ = pathstop.backward_differences(case.q_desired)
        blend_start = next(c.trigger for c in cases if c.seed == case.seed and "entry" in c.name)
        exit_trigger = next(
            c.trigger for c in cases if c.seed == case.seed and "after-blend" in c.name
        )
        before = v[3 + (blend_start - 3) // 2]  # on the first line, past the ramp
        after = v[exit_trigger]
        cosine = before @ after / np.linalg.norm(before) / np.linalg.norm(after)
        angle = math.degrees(math.acos(np.clip(cosine, -1.0, 1.0)))
        assert 30.0 <= case.parameters["angle_deg"] <= 150.0
        assert angle == pytest.approx(case.parameters["angle_deg"], abs=0.5), case.name


def test_lines_are_straight_and_frozen_axes_never_move(cases):
    for case in (c for c in cases if c.family == "line"):
        displacement = case.q_desired - case.q_desired[0]
        singular = np.linalg.svd(displacement, compute_uv=False)
        assert singular[1:].max(initial=0.0) <= 1e-9 * singular[0], case.name
        moving = np.any(displacement != 0.0, axis=0)
        assert moving.sum() == case.n_axes - case.parameters["frozen_axes"]


def test_reversals_reverse_axis_0_and_never_move_the_last_axis(cases):
    for case in (c for c in cases if c.family == "reversal"):
        q = case.q_desired
        assert np.all(q[:, -1] == q[0, -1])
        v, _, _ = pathstop.backward_differences(q)
        assert v[:, 0].max() > 0.0 > v[:, 0].min()


def test_splines_use_the_chosen_fraction_on_every_axis(cases):
    for case in (c for c in cases if c.family == "spline"):
        _, a, j = pathstop.backward_differences(hold(case.q_desired))
        use = np.maximum(
            np.abs(a).max(axis=0) / case.limits.abar, np.abs(j).max(axis=0) / case.limits.jbar
        )
        np.testing.assert_allclose(use, case.parameters["limit_use"], rtol=1e-9)
        assert 0.5 <= case.parameters["limit_use"] <= corpus.MAX_LIMIT_USE


def test_bad_arguments_raise_invalid_input():
    with pytest.raises(pathstop.InvalidInputError, match="family"):
        corpus.generate(5, families=["corners"])
    with pytest.raises(pathstop.InvalidInputError, match="families"):
        corpus.generate(5, families="line")
    with pytest.raises(pathstop.InvalidInputError, match="n_cases"):
        corpus.generate(-1)


# ------------------------------------------------------------------------------------------------
# stops on the corpus (N_STOPS of each method, shared by the tests below)


@pytest.fixture(scope="module")
def ali_results(cases):
    return [pathstop.simulate_stop(c.q_desired, c.trigger, c.limits, method="ali") for c in cases]


def test_ali_reaches_standstill_on_its_curve_and_never_beats_the_bound(cases, ali_results):
    # "ali" moves on the causal C2 curve through the samples (pathstop.curve): its distance to
    # the sample polyline is at most how far that curve strays from the chords it traverses
    for case, result in zip(cases, ali_results):
        assert result.status is not pathstop.StopStatus.NOT_STOPPED, case.name
        deviation = pathstop.path_deviation(result.q[case.trigger :], case.q_desired)
        gap = curve_chord_gap(desired_path(case.q_desired), case.trigger - 1, result.s[-1])
        assert deviation.max() <= 1.01 * gap + 1e-12, case.name
        if pathstop.check_limits(result.q, case.limits, start=case.trigger).ok:
            bound = pathstop.lower_bound_steps(case.q_desired, case.trigger, case.limits)
            assert result.stop_steps >= bound, case.name


def test_ali_paper_stays_on_the_sample_polyline(cases):
    for case in cases[::10]:
        result = pathstop.simulate_stop(case.q_desired, case.trigger, case.limits, "ali-paper")
        deviation = pathstop.path_deviation(result.q[case.trigger :], case.q_desired)
        assert deviation.max() <= 1e-9, case.name


def test_ali_stays_within_the_limits_on_300_corpus_stops(cases, ali_results):
    violating = [
        case.name
        for case, result in zip(cases, ali_results)
        if not pathstop.check_limits(result.q, case.limits, start=case.trigger).ok
    ]
    assert violating == []


def test_the_axis_reverses_during_stops_triggered_just_before_the_reversal(cases, ali_results):
    reversed_during_stop = []
    for case, result in zip(cases, ali_results):
        if case.parameters["phase"] != "just-before-reversal":
            continue
        v, _, _ = pathstop.backward_differences(result.q)
        braking = v[case.trigger :, 0]
        reversed_during_stop.append(bool(braking.max() > 0.0 > braking.min()))
    assert len(reversed_during_stop) >= 5
    assert sum(reversed_during_stop) >= 0.8 * len(reversed_during_stop)
