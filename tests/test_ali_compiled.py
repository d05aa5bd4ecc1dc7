"""The compiled "ali" (pathstop._ali_c) against the Python reference Ali, bit for bit.

Every comparison runs both implementations side by side through pathstop.Stopper: a
method object that steps the Python Ali and the compiled AliCompiled on the same inputs,
checks that the two StepOutcome are identical (bits of every command and of s, the active
constraint, iterations, feasible, on_path) and hands the Python outcome on. Registered as
"ali", it runs under the corpus stops, the fuzz harness (faults, sensor corrections) and a few
of the existing ali tests, which so also keep checking the Python reference while the suite
otherwise runs the compiled "ali".
"""

import contextlib
import copy
import dataclasses
import math
import os
import pickle
import struct
import subprocess
import sys
from unittest.mock import patch

import numpy as np
import pytest
from benchmarks.bench_stop_map import kr16_limits, ptp_program
from benchmarks.fuzz.cases import build_case, draw_case
from benchmarks.fuzz.invariants import run_built
from hypothesis import given
from hypothesis import strategies as st

import pathstop
import pathstop.curve
import pathstop.methods.ali.compiled as ali_compiled
from ali_tuning import make, tuned
from pathstop import corpus, final_stop
from pathstop.methods import METHODS
from pathstop.methods.ali import Ali, AliOptions
from pathstop.methods.ali.tuning import TUNING
from pathstop.methods.axis_stop import axis_stop_velocities
from pathstop.methods.base import BrakingMethod, StepOutcome
from pathstop.path import DesiredPath
from pathstop.status import ActiveConstraint

_ali_c = pytest.importorskip(
    "pathstop._ali_c",
    reason="the C extension pathstop._ali_c is not built (no C compiler at install time?): "
    "only the Python reference Ali is available",
)
AliCompiled = ali_compiled.AliCompiled

WIDE_SEARCH_STOP = "spline/1705479427/slowing-down@776"


def bits(x):
    return struct.pack("<d", x)


def outcome_difference(expected, got):
    """Why two StepOutcome differ ("" if identical to the bit)."""
    if type(got) is not StepOutcome:
        return f"type {type(got).__name__}"
    if len(got.q) != len(expected.q) or [bits(x) for x in got.q] != [bits(x) for x in expected.q]:
        return f"q {got.q!r} vs {expected.q!r}"
    if type(got.s) is not float or bits(got.s) != bits(expected.s):
        return f"s {got.s!r} vs {expected.s!r}"
    if got.active != expected.active or type(got.active) is not type(expected.active):
        return f"active {got.active!r} vs {expected.active!r}"
    for field in ("iterations", "feasible", "on_path"):
        a, b = getattr(got, field), getattr(expected, field)
        if a != b or type(a) is not type(b):
            return f"{field} {a!r} vs {b!r}"
    return ""


class Lockstep(BrakingMethod):
    """The Python Ali and the compiled one on the same inputs; returns the Python outcome."""

    name = "ali"
    own_final_stop = True
    steps = 0
    mismatches: list[str] = []

    def __init__(self, options=None, tuning=TUNING):
        self.reference = Ali(options, tuning)
        self.compiled = AliCompiled(options, tuning)
        assert self.compiled.compiled

    def reset(self):
        self.reference.reset()
        self.compiled.reset()

    def before_revision(self, path):
        self.reference.before_revision(path)
        self.compiled.before_revision(path)

    def start_from(self, s1, s2, s3):
        self.reference.start_from(s1, s2, s3)
        self.compiled.start_from(s1, s2, s3)

    def step(self, path, q1, v1, a1, s_prev, limits):
        try:
            expected = self.reference.step(path, q1, v1, a1, s_prev, limits)
        except Exception as error:
            with pytest.raises(type(error)):
                self.compiled.step(path, q1, v1, a1, s_prev, limits)
            raise
        got = self.compiled.step(path, q1, v1, a1, s_prev, limits)
        Lockstep.steps += 1
        why = outcome_difference(expected, got)
        if why:
            Lockstep.mismatches.append(f"step k={path.newest}: {why}")
        return expected


@contextlib.contextmanager
def registered(cls):
    old = METHODS["ali"]
    METHODS["ali"] = cls
    try:
        yield
    finally:
        METHODS["ali"] = old


def changed(changes):
    """``tuned(**changes)``, or nothing at all for no changes."""
    return tuned(**changes) if changes else contextlib.nullcontext()


@pytest.fixture
def lockstep():
    Lockstep.steps = 0
    Lockstep.mismatches = []
    with registered(Lockstep):
        yield Lockstep
    assert Lockstep.mismatches == []


