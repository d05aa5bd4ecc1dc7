import json
import math
from importlib import resources

import numpy as np
import pytest

import pathstop
from pathstop.input_files import FileFormatError, read_limits, read_program

BUNDLED = resources.files("pathstop") / "data" / "kuka_kr16_2.json"


def write(tmp_path, name, text):
    path = tmp_path / name
    path.write_text(text)
    return path


# ---------------------------------------------------------------------------------------------
# programs


def test_csv_with_header_and_time_column(tmp_path):
    path = write(tmp_path, "p.csv", "time [s],A1,A2\n0.0,0.1,0.2\n0.004,0.15,0.25\n0.008,0.2,0.3\n")
    program = read_program(path)
    assert program.q.tolist() == [[0.1, 0.2], [0.15, 0.25], [0.2, 0.3]]
    assert program.time.tolist() == [0.0, 0.004, 0.008]
    assert program.cycle_time == pytest.approx(0.004)
    assert program.axis_names == ("A1", "A2")


def test_csv_without_header_comments_semicolons_and_units(tmp_path):
    plain = read_program(write(tmp_path, "a.csv", "# a comment\n\n1,2\n3,4\n"))
    assert plain.q.tolist() == [[1.0, 2.0], [3.0, 4.0]] and plain.time is None
    semi = read_program(write(tmp_path, "b.csv", "1;2\n3;4\n"))
    assert semi.q.tolist() == [[1.0, 2.0], [3.0, 4.0]]
    units = read_program(
        write(tmp_path, "c.csv", "t (ms),A1 [deg],A2 [rad],X [mm]\n0,90,1,5\n4,180,2,10\n")
    )
    assert units.cycle_time == pytest.approx(0.004)
    assert units.q[1].tolist() == [math.pi, 2.0, 0.01]
    degrees = read_program(write(tmp_path, "d.csv", "90,180\n0,45\n"), degrees=True)
    assert degrees.q[0].tolist() == [math.pi / 2, math.pi]


def test_time_column_flag_without_header(tmp_path):
    program = read_program(write(tmp_path, "p.csv", "0,1\n0.001,2\n0.002,3\n"), time_column=True)
    assert program.q[:, 0].tolist() == [1.0, 2.0, 3.0]
    assert program.cycle_time == pytest.approx(0.001)


@pytest.mark.parametrize(
    ("text", "line", "column", "message"),
    [
        ("A1,A2\n0.1,0.2\n0.3,x7\n", 3, 5, "cannot read 'x7' as a number"),
        ("0.1,0.2\n0.3,0.4,0.5\n", 2, None, "has 3 cells, expected 2"),
        ("0.1,0.2\n0.3,nan\n", 2, 5, "'nan' is not finite"),
        ("t,A1\n0,1\n0.004,2\n0.0081,3\n0.012,4\n", 4, 1, "time step"),
        ("A1 [furlong],A2\n1,2\n3,4\n", 1, 1, "unknown unit 'furlong'"),
        ("A1,A2\n", 1, None, "has a header but no data rows"),
        ("t,A1\n0,1\n0,1\n", 3, 1, "the time column must increase"),
    ],
)
def test_bad_csv_names_file_line_and_column(tmp_path, text, line, column, message):
    path = write(tmp_path, "bad.csv", text)
    with pytest.raises(FileFormatError, match=message) as info:
        read_program(path)
    assert (info.value.line, info.value.column) == (line, column)
    assert str(info.value).startswith(f"{path}:{line}" + (f":{column}:" if column else ":"))
    assert isinstance(info.value, pathstop.InvalidInputError)


def test_empty_and_one_row_csv(tmp_path):
    with pytest.raises(FileFormatError, match="holds no data rows"):
        read_program(write(tmp_path, "e.csv", "# nothing\n"))
    with pytest.raises(FileFormatError, match="at least 2 rows"):
        read_program(write(tmp_path, "o.csv", "1,2\n"))
    with pytest.raises(FileFormatError, match="cannot read the file"):
        read_program(tmp_path / "missing.csv")


def test_npy_programs(tmp_path):
    q = np.arange(12.0).reshape(6, 2)
    np.save(tmp_path / "p.npy", q)
    assert np.array_equal(read_program(tmp_path / "p.npy").q, q)
    bad = q.copy()
    bad[4, 1] = np.inf
    np.save(tmp_path / "bad.npy", bad)
    with pytest.raises(FileFormatError, match="row 4, column 1") as info:
        read_program(tmp_path / "bad.npy")
    assert (info.value.line, info.value.column) == (5, 2)
    np.save(tmp_path / "cube.npy", np.zeros((2, 2, 2)))
    with pytest.raises(FileFormatError, match="2-D numeric array"):
        read_program(tmp_path / "cube.npy")


# ---------------------------------------------------------------------------------------------
# limits

