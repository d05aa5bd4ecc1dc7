"""Reading programs (CSV, ``.npy``) and limits (JSON, YAML) with errors that say where.

A malformed file raises :class:`FileFormatError` (an :class:`~pathstop.InvalidInputError`),
whose message starts with ``file:line:column:`` (1-based) and names the field, axis and value.

Program files
    CSV: one row per cycle, one column per axis, comma- or semicolon-separated. An optional
    header row names the columns; a column named ``t`` or ``time`` (any case, optionally with a
    unit such as ``time [s]`` or ``t (ms)``) is the time column. Header units ``[rad]``,
    ``[deg]``, ``[m]`` or ``[mm]`` convert an axis to SI. Lines that are empty or start with
    ``#`` are skipped. ``.npy``: a 2-D numeric array, one row per cycle.
Limits files
    JSON (``.json``) or YAML (``.yaml``, ``.yml``; needs the ``yaml`` extra) in one of two forms,
    with the units always stated::

        {"units": {"acceleration": "rad/s^2", "jerk": "rad/s^3", "time": "s"},
         "max_acceleration": [...], "max_jerk": [...], "cycle_time": 0.004}

    or the bundled robot-data form (``kuka_kr16_2.json``): ``units.angle``, ``units.time``,
    ``acceleration_and_jerk.max_acceleration`` / ``max_jerk`` and ``sample_time``. With a
    robot's joint names (:meth:`pathstop.Limits.for_robot`, ``pathstop map --urdf``),
    ``max_acceleration`` and ``max_jerk`` may instead map joint names to values, in any order::

        "max_acceleration": {"shoulder_pan_joint": 10.0, "shoulder_lift_joint": 8.0, ...}
"""

from __future__ import annotations

import csv
import io
import json
import math
import re
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from pathstop._validation import FloatArray
from pathstop.errors import InvalidInputError, MissingExtraError
from pathstop.limits import Limits

__all__ = [
    "FileFormatError",
    "Program",
    "read_program",
    "read_limits",
    "limits_from_mapping",
    "CYCLE_TIME_TOLERANCE",
]

CYCLE_TIME_TOLERANCE = 1e-3
"""Relative tolerance on the spacing of a time column and on agreeing cycle times."""

_ACCELERATION_UNITS = {"rad/s^2": 1.0, "deg/s^2": math.pi / 180.0, "m/s^2": 1.0, "mm/s^2": 1e-3}
_JERK_UNITS = {"rad/s^3": 1.0, "deg/s^3": math.pi / 180.0, "m/s^3": 1.0, "mm/s^3": 1e-3}
_ANGLE_UNITS = {"rad": 1.0, "deg": math.pi / 180.0, "m": 1.0, "mm": 1e-3}
_TIME_UNITS = {"s": 1.0, "ms": 1e-3}
_HEADER = re.compile(r"^\s*(?P<name>[^\[\(]*?)\s*(?:[\[\(]\s*(?P<unit>[^\]\)]*?)\s*[\]\)])?\s*$")


class FileFormatError(InvalidInputError):
    """A program or limits file is malformed.

    Attributes
    ----------
    file
        The file's name as given.
    line, column
        1-based position of the problem, or ``None`` where it is not known.
    """

    def __init__(self, file: str, line: int | None, column: int | None, message: str) -> None:
        where = file
        if line is not None:
            where += f":{line}"
            if column is not None:
                where += f":{column}"
        super().__init__(f"{where}: {message}")
        self.file = file
        self.line = line
        self.column = column


@dataclass(frozen=True)
class Program:
    """A program read from a file.

    Attributes
    ----------
    q
        Joint positions [rad] (or [m] for linear axes), shape ``(N, n_axes)``.
    time
        The time column [s], shape ``(N,)``, or ``None`` if the file had none.
    cycle_time
        Spacing of the time column [s], or ``None``.
    axis_names
        Column names from the header, or ``A1 .. An``.
    """

    q: FloatArray
    time: FloatArray | None
    cycle_time: float | None
    axis_names: tuple[str, ...]


def _normalise_unit(unit: str) -> str:
    text = unit.strip().lower().replace(" ", "").replace("²", "^2").replace("³", "^3")
    text = text.replace("**", "^").replace("sec", "s")
    return re.sub(r"/s([23])$", r"/s^\1", text)


