"""benchmarks.onpath_optimum: the on-path stops it finds, and that its independent check bites."""

import json

import numpy as np
import pytest
from benchmarks import onpath_optimum as onpath

import pathstop
from pathstop import corpus

pytest.importorskip("scipy")  # the module imports it where it solves

# Spline 'inside' cases of corpus.generate(5000, seed=0) with a short stop where ali takes longer
# than the per-axis bound: the first is solved at the bound, the second above it.
AT_BOUND = "spline/2312619021/inside@531"
ABOVE_BOUND = "spline/2880430976/inside@455"


def spline_case(name: str) -> corpus.Case:
    seed = int(name.split("/")[1])
    return next(case for case in corpus.spline_cases(seed) if case.name == name)


def ali_stop(case: corpus.Case) -> tuple[int, int, np.ndarray]:
    result = pathstop.simulate_stop(case.q_desired, case.trigger, case.limits, method="ali")
    lb = pathstop.lower_bound_steps(case.q_desired, case.trigger, case.limits)
    t = case.trigger
    s = np.concatenate([np.arange(t, dtype=float), result.s[t : result.stop_index + 1]])
    return lb, result.stop_steps, s


@pytest.fixture(scope="module")
def solved() -> dict[str, tuple[corpus.Case, int, int, onpath.Solution]]:
    out = {}
    for name in (AT_BOUND, ABOVE_BOUND):
        case = spline_case(name)
        lb, ali, ali_s = ali_stop(case)
        assert lb < 15 and ali > lb, f"{name} no longer fits this test: pick another case"
        assert onpath.independent_check(case, ali_s).passes(ali)
        out[name] = (case, lb, ali, onpath.shortest_stop(case, lb, ali, ali_s))
    return out


@pytest.mark.parametrize("name", [AT_BOUND, ABOVE_BOUND])
def test_found_stop_is_between_the_bound_and_ali_and_passes_the_check(solved, name):
    case, lb, ali, found = solved[name]
    assert found.tried  # the search ran
    assert lb <= found.steps <= ali
    check = onpath.independent_check(case, found.s)
    assert check.passes(found.steps)
    assert check.worst_ratio <= 1.0
    assert np.array_equal(found.s[: case.trigger], np.arange(case.trigger))
    if name == AT_BOUND:
        assert found.steps == lb < ali


@pytest.mark.parametrize("name", [AT_BOUND, ABOVE_BOUND])
def test_check_rejects_the_stop_with_one_step_left_out(solved, name):
    # Leaving out one braking step compresses the stop into K - 1 steps: still monotone and at
    # rest exactly K - 1 steps after the trigger, so only the limits can reject it. At the bound
    # no stop of K - 1 steps exists at all.
    case, lb, ali, found = solved[name]
    k = found.steps
    shorter = np.delete(found.s, case.trigger + k // 2)
    check = onpath.independent_check(case, shorter)
    assert check.monotone and check.standstill_steps == k - 1
    assert not check.ok and not check.strict and check.worst_ratio > 1.0
    assert not check.passes(k - 1)


def test_check_rejects_a_stop_that_is_not_at_rest_where_reported(solved):
    case, lb, ali, found = solved[AT_BOUND]
    assert not onpath.independent_check(case, found.s).passes(found.steps - 1)
    assert not onpath.independent_check(case, found.s).passes(found.steps + 1)


def test_causal_stop_never_runs_ahead_of_the_desired_timing(solved):
    case, lb, ali, _ = solved[AT_BOUND]
    _, _, ali_s = ali_stop(case)
    found = onpath.shortest_stop(case, lb, ali, ali_s, causal=True)
    check = onpath.independent_check(case, found.s)
    assert check.passes(found.steps) and not check.ahead
    assert np.all(found.s <= np.arange(found.s.size))


def test_command_line_writes_the_report(tmp_path):
    out, js = tmp_path / "onpath.md", tmp_path / "onpath.json"
    assert onpath.main(["--cases", "40", "--out", str(out), "--json", str(js)]) == 0
    text = out.read_text()
    assert "| spline inside |" in text and "best = ali, an upper bound" in text
    data = json.loads(js.read_text())
    assert len(data["cases"]) == 32 and [row["set"] for row in data["summary"]] == list(onpath.SETS)
    for record in data["cases"]:
        assert record["lb"] <= record["best"] <= record["ali"]
        assert record["lb"] <= record["best_causal"] <= record["ali"]
