"""The fuzz sweep in CI: 2,000 short cases, determinism, the generator, and planted bugs.

The full sweep is a benchmark (``make fuzz N=...``, described in docs/fuzz.md); here
it runs on short programs so that 2,000 cases take a few seconds. A case that fails must be
recorded in tests/regressions/ with a ``known_failure`` reason (and reported); any other failure
fails this test.
"""

import dataclasses

import numpy as np
import pytest
from benchmarks.fuzz.cases import PROFILES, CaseParams, build_case, draw_case
from benchmarks.fuzz.invariants import run_case
from benchmarks.fuzz.regressions import load_regressions, regression_name
from benchmarks.fuzz.reproduce import reproducer
from benchmarks.fuzz.sweep import run_sweep

import pathstop
import pathstop.simulate as simulate_module
from pathstop import StepStatus, StopperState

CI_SEED = 1
CI_CASES = 2000


# The regression files whose failure is accepted as known. A new entry is a reviewed change of
# this list, never a re-recording of the files alone: the list may only shrink by itself.
KNOWN_FAILURES = frozenset(
    {
        "fuzz-d2-full-20252531-ali-paper.json",
        "fuzz-d2-full-20253050-ali.json",
        "fuzz-d2-full-20253604-ali-paper.json",
        "fuzz-d2-full-20255763-ali-paper.json",
        "fuzz-d2-full-20257766-ali.json",
        "fuzz-d2-full-20263061-ali-paper.json",
        "fuzz-d2-full-20264910-ali-paper.json",
        "fuzz-d2-full-20286100-ali.json",
        "fuzz-d2-full-20348048-ali.json",
        "fuzz-d2-full-30094504-ali.json",
        "fuzz-d2-full-30098117-ali.json",
        "fuzz-d2-full-40067959-ali.json",
    }
)


def test_known_failures_are_only_those_reviewed_in_this_list():
    recorded = {r.path.name for r in load_regressions() if r.known_failure is not None}
    assert recorded <= KNOWN_FAILURES, sorted(recorded - KNOWN_FAILURES)
    for regression in load_regressions():
        if regression.known_failure is not None:
            assert regression.known_failure.strip(), regression.path.name


def test_ci_sweep_fails_only_where_a_known_failure_is_recorded():
    summary = run_sweep(CI_SEED, CI_CASES, profile="short")
    assert summary.cases == CI_CASES
    assert sum(g.cases for g in summary.groups.values()) == CI_CASES
    known = {r.path.name: r for r in load_regressions()}
    unexpected = []
    for outcome in summary.failing:
        regression = known.get(regression_name(outcome.seed, "short", outcome.method))
        if (
            regression is None
            or regression.known_failure is None
            or set(regression.failures) != set(outcome.failures)
        ):
            unexpected.append((outcome.seed, outcome.method, outcome.kind, outcome.failures))
    assert not unexpected, unexpected
    # every method and kind of case is exercised
    for method in ("ali", "ali-paper", "dpi"):
        for kind, least in (("clean", 100), ("cut", 50), ("history", 3), ("faults", 100)):
            assert summary.groups[(method, kind)].cases >= least, (method, kind)


def test_same_seed_and_count_give_the_same_summary_bits():
    first = run_sweep(CI_SEED, 50, profile="short")
    second = run_sweep(CI_SEED, 50, profile="short")
    assert first.digest == second.digest
    assert first.to_json() == second.to_json()
    parallel = run_sweep(CI_SEED, 50, profile="short", workers=2)
    assert parallel.to_json() == first.to_json()
    other = run_sweep(CI_SEED + 1, 50, profile="short")
    assert other.digest != first.digest


def test_a_case_is_reproducible_alone_and_through_its_json():
    for seed in range(40):
        params = draw_case(seed, "full")
        again = CaseParams.from_json(params.to_json())
        assert again == params
        a, b = build_case(params), build_case(again)
        assert a.q_desired.tobytes() == b.q_desired.tobytes()
        assert a.limits.abar.tobytes() == b.limits.abar.tobytes()
        assert run_case(params).digest == run_case(again).digest