PROJECT_FORM = {
    "units": {"acceleration": "rad/s^2", "jerk": "rad/s^3", "time": "s"},
    "max_acceleration": [5.0, 6.0],
    "max_jerk": [50.0, 60.0],
    "cycle_time": 0.004,
}


def test_project_form_json_and_yaml(tmp_path):
    limits = read_limits(write(tmp_path, "l.json", json.dumps(PROJECT_FORM)))
    assert limits.max_acceleration.tolist() == [5.0, 6.0]
    assert limits.max_jerk.tolist() == [50.0, 60.0]
    assert limits.cycle_time == 0.004
    yaml_text = (
        "units: {acceleration: deg/s^2, jerk: deg/s³, time: ms}\n"
        "max_acceleration: [180, 90]\nmax_jerk: [1800, 900]\ncycle_time: 4\n"
    )
    from_yaml = read_limits(write(tmp_path, "l.yaml", yaml_text))
    assert from_yaml.max_acceleration.tolist() == [math.pi, math.pi / 2]
    assert from_yaml.max_jerk.tolist() == [10 * math.pi, 5 * math.pi]
    assert from_yaml.cycle_time == pytest.approx(0.004)


def test_bundled_robot_form():
    data = json.loads(BUNDLED.read_text())
    with resources.as_file(BUNDLED) as path:
        limits = read_limits(path)
    assert limits.max_acceleration.tolist() == data["acceleration_and_jerk"]["max_acceleration"]
    assert limits.max_jerk.tolist() == data["acceleration_and_jerk"]["max_jerk"]
    assert limits.cycle_time == data["sample_time"]


def test_cycle_time_from_the_program_or_in_conflict(tmp_path):
    without = {k: v for k, v in PROJECT_FORM.items() if k != "cycle_time"}
    path = write(tmp_path, "l.json", json.dumps(without))
    assert read_limits(path, cycle_time=0.001).cycle_time == 0.001
    with pytest.raises(FileFormatError, match="states no 'cycle_time'"):
        read_limits(path)
    with pytest.raises(FileFormatError, match="program's time column has a cycle time"):
        read_limits(write(tmp_path, "m.json", json.dumps(PROJECT_FORM)), cycle_time=0.001)


def test_malformed_json_and_yaml_give_line_and_column(tmp_path):
    path = write(
        tmp_path, "l.json", '{\n  "units": {"acceleration": "rad/s^2",\n  "max_jerk": [1, 2,]\n}'
    )
    with pytest.raises(FileFormatError) as info:
        read_limits(path)
    try:
        json.loads(path.read_text())
    except json.JSONDecodeError as error:
        expected = (error.lineno, error.colno)
    assert (info.value.line, info.value.column) == expected
    assert str(info.value).startswith(f"{path}:{expected[0]}:{expected[1]}: invalid JSON")
    path = write(tmp_path, "l.yaml", "units:\n  acceleration: rad/s^2\nmax_jerk: [1, 2\n")
    with pytest.raises(FileFormatError, match="invalid YAML") as info:
        read_limits(path)
    assert info.value.line is not None and info.value.column is not None


@pytest.mark.parametrize(
    ("change", "key", "message"),
    [
        ({"units": None}, "units", "needs a 'units' mapping"),
        ({"units": {"acceleration": "rad/s^2", "jerk": "rad/s^3"}}, "units", "units.time"),
        (
            {"units": {"acceleration": "g", "jerk": "rad/s^3", "time": "s"}},
            "acceleration",
            "unknown unit 'g'",
        ),
        (
            {"max_jerk": [50.0, -1.0]},
            "max_jerk",
            "max_jerk of axis A2 must be a positive number, got -1.0",
        ),
        ({"max_jerk": [50.0, "fast"]}, "max_jerk", "max_jerk of axis A2 must be a number"),
        ({"max_jerk": [50.0]}, "max_jerk", "max_jerk has 1 entries but max_acceleration has 2"),
        ({"max_acceleration": None}, "max_acceleration", "'max_acceleration' is missing"),
        ({"cycle_time": -0.004}, "cycle_time", "cycle_time must be a positive number"),
    ],
)
def test_schema_errors_point_at_the_key(tmp_path, change, key, message):
    data = {**PROJECT_FORM, **change}
    data = {k: v for k, v in data.items() if v is not None}
    text = json.dumps(data, indent=2)
    path = write(tmp_path, "l.json", text)
    with pytest.raises(FileFormatError, match=message) as info:
        read_limits(path)
    lines = text.splitlines()
    if key in text:
        expected_line = next(i for i, line in enumerate(lines, 1) if f'"{key}"' in line)
        assert info.value.line == expected_line
        assert lines[expected_line - 1][info.value.column - 1 :].startswith(f'"{key}"')


def test_top_level_must_be_a_mapping(tmp_path):
    with pytest.raises(FileFormatError, match="must hold a mapping"):
        read_limits(write(tmp_path, "l.json", "[1, 2]"))
