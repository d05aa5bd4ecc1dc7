"""A program CSV and a limits JSON file as ``pathstop map`` reads them, written for a test."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

import pathstop


def write_map_inputs(
    folder: Path, q: np.ndarray, limits: pathstop.Limits, time_column: bool = False
) -> tuple[Path, Path]:
    """``folder/program.csv`` (rows of ``q`` [rad], a time column first if asked) and
    ``folder/limits.json`` (``limits`` in SI units); returns both paths."""
    program_path = folder / "program.csv"
    if time_column:
        time = np.arange(q.shape[0]) * limits.cycle_time
        header = "time [s]," + ",".join(f"A{i + 1}" for i in range(q.shape[1]))
        rows = [[t, *row] for t, row in zip(time, q)]
    else:
        header = ",".join(f"A{i + 1}" for i in range(q.shape[1]))
        rows = list(q)
    lines = "\n".join(",".join(repr(float(x)) for x in row) for row in rows)
    program_path.write_text(header + "\n" + lines + "\n")
    limits_path = folder / "limits.json"
    limits_path.write_text(
        json.dumps(
            {
                "units": {"acceleration": "rad/s^2", "jerk": "rad/s^3", "time": "s"},
                "max_acceleration": limits.max_acceleration.tolist(),
                "max_jerk": limits.max_jerk.tolist(),
                "cycle_time": limits.cycle_time,
            }
        )
    )
    return program_path, limits_path