@pytest.mark.parametrize("profile", sorted(PROFILES))
def test_generated_desired_trajectories_are_feasible_and_varied(profile):
    axes, triggers, ratios, usages = set(), set(), [], []
    at_rest = reversing = starts_moving = ends_moving = faults = 0
    for seed in range(300):
        params = draw_case(seed, profile)
        case = build_case(params)
        q = case.q_desired
        n = q.shape[0]
        assert PROFILES[profile].min_samples - 1 <= params.n_base <= PROFILES[profile].max_samples
        report = pathstop.check_limits(q, case.limits, start=case.check_from)
        assert report.ok, seed
        if np.any(q != q[0]):
            assert 0.3 - 1e-9 <= case.desired_usage <= 0.95 + 1e-9, seed
        assert 1 <= case.trigger <= n - 1
        axes.add(params.n_axes)
        triggers.add(
            case.trigger if case.trigger <= 3 else "last" if case.trigger == n - 1 else "mid"
        )
        ratios += list(case.limits.abar / case.limits.jbar)
        usages.append(case.desired_usage)
        v = np.diff(q, axis=0)
        at_rest += int(np.any(np.all(v == 0.0, axis=0)))
        reversing += int(np.any(np.any(v > 0, axis=0) & np.any(v < 0, axis=0)))
        starts_moving += params.starts_moving
        ends_moving += params.ends_moving
        faults += bool(params.invalid or params.corrections)
    assert axes == set(range(1, 13))
    assert {1, 2, 3, "last", "mid"} <= triggers
    assert 1.0 - 1e-9 <= min(ratios) and max(ratios) <= 30.0 + 1e-9
    assert min(ratios) < 1.5 and max(ratios) > 20.0
    assert min(usages) < 0.35 and max(usages) > 0.9
    for count in (at_rest, reversing, starts_moving, ends_moving, faults):
        assert 30 <= count <= 270


# ----------------------------------------------------------------------------------------------
# the checks catch planted bugs (a check that cannot fail proves nothing)


def _cases(predicate, count, profile="short"):
    found = []
    seed = 0
    while len(found) < count:
        params = draw_case(seed, profile)
        if predicate(params, build_case(params)):
            found.append(params)
        seed += 1
    return found


def _moving_stop(params, case):
    """A plain case whose stop moves for a few steps (something for a bug to break)."""
    if not case.plain:
        return False
    result = pathstop.simulate_stop(case.q_desired, case.trigger, case.limits, method=params.method)
    return result.stop_steps >= 4 and bool(np.any(result.q[case.trigger] != result.q[-1]))


class NanStopper(pathstop.Stopper):
    def update(self, q_d_k):
        out = super().update(q_d_k)
        if self.state is StopperState.BRAKING and self.last_step.k % 3 == 0:
            out[0] = np.nan
        return out


class DriftingStopper(pathstop.Stopper):
    def update(self, q_d_k):
        out = super().update(q_d_k)
        if self.state is StopperState.STOPPED:
            out = out + 1e-12 * (1 + self.last_step.k % 2)
        return out


class BackwardsStopper(pathstop.Stopper):
    @property
    def last_step(self):
        info = super().last_step
        if info is not None and info.status is StepStatus.BRAKING:
            return info._replace(s=info.s - 0.75 * (info.k % 2))
        return info


class KickingStopper(pathstop.Stopper):
    def update(self, q_d_k):
        before = self.state
        out = super().update(q_d_k)
        first_braking_step = before is StopperState.FOLLOWING and self.state is not before
        return out + 3.0 * self.limits.abar if first_braking_step else out


class EagerStopper(pathstop.Stopper):
    def update(self, q_d_k):
        out = super().update(q_d_k)
        return out + 1e-15 * (1.0 + np.abs(out)) if self.state is StopperState.FOLLOWING else out


class SilentStopper(pathstop.Stopper):
    @property
    def last_step(self):
        info = super().last_step
        if info is not None and info.status is StepStatus.INVALID_SAMPLE:
            return info._replace(status=StepStatus.BRAKING)
        return info


class LaxStopper(pathstop.Stopper):
    def revise_path(self, start_index, samples):
        try:
            super().revise_path(start_index, samples)
        except pathstop.InvalidInputError:
            pass


class ForgetfulStopper(pathstop.Stopper):
    def reset(self):
        self.resets = getattr(self, "resets", -1) + 1
        super().reset()

    def update(self, q_d_k):
        return super().update(q_d_k) + 1e-9 * self.resets