# ---------------------------------------------------------------------------------------------
# programs


def read_program(
    path: str | Path, time_column: bool | None = None, degrees: bool = False
) -> Program:
    """Read a program from CSV or ``.npy``.

    Parameters
    ----------
    path
        The file; ``.npy`` is read by :func:`numpy.load`, anything else as CSV.
    time_column
        ``None`` (default): a CSV header column named ``t``/``time`` is the time column and a
        ``.npy`` file has none. ``True``: the first column is the time [s] (also without a
        header). ``False``: no time column.
    degrees
        Axis values are in [deg] unless a header unit says otherwise (default [rad]).

    Returns
    -------
    Program
        Positions in [rad] (or [m]).

    Raises
    ------
    FileFormatError
        With file, line and column of the first bad cell or row.
    """
    name = str(path)
    if name.lower().endswith(".npy"):
        return _read_npy(Path(path), name, bool(time_column), degrees)
    try:
        text = Path(path).read_text(encoding="utf-8-sig")
    except OSError as error:
        raise FileFormatError(name, None, None, f"cannot read the file: {error}") from error
    except UnicodeDecodeError as error:
        raise FileFormatError(name, None, None, f"not a UTF-8 text file: {error}") from error
    return _parse_csv(text, name, time_column, degrees)


def _read_npy(path: Path, name: str, time_column: bool, degrees: bool) -> Program:
    try:
        array = np.load(path, allow_pickle=False)
    except (OSError, ValueError) as error:
        raise FileFormatError(name, None, None, f"cannot read a numpy array: {error}") from error
    if array.ndim == 1:
        array = array.reshape(-1, 1)
    if array.ndim != 2 or array.dtype.kind not in "iuf":
        raise FileFormatError(
            name,
            None,
            None,
            f"must hold a 2-D numeric array (one row per cycle), got {array.dtype} "
            f"of shape {array.shape}",
        )
    values = array.astype(np.float64)
    bad = np.argwhere(~np.isfinite(values))
    if bad.size:
        row, col = (int(i) for i in bad[0])
        raise FileFormatError(
            name,
            row + 1,
            col + 1,
            f"value {values[row, col]} is not finite (row {row}, column {col} of the array)",
        )
    names = [f"A{i + 1}" for i in range(values.shape[1] - int(time_column))]
    scale = math.pi / 180.0 if degrees else 1.0
    return _assemble(values, name, time_column, [scale] * len(names), 1.0, names, None)


def _split(text: str) -> tuple[list[tuple[int, list[str]]], str]:
    """Rows with their 1-based line numbers, skipping blank and ``#`` lines; the delimiter."""
    lines = text.splitlines()
    first = next((ln for ln in lines if ln.strip() and not ln.lstrip().startswith("#")), "")
    delimiter = ";" if ";" in first and "," not in first else ","
    rows: list[tuple[int, list[str]]] = []
    for number, line in enumerate(lines, start=1):
        if not line.strip() or line.lstrip().startswith("#"):
            continue
        cells = next(csv.reader(io.StringIO(line), delimiter=delimiter))
        rows.append((number, cells))
    return rows, delimiter


def _is_number(cell: str) -> bool:
    try:
        float(cell)
    except ValueError:
        return False
    return True


def _column_of(line: str, cells: list[str], index: int, delimiter: str) -> int:
    """1-based character column where cell ``index`` starts in ``line``."""
    column = 1
    for cell in cells[:index]:
        column += len(cell) + len(delimiter)
    return column


def _header_unit(
    cell: str, table: dict[str, float], name: str, line: int, column: int
) -> tuple[str, float | None]:
    """Label of a header cell and the SI factor of its unit (``None`` if it states none)."""
    match = _HEADER.match(cell)
    if match is None:
        return cell, None
    unit = match.group("unit")
    if unit is None:
        return match.group("name"), None
    key = _normalise_unit(unit)
    if key not in table:
        raise FileFormatError(
            name,
            line,
            column,
            f"unknown unit {unit!r} in column {cell!r}; available: {', '.join(table)}",
        )
    return match.group("name"), table[key]


