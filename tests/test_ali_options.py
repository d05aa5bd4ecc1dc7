"""AliOptions: the options of ``"ali"``, checked, passed to both implementations and every API."""

from __future__ import annotations

import math
from dataclasses import fields
from unittest.mock import patch

import numpy as np
import pytest

import pathstop
from pathstop import AliOptions, corpus
from pathstop.methods import METHODS
from pathstop.methods.ali import ALI_COMPILED, Ali
from pathstop.methods.ali.tuning import TUNING, Tuning

BAD_VALUES = [
    ("final_share", 0.0),
    ("final_share", 1.5),
    ("final_share", math.nan),
    ("beyond_reserve", -1.0),
    ("arrival_credit", -0.1),
    ("arrival_credit", 1.1),
    ("viable_depth", 0),
    ("viable_depth", 65),
    ("viable_depth", 2.0),
    ("viable_depth", True),
    ("viable_margin", 1.0),
    ("viable_margin", -0.01),
    ("straight_tolerance", math.inf),
    ("straight_tolerance", "1e-9"),
    ("join_share", 0.0),
    ("join_share", 2.0),
    ("program_share", 0.0),
    ("program_share", 1.0),
    ("program_share", math.nan),
    ("program_share", "0.9"),
]


def test_at_most_eight_options_each_documented_with_its_range():
    names = [f.name for f in fields(AliOptions)]
    assert len(names) <= 8
    doc = AliOptions.__doc__ or ""
    for name in names:
        assert f"\n    {name}\n" in doc, name


@pytest.mark.parametrize(("name", "value"), BAD_VALUES)
def test_a_bad_option_names_the_field_and_the_value(name, value):
    with pytest.raises(pathstop.InvalidInputError, match=rf"AliOptions\.{name} .*{value!r}"):
        AliOptions(**{name: value})


def test_edges_of_the_ranges_are_accepted():
    AliOptions(final_share=1.0, beyond_reserve=math.inf, arrival_credit=1.0, viable_depth=64)
    AliOptions(arrival_credit=0.0, viable_depth=1, viable_margin=0.0, straight_tolerance=-1.0)


def test_options_are_frozen():
    options = AliOptions()
    with pytest.raises(AttributeError):
        options.final_share = 0.5  # type: ignore[misc]


def test_the_method_has_no_class_level_tunables():
    # every number the method runs with is an option or a field of the private Tuning
    public = {
        name
        for name, value in vars(Ali).items()
        if not name.startswith("_") and not callable(value) and not isinstance(value, property)
    }
    assert public == {"name", "own_final_stop"}
    assert not set(f.name for f in fields(AliOptions)) & set(f.name for f in fields(Tuning))


def _stops(options, cases):
    return [
        pathstop.simulate_stop(c.q_desired, c.trigger, c.limits, "ali", options=options)
        for c in cases
    ]


def test_an_option_changes_the_stop_alike_in_python_and_compiled():
    cases = corpus.generate(24, seed=6)
    slower = AliOptions(final_share=0.6)
    default = _stops(None, cases)
    changed = _stops(slower, cases)
    assert sum(r.stop_steps for r in changed) > sum(r.stop_steps for r in default)
    assert all(r.check().limits.ok for r in changed)
    assert _stops(AliOptions(), cases)[0].q.tobytes() == default[0].q.tobytes()
    with patch.dict(METHODS, {"ali": Ali}):
        reference = _stops(slower, cases)
    for a, b in zip(changed, reference):
        assert a.q.tobytes() == b.q.tobytes() and a.s.tobytes() == b.s.tobytes()
    if ALI_COMPILED:
        assert pathstop.methods.make_method("ali", slower).compiled  # type: ignore[attr-defined]


def test_the_stream_stopping_at_the_trigger_costs_stop_time_not_limits():
    # arrival_credit 0: nothing is counted on from samples that arrive during the stop
    cases = [c for c in corpus.generate(60, seed=7) if c.family != "line"]
    credited = _stops(None, cases)
    uncredited = _stops(AliOptions(arrival_credit=0.0), cases)
    assert all(r.check().limits.ok for r in uncredited)
    assert sum(r.stop_steps for r in uncredited) >= sum(r.stop_steps for r in credited)


def test_options_reach_the_online_stopper_and_it_equals_the_offline_stop():
    case = corpus.generate(5, seed=8)[2]
    options = AliOptions(viable_depth=8, viable_margin=0.05)
    offline = pathstop.simulate_stop(
        case.q_desired, case.trigger, case.limits, "ali", options=options
    )
    stopper = pathstop.Stopper(case.limits, options=options)
    assert stopper.options is options
    stopper.follow(case.q_desired[: case.trigger - 1])
    rows = []
    for k in range(case.trigger - 1, case.trigger - 1 + offline.q.shape[0] - case.trigger + 1):
        if k == case.trigger:
            stopper.trigger()
        sample = case.q_desired[min(k, case.q_desired.shape[0] - 1)]
        rows.append(stopper.update(sample).copy())
    online = np.array(rows)
    assert online.tobytes() == offline.q[case.trigger - 1 :].tobytes()


def test_options_of_a_stop_map_equal_those_of_each_stop():
    case = corpus.generate(3, seed=9)[0]
    options = AliOptions(final_share=0.7)
    triggers = [case.trigger, case.trigger + 3]
    for workers in (1, 2):
        mapped = pathstop.stop_map(
            case.q_desired, case.limits, triggers, workers=workers, options=options
        )
        assert mapped.options is options or mapped.options == options
        for i, trigger in enumerate(triggers):
            alone = pathstop.simulate_stop(
                case.q_desired, trigger, case.limits, "ali", options=options
            )
            assert mapped.stop_steps[i] == alone.stop_steps


def test_options_for_a_method_that_takes_none_are_refused():
    limits = pathstop.Limits([1.0], [10.0], cycle_time=0.004)
    with pytest.raises(pathstop.InvalidInputError, match="'dpi' takes none"):
        pathstop.Stopper(limits, method="dpi", options=AliOptions())
    with pytest.raises(pathstop.InvalidInputError, match="must be a pathstop.AliOptions"):
        pathstop.Stopper(limits, options={"final_share": 0.5})  # type: ignore[arg-type]
    with pytest.raises(pathstop.InvalidInputError, match="'ali-paper' takes none"):
        pathstop.simulate_stop(np.zeros((5, 1)), 2, limits, "ali-paper", options=AliOptions())


def test_the_private_tuning_is_one_frozen_object():
    assert isinstance(TUNING, Tuning)
    with pytest.raises(AttributeError):
        TUNING.newton_steps = 0  # type: ignore[misc]
