"""Replay every fuzz regression file in tests/regressions/ (see benchmarks/fuzz/regressions.py).

A file without ``known_failure`` must pass every invariant. A file with one records a failure
that is known and reported: it must still fail exactly the recorded invariants, so that a fix
makes this test fail and asks for the reason to be removed (the case then guards the fix).
"""

import pytest
from benchmarks.fuzz.regressions import REGRESSIONS_DIR, load_regressions, replay

REGRESSIONS = load_regressions()


def test_regression_files_are_found():
    assert REGRESSIONS_DIR.is_dir()
    assert REGRESSIONS, "no regression files"


@pytest.mark.parametrize("regression", REGRESSIONS, ids=lambda r: r.path.stem)
def test_regression(regression):
    ok, message, _ = replay(regression)
    assert ok, message