def test_ali_is_the_compiled_class_unless_pure_python_is_asked_for():
    assert ali_compiled.COMPILED_AVAILABLE
    assert pathstop.methods.ALI_COMPILED is (not ali_compiled.PURE_PYTHON)
    expected = AliCompiled if pathstop.methods.ALI_COMPILED else Ali
    assert METHODS["ali"] is expected
    method = AliCompiled()
    assert method.compiled and method.name == "ali" and method.own_final_stop
    assert isinstance(method, BrakingMethod)
    code = "import pathstop.methods as m; print(m.ALI_COMPILED, m.METHODS['ali'].__name__)"
    for value, shown in (("1", "False Ali"), ("0", "True AliCompiled")):
        env = {**os.environ, "PATHSTOP_PURE_PYTHON": value}
        out = subprocess.run(
            [sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True
        )
        assert out.stdout.strip() == shown


# ------------------------------------------------------------------------------------------------
# the helpers on their own


def random_path(rng, n_axes, n_samples, offset=0, revision=0):
    path = DesiredPath(n_axes)
    path.offset = offset
    path.revision = revision
    steps = rng.normal(0.0, 1e-3, (n_samples, n_axes)) * rng.uniform(0, 3, n_axes)
    path.samples = (np.cumsum(steps, axis=0) + rng.normal(0, 1, n_axes)).tolist()
    return path


def test_segments_are_those_of_curve_py_to_the_bit():
    rng = np.random.default_rng(11)
    for trial in range(200):
        n = int(rng.integers(1, 8))
        offset = int(rng.integers(0, 4)) * int(rng.integers(0, 50))
        path = random_path(rng, n, int(rng.integers(2, 12)), offset)
        # every segment whose samples exist, including the ones at the start whose backward
        # differences reach before sample 0 or (Python list indexing) wrap around
        for m in range(offset - 2, path.newest + 1):
            try:
                expected = pathstop.curve.segment(path, m)
            except IndexError:
                with pytest.raises(IndexError):
                    _ali_c.segment(path, m)
                continue
            got = _ali_c.segment(path, m)
            assert [[bits(x) for x in c] for c in got] == [
                [bits(x) for x in c] for c in expected
            ], (trial, m)


finite = st.floats(-1e6, 1e6, allow_nan=False, allow_infinity=False)
positive = st.floats(1e-12, 1e6, allow_nan=False, allow_infinity=False)


@given(finite, finite, positive, positive)
def test_reduced_acceleration_limit_to_the_bit(v, a, abar, jbar):
    assert bits(_ali_c.reduced_acceleration_limit(v, a, abar, jbar)) == bits(
        final_stop.reduced_acceleration_limit(v, a, abar, jbar)
    )


def test_reduced_acceleration_limit_at_extremes_and_errors():
    # ratios of 1e18 and more take Python's own integers (kappa beyond 64 bits; from about
    # 1e30 on the rounded root of (7)); errors are Python's
    for v, a, abar, jbar in [
        (1e10, 0.0, 1.0, 1e-12),
        (3.0, 2.0, 1.0, 1e-38),
        (3.0, 2.0, 1e20, 1e-38),
        (0.0, 0.0, 1.0, 1.0),
        (-2.5, -1.0, 1.0, 0.5),
        (1e300, 0.0, 1e300, 1e-300),
        (1.0, 0.0, 1e300, 1e-50),
    ]:
        try:
            expected = final_stop.reduced_acceleration_limit(v, a, abar, jbar)
        except (OverflowError, ValueError, ZeroDivisionError) as error:
            with pytest.raises(type(error)):
                _ali_c.reduced_acceleration_limit(v, a, abar, jbar)
        else:
            assert bits(_ali_c.reduced_acceleration_limit(v, a, abar, jbar)) == bits(expected)
    for args in [(1.0, 0.0, 1.0, 0.0), (math.nan, 0.0, 1.0, 1.0), (math.inf, 0.0, 1.0, 1.0)]:
        for function in (final_stop.reduced_acceleration_limit, _ali_c.reduced_acceleration_limit):
            with pytest.raises((ZeroDivisionError, ValueError, OverflowError)):
                function(*args)


@given(
    st.lists(st.tuples(finite, finite, positive, positive), min_size=1, max_size=7),
)
def test_axis_stop_velocities_to_the_bit(rows):
    v1, a1, acc, jerk = (list(column) for column in zip(*rows))
    # the fallback's premise, |a1| <= acc + jerk (beyond acc: the clamp brings it back)
    a1 = [max(min(a, limit + j), -limit - j) for a, limit, j in zip(a1, acc, jerk)]
    expected = axis_stop_velocities(v1, a1, acc, jerk)
    assert [bits(x) for x in _ali_c.axis_stop_velocities(v1, a1, acc, jerk)] == [
        bits(x) for x in expected
    ]


# ------------------------------------------------------------------------------------------------
# the stopper's diagnostics of every step: desired_ratio and path_distance


def call_both(python, compiled, *args):
    """Both results, or the same exception type from both."""
    try:
        expected = python(*args)
    except (IndexError, ValueError, TypeError, ZeroDivisionError) as error:
        with pytest.raises(type(error)):
            compiled(*args)
        return None, None
    return expected, compiled(*args)


def diagnostics_path(rng, n_axes, n_samples):
    """Samples of a desired path: a smooth walk, some repeats (zero-length segments)."""
    steps = rng.normal(0.0, 10.0 ** rng.uniform(-6, -1), (n_samples, n_axes))
    steps[rng.random(n_samples) < 0.15] = 0.0
    return (np.cumsum(steps, axis=0) + rng.normal(0, 1, n_axes)).tolist()


@pytest.mark.parametrize("n_axes", [1, 2, 6, 12])
def test_desired_ratio_is_that_of_the_stopper_to_the_bit(n_axes):
    rng = np.random.default_rng(100 + n_axes)
    for trial in range(1500):
        samples = diagnostics_path(rng, n_axes, int(rng.integers(1, 9)))  # 1-3: repeats
        abar = rng.uniform(1e-9, 1e-2, n_axes).tolist()
        jbar = rng.uniform(1e-12, 1e-3, n_axes).tolist()
        vbar = None if trial % 2 else rng.uniform(1e-6, 1e-1, n_axes).tolist()
        expected, got = call_both(
            pathstop.stopper.desired_ratio, _ali_c.desired_ratio, samples, abar, jbar, vbar
        )
        assert type(got) is float and bits(got) == bits(expected), trial


@pytest.mark.parametrize("n_axes", [1, 2, 6, 12])
def test_desired_shares_are_those_of_the_stopper_to_the_bit(n_axes):
    rng = np.random.default_rng(200 + n_axes)
    for trial in range(1500):
        samples = diagnostics_path(rng, n_axes, int(rng.integers(1, 9)))
        abar = rng.uniform(1e-9, 1e-2, n_axes).tolist()
        jbar = rng.uniform(1e-12, 1e-3, n_axes).tolist()
        expected, got = call_both(
            pathstop.stopper.desired_shares, _ali_c.desired_shares, samples, abar, jbar
        )
        assert type(got) is tuple and [bits(x) for x in got] == [bits(x) for x in expected]
        # the larger share is desired_ratio's without velocities, the jerk share at most it
        assert bits(got[0]) == bits(pathstop.stopper.desired_ratio(samples, abar, jbar, None))
        assert got[1] <= got[0], trial


def test_desired_ratio_edge_inputs():
    one = [[0.5]]
    for samples, abar, jbar, vbar in [
        ([], [1.0], [1.0], None),  # IndexError in both
        (one, [1.0], [1.0], None),
        (one, [1.0], [1.0], [1.0]),
        ([[0.0], [1e-3]], [1e-6], [1e-9], [1e-4]),
        ([[0.0, 1.0], [1e-3, 1.0], [3e-3, 1.0]], [1e-6, 2e-6], [1e-9, 3e-9], None),
        ([[0.0], [1.0]], [0.0], [1.0], None),  # ZeroDivisionError in both
        ([[0.0], [1.0]], [1.0], [1.0], [0.0]),
        ([[0.0], [1.0]], [1.0], [1.0], ["x"]),  # TypeError in both
        ([[0.0, 2.0], [1.0, 3.0]], [1.0], [1.0, 1.0], [1.0, 1.0, 1.0]),  # zip: the shortest
        ([[math.inf], [0.0], [0.0], [0.0]], [1.0], [1.0], None),
        ([[math.nan], [0.0]], [1.0], [1.0], [1.0]),
        ([[1e308], [-1e308], [1e308], [-1e308]], [1e-300], [1e-300], [1e-300]),
        ([(0.0, 1.0), (1e-3, 1.0)], (1e-6, 1e-6), (1e-9, 1e-9), (1e-4, 1e-4)),  # tuples
    ]:
        expected, got = call_both(
            pathstop.stopper.desired_ratio, _ali_c.desired_ratio, samples, abar, jbar, vbar
        )
        assert bits(got) == bits(expected) if expected is not None else got is None


def check_path_distance(*args):
    expected, got = call_both(pathstop.stopper.path_distance, _ali_c.path_distance, *args)
    if expected is not None:
        assert type(got) is tuple and type(got[0]) is float and type(got[1]) is int, args
        assert (bits(got[0]), got[1]) == (bits(expected[0]), expected[1]), args


@pytest.mark.parametrize("n_axes", [1, 2, 6, 12])
def test_path_distance_is_that_of_the_stopper_to_the_bit(n_axes):
    rng = np.random.default_rng(200 + n_axes)
    for trial in range(1500):
        n_samples = int(rng.integers(1, 14))
        samples = diagnostics_path(rng, n_axes, n_samples)
        offset = int(rng.integers(0, 3)) * int(rng.integers(0, 1000))
        # the last sample of the path: the newest, or (an ended path) one before it
        end = offset + n_samples - 1 - int(rng.integers(0, min(n_samples, 4)))
        kind = trial % 4
        if kind == 0:
            s = math.nan  # DPI: no path parameter
        elif kind == 1:
            s = float(offset + rng.integers(0, n_samples + 2))  # at a sample, or past the end
        else:
            s = float(rng.uniform(offset, end + 1.5))
        at = samples[int(rng.integers(0, n_samples))]
        q = (np.array(at) + rng.normal(0, 10.0 ** rng.uniform(-9, -1), n_axes)).tolist()
        if trial % 11 == 0:
            q = list(at)  # on a sample: distance 0
        tolerance = float(10.0 ** rng.uniform(-12, -1))
        near = int(rng.integers(offset - 12, end + 12))
        check_path_distance(q, samples, offset, end, s, tolerance, near)


def test_path_distance_edge_inputs():
    line = [[0.0, 0.0], [1e-3, 0.0], [2e-3, 0.0], [2e-3, 0.0]]
    for q, samples, offset, end, s, tolerance, near in [
        ([1e-3, 1e-5], line, 0, 3, 1.25, 1e-4, 0),  # within the tolerance at s
        ([1e-3, 1e-5], line, 0, 3, 1.25, 1e-9, 0),  # beyond it: the segments around s
        ([5e-3, 0.0], line, 0, 3, 3.0, 1e-9, 0),  # past the end: the last sample
        ([5e-3, 0.0], line, 0, 2, 7.5, 1e-9, 0),  # an ended path, s beyond its end
        ([5e-3, 0.0], line, 10, 13, 12.5, 1e-4, 0),  # an offset
        ([1e-3, 1e-5], line, 0, 3, math.nan, 1e-4, 0),  # DPI
        ([1e-3, 1e-5], line, 0, 3, math.nan, 1e-4, -50),  # DPI, nearest before the window
        ([1e-3, 1e-5], line, 0, 3, math.nan, 1e-4, 99),  # ... and beyond it
        ([2e-3, 1.0], line, 0, 3, 2.5, 1e-4, 0),  # a zero-length last segment
        ([0.0], [[0.0]], 0, 0, 0.0, 1e-4, 0),  # one sample, one axis
        ([0.0], [[0.0]], 0, 0, math.nan, 1e-4, 0),
        ([1.0, 2.0, 3.0], line, 0, 3, 1.5, 1e-4, 0),  # ValueError in both (math.dist)
        ([1.0, 2.0], line, 0, 3, 9.0, 1e-4, 0),  # IndexError in both
        ([1.0, 2.0], [], 0, -1, math.nan, 1e-4, 0),
        ([math.inf, 0.0], line, 0, 3, 1.5, 1e-4, 0),
        ([math.nan, 0.0], line, 0, 3, math.nan, 1e-4, 0),
        ((1e-3, 1e-5), [tuple(x) for x in line], 0, 3, 1.5, 1e-9, 0),  # tuples
    ]:
        check_path_distance(q, samples, offset, end, s, tolerance, near)


def test_an_extension_without_the_diagnostics_leaves_them_in_python():
    # an extension built from an older source: the stopper imports and runs the Python ones
    code = (
        "import importlib, sys, types\n"
        "import pathstop._ali_c as real, pathstop.stopper as st\n"
        "old = types.ModuleType('pathstop._ali_c')\n"
        "old.AliCore = real.AliCore\n"
        "sys.modules['pathstop._ali_c'] = old\n"
        "st = importlib.reload(st)\n"
        "print(st.COMPILED_STEP, st._desired_ratio is st.desired_ratio,\n"
        "      st._path_distance is st.path_distance, st._plain_sample is st._no_plain_sample)\n"
    )
    env = {**os.environ, "PATHSTOP_PURE_PYTHON": "0"}
    out = subprocess.run(
        [sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True
    )
    assert out.stdout.split() == ["False", "True", "True", "True"]


def test_plain_sample_is_what_the_stopper_reads_or_none():
    rng = np.random.default_rng(300)
    for n_axes in (1, 6, 12):
        reader = pathstop.Stopper(
            pathstop.Limits.from_per_step([1e-3] * n_axes, [1e-4] * n_axes)
        )._read_sample
        wide = rng.normal(0, 1, (3, 2 * n_axes))
        plain = [
            rng.normal(0, 1, n_axes),
            np.array([-0.0] + [5e-324] * (n_axes - 1)),
            np.array([1.7976931348623157e308] * n_axes),  # finite, the sum overflows
            wide[1, ::2],  # strided
            wide[:, 0][:1].repeat(n_axes),
            np.broadcast_to(np.float64(0.25), (n_axes,)),  # read-only, stride 0
        ]
        for q in plain:
            got = _ali_c.plain_sample(q, n_axes)
            assert type(got) is list and all(type(x) is float for x in got)
            assert [bits(x) for x in got] == [bits(x) for x in reader(q)]
            assert [bits(x) for x in got] == [bits(x) for x in q.tolist()]
        others = [
            np.full(n_axes, np.nan),
            np.concatenate([np.zeros(n_axes - 1), [np.inf]]),
            np.zeros(n_axes + 1),
            np.zeros((1, n_axes)),
            np.zeros(n_axes, np.float32),
            np.zeros(n_axes, ">f8"),
            np.zeros(n_axes, np.int64),
            np.zeros(n_axes).view(np.recarray),  # a subclass
            np.zeros(n_axes).tolist(),
            tuple(np.zeros(n_axes)),
            "x" * n_axes,
            None,
        ]
        for q in others:
            assert _ali_c.plain_sample(q, n_axes) is None, q
    # the stopper reads the rest itself: the same commands and steps either way
    assert pathstop.stopper._plain_sample is (
        _ali_c.plain_sample if pathstop.stopper.COMPILED_STEP else pathstop.stopper._no_plain_sample
    )


@pytest.mark.parametrize("method", ["ali", "ali-paper", "dpi"])
def test_stops_with_the_python_diagnostics_report_the_same_bits(method, monkeypatch):
    # whole stops (corpus, an ended path, invalid and late samples) with the stopper's
    # compiled diagnostics and sample reading and with the Python ones: every command and
    # StepInfo the same, to the bit
    import pathstop.stopper as stopper_module

    assert stopper_module.COMPILED_STEP is (not ali_compiled.PURE_PYTHON)

    def run(case, seed):
        rng = np.random.default_rng(seed)
        stopper = pathstop.Stopper(case.limits, method, path_tolerance=1e-6)
        q = case.q_desired
        infos = []
        for k in range(q.shape[0] + 400):
            if k == case.trigger:
                stopper.trigger()
            if k == case.trigger + 2 and seed % 2:
                stopper.end_path()
            row = q[min(k, q.shape[0] - 1)].copy()
            if k > case.trigger and rng.random() < 0.03:
                row[0] = math.nan
            elif k > case.trigger and rng.random() < 0.03:
                row = q[k - 1].copy()  # a repeat: late while the desired moves
            infos.append((stopper.update(row).tobytes(), stopper.last_step))
            if stopper.state is pathstop.StopperState.STOPPED and k > case.trigger + 3:
                break
        return infos

    def fields(step):
        command, info = step
        return (
            command,
            info.k,
            bits(info.s),
            info.status,
            info.flags,
            bits(info.path_distance),
            bits(info.desired_ratio),
        )

    cases = corpus.generate(30, seed=9)
    with_compiled = [run(case, seed) for seed, case in enumerate(cases)]
    monkeypatch.setattr(stopper_module, "_desired_ratio", stopper_module.desired_ratio)
    monkeypatch.setattr(stopper_module, "_path_distance", stopper_module.path_distance)
    monkeypatch.setattr(stopper_module, "_plain_sample", stopper_module._no_plain_sample)
    with_python = [run(case, seed) for seed, case in enumerate(cases)]
    for seed, (a, b) in enumerate(zip(with_compiled, with_python)):
        assert [fields(x) for x in a] == [fields(x) for x in b], seed
    infos = [info for run_infos in with_python for _, info in run_infos]
    assert any(info.path_distance > 1e-6 for info in infos)  # the segments were searched
    assert any(info.flags & pathstop.StepFlags.PAST_PATH_END for info in infos)
    assert any(info.flags & pathstop.StepFlags.LATE_SAMPLE for info in infos)


# ------------------------------------------------------------------------------------------------
# whole stops, side by side


def test_300_corpus_stops_step_for_step(lockstep):
    cases = corpus.generate(300, seed=5)
    for case in cases:
        with_both = pathstop.simulate_stop(case.q_desired, case.trigger, case.limits, "ali")
        with registered(AliCompiled):
            alone = pathstop.simulate_stop(case.q_desired, case.trigger, case.limits, "ali")
        assert alone.q.tobytes() == with_both.q.tobytes(), case.name
        assert alone.s.tobytes() == with_both.s.tobytes(), case.name
        assert alone.steps == with_both.steps and alone.status is with_both.status, case.name
    assert lockstep.steps > 11_000  # 11,951 steps (lines stop sooner with the joint-space ramp)


@pytest.mark.parametrize(
    ("final_stop", "margin"), [(False, 1e-7), (True, 0.0), (True, 1e-3), (False, 1e-3)]
)
def test_corpus_stops_without_the_final_stop_and_with_other_margins(final_stop, margin, lockstep):
    for case in corpus.generate(40, seed=6):
        pathstop.simulate_stop(
            case.q_desired, case.trigger, case.limits, "ali", final_stop=final_stop, margin=margin
        )
    assert lockstep.steps > 1500


FUZZ_BASE_SEED = 20_000


@pytest.mark.parametrize(
    ("profile", "first", "n_cases", "least_steps"),
    # 1,100 short cases in four blocks (so that parallel test workers share them), 100 full ones;
    # the last two short blocks run with `make fuzz` (marker "sweep"), to keep `make test` short
    [("short", 0, 275, 4_000), ("short", 275, 275, 4_000)]
    + [pytest.param("short", 275 * block, 275, 4_000, marks=pytest.mark.sweep) for block in (2, 3)]
    + [("full", 0, 100, 4_500)],
)
def test_fuzz_cases_with_faults_and_corrections_step_for_step(
    profile, first, n_cases, least_steps, lockstep
):
    kinds, corrections = fuzz_cases_step_for_step(profile, first, n_cases)
    assert kinds >= {"clean", "cut", "faults"}
    assert corrections >= n_cases // 7
    assert lockstep.steps > least_steps


def fuzz_cases_step_for_step(profile, first, n_cases, **changes):
    """The kinds of the fuzz cases run and how many had corrections.

    The fuzz harness's cases (short programs), every one with "ali" (with ``changes`` of its
    options and tuning): invalid samples, sensor corrections through revise_path, cut programs,
    infeasible histories; each run online (and offline, causality, reset replay for the plain
    ones) with both side by side, then with the compiled class alone, whose digest of commands,
    s and statuses must match.
    """
    kinds, corrections = set(), 0
    for seed in range(FUZZ_BASE_SEED + first, FUZZ_BASE_SEED + first + n_cases):
        params = dataclasses.replace(draw_case(seed, profile), method="ali")
        case = build_case(params)
        with changed(changes):
            with_both = run_built(case)
        with registered(AliCompiled), changed(changes):
            alone = run_built(case)
        assert alone.digest == with_both.digest and alone.digest, seed
        assert alone.failures == with_both.failures, seed
        assert "no_exception" not in with_both.failures, (seed, with_both.failures)
        kinds.add(with_both.kind)
        corrections += bool(params.corrections)
    return kinds, corrections


# ------------------------------------------------------------------------------------------------
# corrections, joins and the per-axis fallback: existing tests, again with both side by side


def test_revise_path_tests_step_for_step(lockstep):
    import test_revise_path as t

    corrections = [p.values[0] for p in t.test_small_corrections_are_followed.pytestmark[0].args[1]]
    for correction in corrections:
        t.test_small_corrections_are_followed("ali", correction)
    for jump in (1e-3, 1e-2):
        for start_after in (1, 10):
            t.test_a_jump_too_large_to_follow_keeps_the_limits_and_is_reported(jump, start_after)
    assert lockstep.steps > 500


def test_axis_stop_tests_step_for_step(lockstep):
    import test_axis_stop as t

    t.test_ali_leaves_an_infeasible_path_rather_than_a_limit()
    t.test_noise_larger_than_the_limits_in_a_correction_keeps_the_limits()
    assert lockstep.steps > 100


def test_ali_tests_step_for_step(lockstep):
    import test_ali as t
    from trajectories import blended_corner, corner_limits

    corner = blended_corner(speed=0.004, blend_steps=125, n_samples=500), corner_limits()
    t.test_robust_ali_stays_within_limits_on_the_path_and_stops(corner)
    t.test_stop_time_on_straight_lines_against_the_per_axis_bound()
    assert lockstep.steps > 1000


def test_many_corrections_while_braking_step_for_step(lockstep):
    # repeated revisions, some during a join, some of the samples the join blends from
    rng = np.random.default_rng(4)
    for trial in range(12):
        n = int(rng.integers(1, 7))
        k = np.arange(700, dtype=float)
        direction = rng.uniform(-1, 1, n)
        q = np.outer(0.004 * k, direction) + 0.01 * np.sin(np.outer(k / 60.0, 1 + np.arange(n)))
        limits = pathstop.Limits([5.0] * n, [50.0] * n, cycle_time=0.004)
        stopper = pathstop.Stopper(limits)
        stopper.follow(q[:300])
        stopper.trigger()
        corrected = q.copy()
        for k in range(300, 700):
            if rng.uniform() < 0.15 and stopper.state is pathstop.StopperState.BRAKING:
                start = math.floor(stopper.s) + int(rng.integers(1, 3))
                if start <= k - 1:
                    size = rng.choice([1e-7, 1e-5, 1e-3])
                    corrected[start:] += rng.normal(0.0, size, (700 - start, n))
                    stopper.revise_path(start, corrected[start:k])
            stopper.update(corrected[k])
            if stopper.state is pathstop.StopperState.STOPPED:
                break
        assert stopper.state is pathstop.StopperState.STOPPED, trial
    assert lockstep.steps > 500


def test_a_stopper_reused_across_stops_and_resets(lockstep):
    q = np.outer(0.003 * np.arange(900), [1.0, -0.5, 0.25])
    stopper = pathstop.Stopper(pathstop.Limits([4.0] * 3, [40.0] * 3, cycle_time=0.004))
    for trigger in (100, 400, 700):
        stopper.reset()
        stopper.follow(q[:trigger])
        stopper.trigger()
        for row in q[trigger:]:
            stopper.update(row)
            if stopper.state is pathstop.StopperState.STOPPED:
                break
        assert stopper.state is pathstop.StopperState.STOPPED
    assert lockstep.steps > 100


def test_stops_from_changes_of_speed_step_for_step(lockstep):
    rng = np.random.default_rng(4)
    for case in corpus.generate(30, seed=4):
        n = case.q_desired.shape[0]
        t = int(rng.integers(1, n))
        events = [(t, float(rng.uniform(0.1, 0.9))), (t + int(rng.integers(5, 80)), 0.0)]
        events.append((events[-1][0] + 40, 1.0))
        events.append((events[-1][0] + int(rng.integers(5, 80)), 0.0))
        pathstop.simulate_speed(case.q_desired, events, case.limits, extra_steps=2000)
    assert lockstep.steps > 300


# ------------------------------------------------------------------------------------------------
# the tunables of Ali, and a replaced reference function


@pytest.mark.parametrize(
    "changes",
    [
        {"plan_jerk_factors": ()},
        {"newton_steps": 0, "search_points": 0},
        {"final_share": 1.0, "capacity_window": 5},
        {"reach_margin": 1.0},
        {"replan_every": 2, "geometry_fractions": (0.25, 1.0), "join_share": 0.5},
        {"replan_every": 3},
        {"arrival_credit": 0.5, "reach_floor": 1.0},
        {"beyond_reserve": 1.0, "rescue_points": 3},
        {"beyond_reserve": float("inf"), "rescue_points": 0},
        {"straight_tolerance": -1.0},
        {"straight_tolerance": 1e-3, "final_share": 0.8},
        {"joint_newton_steps": 0},
        {"joint_newton_steps": 3, "straight_tolerance": 1e-6},
        {"rest_margin": 0.0},
        {"rest_margin": 4.0, "joint_newton_steps": 2},
        {"plan_factors_skipped": 0},
        {"plan_factors_skipped": 9, "plan_jerk_factors": (2.0, 1.0)},
        {"line_share": 0.0},
        {"line_share": 1.0, "line_newton_steps": 0, "line_alignment": 1e-3},
        {"viable_depth": 1, "rescue_halvings": 0},
        {"viable_depth": 3, "rescue_halvings": 12, "rescue_points": 5},
        {"viable_margin": 0.0},
        {"viable_margin": 0.2, "viable_depth": 1},
        {"wide_search": False},
        {"cubic_depth": 2},
        {"cubic_depth": 5, "viable_depth": 1},
        {"arrival_credit": 0.5, "straight_reach_floor": 1.0, "straight_arrival_credit": 0.25},
        {"line_samples_after": 1, "line_stop_at_rest": False},
        {"line_samples_after": 3, "rest_line_share": 0.5, "rest_margin": 4.0},
        {"joint_final_share": 0.9},
        {"rest_stop_share": 0.0, "rest_stop_recheck": False},
        {"rest_stop_share": 0.5, "rest_margin": 4.0, "rest_newton_steps": 1},
        {"rest_onset_ramp": False},
    ],
    ids=lambda changes: ",".join(changes),
)
def test_tunables_of_ali_apply_to_the_compiled_class(changes, lockstep):
    assert make(AliCompiled, **changes).compiled
    with tuned(**changes):
        for case in corpus.generate(30, seed=2):
            pathstop.simulate_stop(case.q_desired, case.trigger, case.limits, "ali")
    assert lockstep.steps > 1000


@pytest.mark.parametrize(
    "changes",
    [
        {"line_alignment": 1e-6},
        {"line_share": 0.9, "line_newton_steps": 1},
        {"line_samples_after": 1, "line_share": 0.9999, "line_stop_at_rest": False},
        {"rest_line_share": 0.99, "rest_margin": 4.0},
        # the joint-space ramp where the desired comes to rest, from the first and a later step
        {"rest_margin": 4.0},
        {"rest_stop_share": 2.0, "rest_margin": 4.0, "rest_newton_steps": 0},
        {"rest_stop_recheck": False, "rest_margin": 4.0, "rest_newton_steps": 9},
        # ... and its onset steps before that
        {"rest_onset_ramp": False, "rest_margin": 4.0},
        {"rest_stop_recheck": False, "rest_margin": 4.0, "joint_final_share": 0.9},
        # the feasible range of the joint-space ramp linearised again, or not
        {"joint_range_newton_steps": 0},
        {"joint_range_newton_steps": 1, "joint_newton_steps": 0},
        # the joint-space ramp's share on a line, 0.99 or another
        {"joint_straight_share": 0.99},
        {"joint_straight_share": 0.999, "rest_margin": 0.0},
    ],
)
def test_the_exact_line_stop_step_for_step(changes, lockstep):
    assert make(AliCompiled, **changes).compiled
    with tuned(**changes):
        for case in corpus.straight_lines(40, seed=4):
            pathstop.simulate_stop(case.q_desired, case.trigger, case.limits, "ali")
    assert lockstep.steps > 1000


@pytest.mark.parametrize("share", [TUNING.joint_straight_share, 0.999, 0.99])
def test_a_line_that_bends_ahead_of_the_joint_space_ramp_step_for_step(share, lockstep):
    # stop-map stops whose line bends into a blend while the ramp eases off: from the bend on
    # joint_final_share (765), or the straight share kept where the ramp eases off faster (762)
    limits = kr16_limits()
    program = ptp_program(10001, limits)
    with tuned(joint_straight_share=share):
        for trigger in (762, 764, 765):
            pathstop.simulate_stop(program[: trigger + 400], trigger, limits, "ali")
    assert lockstep.steps > 140


@pytest.mark.parametrize(
    "changes",
    [
        {"viable_depth": 2},
        {"viable_depth": 1},
        {"viable_margin": 0.0},
        # fewer halvings than the points' spacing asks for: every point, no halving
        {"rescue_halvings": 0, "rescue_points": 3},
        # the arrival credit, checked on both extrapolations
        {"arrival_credit": 0.5, "reach_floor": 1.0, "viable_depth": 4, "cubic_depth": 1},
    ],
)
def test_the_rescue_in_a_narrow_corridor_step_for_step(changes, lockstep):
    # stop-map stops that need the two-step check and the halvings of the rescue (and, with
    # the arrival credit, both extrapolations: 4229, 7620)
    limits = kr16_limits()
    program = ptp_program(10001, limits)
    with tuned(**changes):
        for trigger in (226, 408, 1381, 1382, 1526, 4065, 4229, 7620):
            pathstop.simulate_stop(program[: trigger + 400], trigger, limits, "ali")
    assert lockstep.steps > 150


@pytest.mark.parametrize("wide_search", [True, False])
def test_the_wide_search_step_for_step(wide_search, lockstep):
    # a corpus stop (seed 1) whose only steps within the limits lie well ahead of the plan
    case = next(c for c in corpus.spline_cases(1705479427) if c.name == WIDE_SEARCH_STOP)
    with tuned(wide_search=wide_search, arrival_credit=0.5, reach_floor=1.0):
        pathstop.simulate_stop(case.q_desired, case.trigger, case.limits, "ali")
    assert lockstep.steps >= 4


def test_a_check_deeper_than_the_core_takes_runs_the_python_reference():
    depth = ali_compiled.MAX_VIABLE_DEPTH
    with pytest.raises(pathstop.InvalidInputError, match="viable_depth"):
        AliOptions(viable_depth=depth + 1)
    case = corpus.generate(4, seed=3)[1]
    with tuned(cubic_depth=depth + 1):
        assert not make(AliCompiled, cubic_depth=depth + 1).compiled
        with registered(AliCompiled):
            deep = pathstop.simulate_stop(case.q_desired, case.trigger, case.limits, "ali")
        with registered(Ali):
            reference = pathstop.simulate_stop(case.q_desired, case.trigger, case.limits, "ali")
    assert deep.q.tobytes() == reference.q.tobytes()
    arguments = ali_compiled._core_arguments(AliOptions(viable_depth=depth), TUNING)
    assert arguments is not None
    _ali_c.AliCore(**arguments)  # the deepest it takes
    with pytest.raises(ValueError, match="viable_depth"):
        _ali_c.AliCore(**{**arguments, "viable_depth": depth + 1})
    with pytest.raises(ValueError, match="viable_cubic_depth"):
        _ali_c.AliCore(**{**arguments, "viable_cubic_depth": depth + 1})


def test_a_replaced_reference_function_runs_the_python_reference():
    def straight(path, m):
        p0, p1 = path.sample(m), path.sample(m + 1)
        zero = [0.0] * len(p0)
        return (p0, [b - a for a, b in zip(p0, p1)], zero, zero, zero, zero)

    case = corpus.generate(4, seed=3)[1]
    with registered(AliCompiled):
        normal = pathstop.simulate_stop(case.q_desired, case.trigger, case.limits, "ali")
        with patch.object(pathstop.curve, "segment", straight):
            assert not AliCompiled().compiled
            patched = pathstop.simulate_stop(case.q_desired, case.trigger, case.limits, "ali")
            with registered(Ali):
                reference = pathstop.simulate_stop(case.q_desired, case.trigger, case.limits, "ali")
        assert AliCompiled().compiled
    assert patched.q.tobytes() == reference.q.tobytes()
    assert patched.q.tobytes() != normal.q.tobytes()
    assert not make(AliCompiled, capacity_window=0).compiled  # a value the C port does not take


def test_outcomes_are_step_outcomes_with_active_constraints():
    q = np.outer(0.004 * np.arange(400), [1.0, 0.5])
    stopper = pathstop.Stopper(pathstop.Limits([5.0, 5.0], [50.0, 50.0], cycle_time=0.004))
    method = AliCompiled()
    stopper._method = method
    stopper.follow(q[:200])
    stopper.trigger()
    for row in q[200:230]:
        stopper.update(row)
        info = stopper.last_step
        assert info.active is None or type(info.active) is ActiveConstraint
    path = stopper.path
    limits = stopper._static_limits
    out = method.step(
        path=path, q1=[0.0, 0.0], v1=[0.0, 0.0], a1=[0.0, 0.0], s_prev=stopper.s, limits=limits
    )
    assert type(out) is StepOutcome
    with pytest.raises(TypeError):
        method.step(path, [0.0, 0.0], [0.0, 0.0], [0.0, 0.0], stopper.s)
    with pytest.raises(ValueError, match="n_axes"):
        method.step(path, [0.0], [0.0, 0.0], [0.0, 0.0], stopper.s, limits)


# ------------------------------------------------------------------------------------------------
# copies


def _continue_after(cls, case, split, how, correct, options=None):
    """Commands and s of a stop whose stopper is replaced by ``how(stopper)`` at ``split``."""
    with registered(cls):
        stopper = pathstop.Stopper(case.limits, options=options)
        rows = list(case.q_desired) + [case.q_desired[-1]] * 3000
        stopper.follow(case.q_desired[: case.trigger])
        stopper.trigger()
        out = []
        for k in range(case.trigger, len(rows)):
            if k == split:
                start = math.floor(stopper.s) + 1
                if correct and start <= k - 1:  # a revision just before: the join's state too
                    stopper.revise_path(start, np.array(rows[start:k]) + 1e-4)
                stopper = how(stopper)
            out.append(stopper.update(rows[k]).tobytes() + bits(stopper.s))
            if stopper.state is pathstop.StopperState.STOPPED:
                break
        return out


@pytest.mark.parametrize(
    "how",
    [copy.deepcopy, copy.copy, lambda stopper: pickle.loads(pickle.dumps(stopper))],
    ids=["deepcopy", "copy", "pickle"],
)
def test_a_copied_stopper_continues_as_the_python_one_does(how):
    for case in corpus.generate(12, seed=9):
        for split, correct in ((case.trigger + 3, False), (case.trigger + 8, True)):
            expected = _continue_after(Ali, case, split, lambda stopper: stopper, correct)
            assert _continue_after(AliCompiled, case, split, how, correct) == expected, case.name


def test_a_copied_stopper_keeps_whether_its_line_bent_ahead():
    # stop-map trigger 765: its line bends ahead of the joint-space ramp at step 21
    limits = kr16_limits()
    rows = ptp_program(10001, limits)[:1200]
    trigger = 765
    with registered(AliCompiled):
        stopper = pathstop.Stopper(limits)
        stopper.follow(rows[:trigger])
        stopper.trigger()
        for k in range(trigger, trigger + 30):
            stopper.update(rows[k])
        state = stopper._method.__getstate__()
        assert state[1][-1] == 1  # bent_ahead, the last of the core's state
        again = pickle.loads(pickle.dumps(stopper))
        assert again._method.__getstate__() == state
        for k in range(trigger + 30, trigger + 60):
            assert again.update(rows[k]).tobytes() == stopper.update(rows[k]).tobytes()


def test_step_from_history_is_step_with_the_velocity_and_acceleration_of_the_commands():
    case = corpus.generate(4, seed=9)[1]
    limits = pathstop.Stopper(case.limits, method="ali")._static_limits
    q = [list(map(float, row)) for row in case.q_desired]
    path = DesiredPath(len(q[0]))
    for row in q[: case.trigger + 1]:
        path.append(row)
    q1, q2, q3 = q[case.trigger - 1], q[case.trigger - 2], q[case.trigger - 3]
    v1 = [a - b for a, b in zip(q1, q2)]
    a1 = [a - b for a, b in zip(v1, [b - c for b, c in zip(q2, q3)])]
    s_prev = float(case.trigger - 1)
    expected = AliCompiled().step(path, q1, v1, a1, s_prev, limits)
    got = AliCompiled().step_from_history(path, q1, q2, q3, s_prev, limits)
    assert outcome_difference(expected, got) == ""
    reference = Ali().step_from_history(path, q1, q2, q3, s_prev, limits)
    assert outcome_difference(reference, got) == ""
    with pytest.raises(TypeError, match=r"step_from_history\(\) missing argument 'q3'"):
        AliCompiled().step_from_history(path, q1, q2)


def test_soft_jerk_line_stops_step_for_step(lockstep):
    # (10) eased with the whole jerk, in the exact line stop and the joint-space ramp
    from test_ali_soft_jerk import soft_jerk_line

    q, limits, ramp = soft_jerk_line(100, 3)
    for trigger in (ramp + 10, ramp + 150):
        pathstop.simulate_stop(q, trigger, limits, "ali")
    assert lockstep.steps > 300


# ------------------------------------------------------------------------------------------------
# stage 3b: braking no harder than a state that can be held or eased off (program_share)


@pytest.mark.parametrize("share", [0.9, 0.6])
def test_program_share_corpus_stops_step_for_step(share, lockstep):
    options = AliOptions(program_share=share)
    assert AliCompiled(options).compiled
    cut = 0
    for case in corpus.generate(30, seed=5):
        stop = (case.q_desired, case.trigger, case.limits, "ali")
        with_both = pathstop.simulate_stop(*stop, options=options)
        with registered(AliCompiled):
            alone = pathstop.simulate_stop(*stop, options=options)
        with registered(AliCompiled), tuned(recoverable=False):
            plain = pathstop.simulate_stop(*stop)
        assert alone.q.tobytes() == with_both.q.tobytes(), case.name
        assert alone.s.tobytes() == with_both.s.tobytes(), case.name
        assert alone.steps == with_both.steps and alone.status is with_both.status, case.name
        cut += alone.q.tobytes() != plain.q.tobytes()
    assert cut > 5  # stops whose braking stage 3b cut
    assert lockstep.steps > 900  # steps compared side by side (953 with 0.9)


@pytest.mark.parametrize(("seed", "share"), [(32, 0.9), (32, 0.6), (1, 0.9), (3, 0.6)])
def test_program_share_on_programs_of_the_physical_space_step_for_step(seed, share, lockstep):
    # chained point-to-point programs at each of their triggers: seed 32 at 458 leaves the path
    # without the option (tests/test_ali_recoverable.py), seed 1 has 11 axes
    pytest.importorskip("ruckig")
    from benchmarks.space.cases import draw_program

    program = draw_program(seed)
    options = AliOptions(program_share=share)
    for trigger in program.triggers:
        pathstop.simulate_stop(program.q_desired, trigger, program.limits, "ali", options=options)
    assert lockstep.steps > 50 * len(program.triggers)


def test_program_share_with_corrections_resets_and_faults_step_for_step(lockstep):
    # the differences of stage 3b are made again for each revision and after a reset
    with tuned(program_share=0.9):
        test_many_corrections_while_braking_step_for_step(lockstep)
        test_a_stopper_reused_across_stops_and_resets(lockstep)
    kinds, corrections = fuzz_cases_step_for_step("short", 0, 150, program_share=0.9)
    assert kinds >= {"clean", "cut", "faults"}
    assert corrections >= 20
    assert lockstep.steps > 3000


@pytest.mark.parametrize(
    "how",
    [copy.deepcopy, lambda stopper: pickle.loads(pickle.dumps(stopper))],
    ids=["deepcopy", "pickle"],
)
def test_a_copied_stopper_with_program_share_continues_as_the_python_one_does(how):
    options = AliOptions(program_share=0.9)
    for case in corpus.generate(12, seed=9):
        for split, correct in ((case.trigger + 3, False), (case.trigger + 8, True)):
            expected = _continue_after(Ali, case, split, lambda stopper: stopper, correct, options)
            got = _continue_after(AliCompiled, case, split, how, correct, options)
            assert got == expected, case.name


def test_a_replaced_stage_3b_function_runs_the_python_reference():
    import pathstop.methods.ali.recoverable as recoverable

    options = AliOptions(program_share=0.9)
    with patch.object(recoverable, "_rests", lambda *args: True):
        assert not AliCompiled(options).compiled
    with patch.object(recoverable.SegmentBounds, "at", lambda *args: ([],) * 6):
        assert not AliCompiled(options).compiled
    assert AliCompiled(options).compiled