def _parse_csv(text: str, name: str, time_column: bool | None, degrees: bool) -> Program:
    rows, delimiter = _split(text)
    if not rows:
        raise FileFormatError(name, None, None, "holds no data rows")
    lines = text.splitlines()
    default_scale = math.pi / 180.0 if degrees else 1.0
    header_line, header = rows[0]
    has_header = not any(_is_number(cell) for cell in header)
    if has_header:
        rows = rows[1:]
        if not rows:
            raise FileFormatError(name, header_line, None, "has a header but no data rows")
    width = len(header) if has_header else len(rows[0][1])
    reference_line = header_line if has_header else rows[0][0]
    time_index: int | None = 0 if time_column else None
    time_scale = 1.0
    labels = [f"column {i + 1}" for i in range(width)]
    scales: list[float | None] = [None] * width
    if has_header:
        for index, cell in enumerate(header):
            column = _column_of(lines[header_line - 1], header, index, delimiter)
            match = _HEADER.match(cell)
            label = match.group("name") if match else cell
            if time_column is None and time_index is None and label.lower() in ("t", "time"):
                time_index = index
            table = _TIME_UNITS if index == time_index else _ANGLE_UNITS
            labels[index], scales[index] = _header_unit(cell, table, name, header_line, column)
        if time_index is not None:
            time_scale = scales[time_index] or 1.0
    values = np.empty((len(rows), width))
    for row_index, (number, cells) in enumerate(rows):
        if len(cells) != width:
            raise FileFormatError(
                name,
                number,
                None,
                f"has {len(cells)} cells, expected {width} (as in line {reference_line})",
            )
        for index, cell in enumerate(cells):
            try:
                value = float(cell)
            except ValueError:
                column = _column_of(lines[number - 1], cells, index, delimiter)
                raise FileFormatError(
                    name, number, column, f"cannot read {cell.strip()!r} as a number"
                ) from None
            if not math.isfinite(value):
                column = _column_of(lines[number - 1], cells, index, delimiter)
                raise FileFormatError(name, number, column, f"value {cell.strip()!r} is not finite")
            values[row_index, index] = value
    axes = [i for i in range(width) if i != time_index]
    order = ([time_index] if time_index is not None else []) + axes
    axis_scales = [default_scale if scales[i] is None else float(scales[i] or 1.0) for i in axes]
    names = [labels[i] if has_header else f"A{n + 1}" for n, i in enumerate(axes)]
    return _assemble(
        values[:, order],
        name,
        time_index is not None,
        axis_scales,
        time_scale,
        names,
        [number for number, _ in rows],
    )


def _assemble(
    values: FloatArray,
    name: str,
    has_time: bool,
    scales: list[float],
    time_scale: float,
    names: list[str],
    line_numbers: list[int] | None,
) -> Program:
    """Split off and check the time column, scale the axes to SI."""

    def line_of(row: int) -> int:
        return line_numbers[row] if line_numbers is not None else row + 1

    if values.shape[0] < 2:
        raise FileFormatError(name, None, None, f"needs at least 2 rows, got {values.shape[0]}")
    time: FloatArray | None = None
    cycle_time: float | None = None
    if has_time:
        if values.shape[1] < 2:
            raise FileFormatError(name, None, None, "has a time column but no axis columns")
        time = values[:, 0] * time_scale
        values = values[:, 1:]
        steps = np.diff(time)
        cycle_time = float((time[-1] - time[0]) / (time.size - 1))
        if not cycle_time > 0.0:
            raise FileFormatError(name, line_of(1), 1, "the time column must increase")
        # the median step is the reference: one dropped sample moves the mean, not the median
        typical = float(np.median(steps))
        off = np.flatnonzero(np.abs(steps - typical) > CYCLE_TIME_TOLERANCE * typical)
        if off.size:
            row = int(off[0]) + 1
            raise FileFormatError(
                name,
                line_of(row),
                1,
                f"time step {float(steps[row - 1])!r} s differs from the cycle time "
                f"{typical!r} s (the median step): a program needs one row per control cycle",
            )
    q = values * np.array(scales)
    q.setflags(write=False)
    if time is not None:
        time.setflags(write=False)
    return Program(q, time, cycle_time, tuple(names))


# ---------------------------------------------------------------------------------------------
# limits


