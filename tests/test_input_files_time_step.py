"""An uneven time column is reported at the step that is off: its line and its value.

In every file below two neighbouring steps are off in opposite directions (0.125 s and 0.375 s
around a cycle of 0.25 s, so the mean stays 0.25 s), and the first of them must be the one named:
a message naming its neighbour, or the row before, points the user at a correct line.
"""

import re

import numpy as np
import pytest

from pathstop.input_files import FileFormatError, read_program


def _step_message(value, cycle_time):
    return re.compile(
        rf"time step {re.escape(value)} s differs from the cycle time {re.escape(cycle_time)} s "
        r"\(the median step\): a program needs one row per control cycle"
    )


@pytest.mark.parametrize(
    ("text", "time_column", "line", "value"),
    [
        pytest.param(
            "t,A1\n0,1\n0.25,2\n0.5,3\n0.625,4\n1.0,5\n",
            None,
            5,  # the row of t = 0.625, where the 0.125 s step ends
            "0.125",
            id="header",
        ),
        pytest.param(
            "# a comment\nt,A1\n0,1\n\n0.25,2\n# another\n0.5,3\n0.625,4\n1.0,5\n",
            None,
            8,  # comment and blank lines counted
            "0.125",
            id="comments-and-blank-lines",
        ),
        pytest.param(
            "0,1\n0.25,2\n0.5,3\n0.875,4\n1.0,5\n",
            True,
            4,  # the row of t = 0.875
            "0.375",
            id="no-header",
        ),
        pytest.param(
            "t,A1\n0,1\n0.375,2\n0.5,3\n0.75,4\n1.0,5\n",
            None,
            3,  # the very first step
            "0.375",
            id="first-step",
        ),
        pytest.param(
            "t,A1\n0,1\n0.25,2\n0.5,3\n0.75,4\n1.125,5\n1.25,6\n",
            None,
            6,  # the next to last step
            "0.375",
            id="late-step",
        ),
    ],
)
def test_uneven_time_step_names_its_line_and_value(tmp_path, text, time_column, line, value):
    path = tmp_path / "uneven.csv"
    path.write_text(text)
    with pytest.raises(FileFormatError) as info:
        read_program(path, time_column=time_column)
    assert (info.value.line, info.value.column) == (line, 1)
    message = str(info.value)
    assert message.startswith(f"{path}:{line}:1: ")
    assert _step_message(value, "0.25").search(message), message


def test_uneven_time_step_in_npy_names_its_row_and_value(tmp_path):
    # rows are numbered from 1 like lines; steps 0.25, 0.25, 0.375, 0.125
    array = np.array([[0.0, 1.0], [0.25, 2.0], [0.5, 3.0], [0.875, 4.0], [1.0, 5.0]])
    np.save(tmp_path / "uneven.npy", array)
    with pytest.raises(FileFormatError) as info:
        read_program(tmp_path / "uneven.npy", time_column=True)
    assert (info.value.line, info.value.column) == (4, 1)
    assert _step_message("0.375", "0.25").search(str(info.value)), str(info.value)


def test_a_dropped_sample_is_named_where_it_is(tmp_path):
    # one step of 2 s among steps of 1 s moves the mean to 1.25 s: measured against the mean,
    # every step would be off and the first one named; against the median only the dropped one
    path = tmp_path / "dropped.csv"
    path.write_text("t,A1\n0,0\n1,1\n2,2\n3,3\n5,4\n")
    with pytest.raises(FileFormatError) as info:
        read_program(path)
    assert (info.value.line, info.value.column) == (6, 1)
    assert _step_message("2.0", "1.0").search(str(info.value)), str(info.value)


def test_even_time_steps_within_the_tolerance_are_accepted(tmp_path):
    # 0.25 s +- 0.02 %, inside the 0.1 % tolerance on the spacing
    path = tmp_path / "even.csv"
    path.write_text("t,A1\n0,1\n0.25005,2\n0.5,3\n0.74995,4\n1.0,5\n")
    program = read_program(path)
    assert program.cycle_time == 0.25
    assert program.q[:, 0].tolist() == [1.0, 2.0, 3.0, 4.0, 5.0]