def _peeking_simulate(q_desired, trigger, limits, **options):
    result = pathstop.simulate_stop(q_desired, trigger, limits, **options)
    q = np.array(result.q)
    q[trigger:] += 1e-9 * np.asarray(q_desired)[-1]
    return dataclasses.replace(result, q=q)


def _invalid_while_following(params, case):
    return any(x.index < case.trigger for x in params.invalid)


def _bad_revision_while_braking(params, case):
    """A bad revise_path call is tried while braking (at trigger + after, 0 < after < stop)."""
    if any(x.index < case.trigger for x in params.invalid):
        return False  # the stop started earlier
    stop_steps = run_case(params).stop_steps
    return any(x.bad and 0 < x.after < stop_steps for x in params.corrections)


@pytest.mark.parametrize(
    ("stopper_class", "invariant", "predicate", "offline_too"),
    [
        (NanStopper, "finite", _moving_stop, False),
        (DriftingStopper, "standstill", lambda p, c: c.plain, False),
        (
            BackwardsStopper,
            "monotone_s",
            lambda p, c: p.method != "dpi" and _moving_stop(p, c),
            False,
        ),
        (NanStopper, "online_offline", _moving_stop, False),
        (EagerStopper, "follows", lambda p, c: c.trigger > 2, False),
        (KickingStopper, "clean_stop", lambda p, c: c.clean and p.method == "ali", True),
        (
            KickingStopper,
            "honest_status",
            lambda p, c: p.method == "ali" and _moving_stop(p, c),
            True,
        ),
        (SilentStopper, "faults_reported", _invalid_while_following, False),
        (LaxStopper, "bad_input_rejected", _bad_revision_while_braking, False),
        (ForgetfulStopper, "reset_replay", lambda p, c: not c.plain, False),
    ],
)
def test_a_planted_bug_is_caught(monkeypatch, stopper_class, invariant, predicate, offline_too):
    cases = _cases(predicate, 8)
    # the real stopper keeps the invariant on these cases
    for params in cases:
        assert invariant not in run_case(params).failures
    if offline_too:
        monkeypatch.setattr(simulate_module, "Stopper", stopper_class)
    caught = [invariant in run_case(p, stopper_class=stopper_class).failures for p in cases]
    assert sum(caught) >= 6, caught


def test_a_peeking_offline_run_is_caught():
    cases = _cases(_moving_stop, 8)
    caught = [
        "causal" in run_case(p, simulate=_peeking_simulate).failures
        and "online_offline" in run_case(p, simulate=_peeking_simulate).failures
        for p in cases
    ]
    assert sum(caught) >= 4, caught


def test_a_path_end_that_is_not_reported_is_caught(monkeypatch):
    class EndlessStopper(pathstop.Stopper):
        @property
        def last_step(self):
            info = super().last_step
            if info is not None and info.status is StepStatus.PATH_END:
                return info._replace(status=StepStatus.BRAKING)
            return info

    def ends_beyond(params, case):
        if not case.plain:
            return False
        result = pathstop.simulate_stop(
            case.q_desired, case.trigger, case.limits, method=params.method
        )
        return result.status is pathstop.StopStatus.PATH_END

    cases = _cases(ends_beyond, 4)
    for params in cases:
        assert "faults_reported" not in run_case(params).failures
    monkeypatch.setattr(simulate_module, "Stopper", EndlessStopper)
    for params in cases:
        outcome = run_case(params, stopper_class=EndlessStopper)
        assert "faults_reported" in outcome.failures, outcome.failures


def test_reproducers_give_what_the_fuzz_run_gave(capsys):
    known = {r.path.name: r for r in load_regressions()}
    params = known["fuzz-d2-short-1688-ali.json"].params  # an ali failure when written
    namespace = {}
    exec(reproducer(build_case(params)), namespace)
    assert namespace["result"].status.value == run_case(params).status
    revised = 0
    for params in _cases(lambda p, c: bool(p.corrections) and p.method != "dpi", 12):
        source = reproducer(build_case(params))
        assert "WARNING" not in source  # the replay gave the fuzz run's bits
        namespace = {}
        exec(source, namespace)
        assert namespace["commands"]
        revised += "revise_path" in source
    assert revised >= 3