def _locate(text: str, key: str) -> tuple[int | None, int | None]:
    """1-based line and column of the first occurrence of ``key`` as a mapping key."""
    match = re.search(r"([\"']?)" + re.escape(key) + r"\1\s*:", text)
    if match is None:
        return None, None
    line = text.count("\n", 0, match.start()) + 1
    column = match.start() - (text.rfind("\n", 0, match.start()) + 1) + 1
    return line, column


def _load_mapping(text: str, name: str) -> Any:
    if name.lower().endswith((".yaml", ".yml")):
        try:
            import yaml
        except ImportError as error:
            raise MissingExtraError("pyyaml", "yaml", "reading a YAML limits file") from error
        try:
            return yaml.safe_load(text)
        except yaml.MarkedYAMLError as error:
            mark = error.problem_mark or error.context_mark
            line = mark.line + 1 if mark is not None else None
            column = mark.column + 1 if mark is not None else None
            raise FileFormatError(name, line, column, f"invalid YAML: {error.problem}") from error
        except yaml.YAMLError as error:
            raise FileFormatError(name, None, None, f"invalid YAML: {error}") from error
    try:
        return json.loads(text)
    except json.JSONDecodeError as error:
        raise FileFormatError(
            name, error.lineno, error.colno, f"invalid JSON: {error.msg}"
        ) from error


def read_limits(
    path: str | Path,
    cycle_time: float | None = None,
    joint_names: Sequence[str] | None = None,
) -> Limits:
    """Read acceleration and jerk limits and the cycle time from JSON or YAML.

    Parameters
    ----------
    path
        The limits file (see the module docstring for the two accepted forms).
    cycle_time
        Cycle time [s] to use when the file states none (for example from the program's time
        column). If the file states one too, both must agree within 0.1 %; the file's wins.
    joint_names
        The robot's joints in axis order. With them a limit may be a mapping from joint name to
        value (every joint named once, no other name); a list must have one entry per joint.

    Returns
    -------
    Limits
        In SI units.

    Raises
    ------
    FileFormatError
        With file, line and column of a syntax error, or of the key whose value is wrong.
    """
    name = str(path)
    try:
        text = Path(path).read_text(encoding="utf-8-sig")
    except OSError as error:
        raise FileFormatError(name, None, None, f"cannot read the file: {error}") from error
    except UnicodeDecodeError as error:
        raise FileFormatError(name, None, None, f"not a UTF-8 text file: {error}") from error
    return limits_from_mapping(_load_mapping(text, name), name, text, cycle_time, joint_names)


def limits_from_mapping(
    data: Any,
    name: str = "<limits>",
    text: str = "",
    cycle_time: float | None = None,
    joint_names: Sequence[str] | None = None,
) -> Limits:
    """Build :class:`~pathstop.Limits` from a parsed limits mapping (see :func:`read_limits`).

    ``name`` and ``text`` (the file's name and contents) only serve the error messages.
    """

    def fail(key: str, message: str) -> FileFormatError:
        line, column = _locate(text, key)
        return FileFormatError(name, line, column, message)

    if not isinstance(data, dict):
        raise FileFormatError(
            name, 1, 1, f"must hold a mapping at the top, got {type(data).__name__}"
        )
    units = data.get("units")
    if not isinstance(units, dict):
        raise fail("units", "needs a 'units' mapping stating the units of the limits")
    if "acceleration_and_jerk" in data:  # the bundled robot-data form
        block = data["acceleration_and_jerk"]
        if not isinstance(block, dict):
            raise fail("acceleration_and_jerk", "'acceleration_and_jerk' must be a mapping")
        angle = _unit(units, "angle", _ANGLE_UNITS, fail)
        time = _unit(units, "time", _TIME_UNITS, fail)
        acc_scale, jerk_scale = angle / time**2, angle / time**3
        acc_key, jerk_key, time_key = "max_acceleration", "max_jerk", "sample_time"
        acc_raw, jerk_raw = block.get(acc_key), block.get(jerk_key)
        time_raw = data.get(time_key)
    else:
        acc_scale = _unit(units, "acceleration", _ACCELERATION_UNITS, fail)
        jerk_scale = _unit(units, "jerk", _JERK_UNITS, fail)
        acc_key, jerk_key, time_key = "max_acceleration", "max_jerk", "cycle_time"
        acc_raw, jerk_raw = data.get(acc_key), data.get(jerk_key)
        time_raw = data.get(time_key)
        time = _unit(units, "time", _TIME_UNITS, fail) if time_raw is not None else 1.0
    acceleration = _per_axis(acc_raw, acc_key, fail, joint_names) * acc_scale
    jerk = _per_axis(jerk_raw, jerk_key, fail, joint_names) * jerk_scale
    if acceleration.size != jerk.size:
        raise fail(
            jerk_key,
            f"{jerk_key} has {jerk.size} entries but {acc_key} has {acceleration.size}: "
            "give one value per axis in both",
        )
    if time_raw is not None:
        if isinstance(time_raw, bool) or not isinstance(time_raw, (int, float)):
            raise fail(time_key, f"{time_key} must be a number, got {time_raw!r}")
        file_cycle = float(time_raw) * time
        if not (math.isfinite(file_cycle) and file_cycle > 0.0):
            raise fail(time_key, f"{time_key} must be a positive number, got {time_raw!r}")
        if cycle_time is not None and abs(cycle_time - file_cycle) > (
            CYCLE_TIME_TOLERANCE * file_cycle
        ):
            raise fail(
                time_key,
                f"{time_key} is {file_cycle!r} s but the program's time column has a cycle "
                f"time of {cycle_time!r} s",
            )
    elif cycle_time is not None:
        file_cycle = float(cycle_time)
    else:
        raise FileFormatError(
            name,
            None,
            None,
            f"states no '{time_key}' and the program has no time column: give the cycle time "
            f"in the limits file (with units.time), as a time column in the program or, on the "
            f"command line, with --cycle-time",
        )
    return Limits(acceleration, jerk, file_cycle)


