"""pathstop: stop an industrial robot on its path, within joint acceleration and jerk limits.

Implements the methods of Lange & Albu-Schaeffer, "Trajectory Generation for Immediate
Path-Accurate Jerk-Limited Stopping of Industrial Robots": direct pose interpolation (DPI) and
arc-length interpolation (ALI), with the final stop without rebound.
"""

from __future__ import annotations

from importlib.metadata import PackageNotFoundError, version

from pathstop import bags, robots
from pathstop.annex_b import AnnexBSummary, annex_b_summary
from pathstop.bounds import lower_bound_steps
from pathstop.checks import (
    LimitReport,
    backward_differences,
    check_limits,
    has_rebound,
    path_deviation,
    standstill_index,
)
from pathstop.errors import InvalidInputError, MissingExtraError, PathstopError
from pathstop.kinematics import KR16, Kinematics, tcp_deviation
from pathstop.limits import Limits
from pathstop.methods import METHODS, AliOptions
from pathstop.resample import resample_in_time, resample_program
from pathstop.scenarios import Scenario, blended_lin, sine_overlay
from pathstop.simulate import StopReport, StopResult, StopStatus, simulate_stop
from pathstop.simulate_speed import SpeedReport, SpeedResult, simulate_speed
from pathstop.status import (
    ActiveConstraint,
    ConstraintKind,
    StepFlags,
    StepInfo,
    StepStatus,
    StopperState,
)
from pathstop.stop_map import StopMap, StopMeasures, measure_stop, stop_map
from pathstop.stopper import Stopper

try:
    __version__: str = version("pathstop")
    """The installed version of pathstop (from ``pyproject.toml``, its one source)."""
except PackageNotFoundError:  # pragma: no cover - run from a source tree that is not installed
    __version__ = "0+unknown"

__all__ = [
    "ActiveConstraint",
    "AliOptions",
    "AnnexBSummary",
    "ConstraintKind",
    "InvalidInputError",
    "KR16",
    "Kinematics",
    "LimitReport",
    "Limits",
    "METHODS",
    "MissingExtraError",
    "PathstopError",
    "Scenario",
    "StepFlags",
    "StepInfo",
    "StepStatus",
    "StopReport",
    "StopMap",
    "StopMeasures",
    "StopResult",
    "StopStatus",
    "Stopper",
    "StopperState",
    "annex_b_summary",
    "backward_differences",
    "bags",
    "blended_lin",
    "check_limits",
    "has_rebound",
    "lower_bound_steps",
    "measure_stop",
    "path_deviation",
    "resample_in_time",
    "resample_program",
    "robots",
    "simulate_stop",
    "simulate_speed",
    "SpeedReport",
    "SpeedResult",
    "sine_overlay",
    "standstill_index",
    "stop_map",
    "tcp_deviation",
    "__version__",
]