def _unit(units: dict[str, Any], key: str, table: dict[str, float], fail: Any) -> float:
    raw = units.get(key)
    if not isinstance(raw, str):
        raise fail("units", f"units.{key} must state the unit, one of {', '.join(table)}")
    unit = _normalise_unit(raw)
    if unit not in table:
        raise fail(key, f"unknown unit {raw!r} for units.{key}; available: {', '.join(table)}")
    return table[unit]


def _by_joint_name(
    raw: dict[Any, Any], key: str, fail: Any, joint_names: Sequence[str] | None
) -> list[Any]:
    """Values of a mapping from joint name to value, in the robot's joint order."""
    if joint_names is None:
        raise fail(
            key,
            f"{key} names joints ({', '.join(map(str, raw))}): reading it needs the robot's "
            "joint names (pathstop.Limits.for_robot, or --urdf / --robot on the command line)",
        )
    unknown = [str(joint) for joint in raw if joint not in joint_names]
    if unknown:
        raise fail(
            key,
            f"{key} names joint {unknown[0]!r}, which the robot does not have; its joints: "
            f"{', '.join(joint_names)}",
        )
    missing = [joint for joint in joint_names if joint not in raw]
    if missing:
        raise fail(key, f"{key} has no value for joint {missing[0]!r}: name every joint once")
    return [raw[joint] for joint in joint_names]


def _per_axis(
    raw: Any, key: str, fail: Any, joint_names: Sequence[str] | None = None
) -> FloatArray:
    if raw is None:
        raise fail(key, f"'{key}' is missing: give one value per axis")
    axis_names = [f"A{axis + 1}" for axis in range(len(raw) if isinstance(raw, list) else 0)]
    if isinstance(raw, dict) and raw:
        raw = _by_joint_name(raw, key, fail, joint_names)
        axis_names = list(joint_names or ())
    elif joint_names is not None and isinstance(raw, list) and len(raw) != len(joint_names):
        raise fail(
            key,
            f"{key} has {len(raw)} entries but the robot has {len(joint_names)} joints "
            f"({', '.join(joint_names)})",
        )
    elif joint_names is not None and isinstance(raw, list):
        axis_names = list(joint_names)
    if not isinstance(raw, list) or not raw:
        raise fail(key, f"{key} must be a non-empty list with one value per axis, got {raw!r}")
    values = []
    for axis, value in enumerate(raw):
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise fail(key, f"{key} of axis {axis_names[axis]} must be a number, got {value!r}")
        if not (math.isfinite(value) and value > 0.0):
            raise fail(
                key, f"{key} of axis {axis_names[axis]} must be a positive number, got {value!r}"
            )
        values.append(float(value))
    return np.array(values)
