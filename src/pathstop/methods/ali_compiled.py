"""The compiled ``"ali"``: :class:`~pathstop.methods.ali.Ali`, bit for bit, in C.

:mod:`pathstop.methods.ali` is the reference implementation of the method and its
documentation. The optional C extension ``pathstop._ali_c`` (``src/pathstop/_ali_c.c``, built
by ``setup.py`` where a C compiler exists) is a port of it that gives the same bits -- the
same commands, path parameters and :class:`~pathstop.methods.base.StepOutcome` fields in every
step -- at a fraction of the cost per step. ``"ali"`` in :data:`pathstop.methods.METHODS` is
:class:`AliCompiled` when the extension imports, else :class:`~pathstop.methods.ali.Ali`;
setting the environment variable ``PATHSTOP_PURE_PYTHON=1`` before :mod:`pathstop` is imported
forces the Python class. :data:`ALI_COMPILED` tells which one ``"ali"`` is.

The tunables of the method are the class attributes of :class:`~pathstop.methods.ali.Ali`
(``final_share``, ``newton_steps``, ...): :class:`AliCompiled` reads them when it is made, so
changing one on ``Ali`` (as :mod:`benchmarks.ablation` does) changes both implementations. If a
function of the reference has been replaced (``pathstop.curve.segment`` by the ablation, a method
of ``Ali``), or a tunable has a value the C port does not take (a negative count, a
``viable_depth`` or ``viable_cubic_depth`` over :data:`MAX_VIABLE_DEPTH`), an
:class:`AliCompiled` made then runs the Python reference instead (:attr:`AliCompiled.compiled`
is ``False``), so that what runs is always what the Python code says.
"""

from __future__ import annotations

import os
from typing import Any

import pathstop.curve as _curve
import pathstop.final_stop as _final_stop
import pathstop.methods.ali as _ali
import pathstop.methods.axis_stop as _axis_stop
from pathstop.methods.ali import Ali
from pathstop.methods.base import BrakingMethod

__all__ = ["ALI", "ALI_COMPILED", "COMPILED_AVAILABLE", "PURE_PYTHON", "AliCompiled"]

try:
    from pathstop._ali_c import AliCore as _AliCore
except ImportError:  # built without a C compiler: the Python reference only
    COMPILED_AVAILABLE = False
else:
    COMPILED_AVAILABLE = True

PURE_PYTHON = os.environ.get("PATHSTOP_PURE_PYTHON", "").strip() not in ("", "0")
"""``PATHSTOP_PURE_PYTHON`` was set (to anything but ``0``) when this module was imported."""

ALI_COMPILED = COMPILED_AVAILABLE and not PURE_PYTHON
"""``"ali"`` runs the compiled core (else the Python :class:`~pathstop.methods.ali.Ali`)."""

_INT_TUNABLES = (
    "capacity_window",
    "newton_steps",
    "search_points",
    "plan_max_steps",
    "rescue_points",
    "joint_newton_steps",
    "plan_factors_skipped",
    "line_newton_steps",
    "rescue_halvings",
    "viable_depth",
    "viable_cubic_depth",
    "line_samples_after",
    "rest_newton_steps",
    "joint_range_newton_steps",
)
_FLOAT_TUNABLES = (
    "final_share",
    "reach_margin",
    "join_share",
    "reach_floor",
    "arrival_credit",
    "beyond_reserve",
    "straight_tolerance",
    "rest_margin",
    "line_share",
    "line_alignment",
    "viable_margin",
    "straight_reach_floor",
    "straight_arrival_credit",
    "rest_line_share",
    "joint_final_share",
    "rest_stop_share",
    "joint_straight_share",
)
_BOOL_TUNABLES = ("wide_search", "line_stop_at_rest", "rest_stop_recheck", "rest_onset_ramp")
MAX_VIABLE_DEPTH = 64
"""The deepest ``Ali.viable_depth`` and ``viable_cubic_depth`` the C core takes (its predicted
samples live on the stack); a deeper one runs the Python reference."""


_REFERENCE_NAMES = (
    (_curve, ("segment", "tangent", "curvature", "SegmentCache")),
    (_ali, ("SegmentCache", "reduced_acceleration_limit", "axis_stop_velocities")),
    (_ali, ("_own_stop_distance", "_least_distance_to_turn")),
    (_ali, ("_eased", "_eased_limit", "_eased_limits")),
    (_ali, ("can_keep_limits", "math", "StepOutcome", "ActiveConstraint")),
    (_final_stop, ("_steps_for_ratio", "reduced_acceleration_limit")),
    (_axis_stop, ("_axis_velocity", "_ramp_down_loss", "axis_stop_velocities")),
)


def _reference_functions() -> tuple[object, ...]:
    """Everything the Python reference calls, as it is now (compared by identity)."""
    names = tuple(getattr(module, name) for module, group in _REFERENCE_NAMES for name in group)
    methods = tuple(
        value
        for cls in (Ali, _curve.SegmentCache)
        for _, value in sorted(vars(cls).items())
        if callable(value) or isinstance(value, (staticmethod, classmethod, property))
    )
    return names + methods


_REFERENCE = _reference_functions()


def _tunables() -> dict[str, Any] | None:
    """The tunables of :class:`Ali` for the C core, or ``None`` if the port cannot take them."""
    values: dict[str, Any] = {}
    for name in _INT_TUNABLES:
        value = getattr(Ali, name)
        if type(value) is not int or value < 0:
            return None
        values[name] = value
    if max(values["viable_depth"], values["viable_cubic_depth"]) > MAX_VIABLE_DEPTH:
        return None
    replan_every = Ali.replan_every
    if type(replan_every) is not int or replan_every < 1 or Ali.capacity_window < 1:
        return None
    values["replan_every"] = replan_every
    for name in _FLOAT_TUNABLES:
        value = getattr(Ali, name)
        if type(value) not in (int, float):
            return None
        values[name] = float(value)
    for name in _BOOL_TUNABLES:
        value = getattr(Ali, name)
        if type(value) is not bool:
            return None
        values[name] = value
    for name in ("plan_jerk_factors", "geometry_fractions"):
        seq = getattr(Ali, name)
        if not isinstance(seq, (tuple, list)) or any(type(x) not in (int, float) for x in seq):
            return None
        values[name] = tuple(float(x) for x in seq)
    if _reference_functions() != _REFERENCE:
        return None
    return values


if COMPILED_AVAILABLE:

    class AliCompiled(_AliCore, BrakingMethod):
        """Robust arc-length interpolation, compiled: :class:`~pathstop.methods.ali.Ali` in C.

        ``step``, ``reset`` and ``before_revision`` are those of the C type (no Python frame
        per step). See the module docstring for when it runs the Python reference instead.
        """

        name = "ali"
        own_final_stop = True

        def __init__(self) -> None:
            tunables = _tunables()
            self.compiled = tunables is not None
            """``False`` if this object runs the Python reference (see the module docstring)."""
            if tunables is None:
                super().__init__(**_UNUSED_CORE)  # a valid core that never steps
                reference = Ali()
                # instance attributes come before the C type's methods
                self.__dict__.update(
                    step=reference.step,
                    step_from_history=reference.step_from_history,
                    reset=reference.reset,
                    before_revision=reference.before_revision,
                )
            else:
                super().__init__(**tunables)

    _UNUSED_CORE: dict[str, Any] = {
        "final_share": 0.9,
        "capacity_window": 1,
        "newton_steps": 0,
        "search_points": 0,
        "plan_jerk_factors": (),
        "plan_max_steps": 0,
        "replan_every": 1,
        "reach_margin": 1.0,
        "geometry_fractions": (),
        "join_share": 0.25,
        "reach_floor": 2.0,
        "arrival_credit": 0.0,
        "beyond_reserve": 3.0,
        "rescue_points": 0,
        "straight_tolerance": -1.0,
        "joint_newton_steps": 0,
        "rest_margin": 1.0,
        "plan_factors_skipped": 0,
        "line_share": 0.0,
        "line_newton_steps": 0,
        "line_alignment": 1e-6,
        "rescue_halvings": 0,
        "viable_depth": 1,
        "viable_margin": 0.0,
        "wide_search": False,
        "viable_cubic_depth": 0,
        "straight_reach_floor": 2.0,
        "straight_arrival_credit": 0.0,
        "line_samples_after": 1,
        "line_stop_at_rest": False,
        "rest_line_share": 0.0,
        "joint_final_share": 0.9,
        "rest_stop_share": 0.0,
        "rest_stop_recheck": False,
        "rest_newton_steps": 0,
        "rest_onset_ramp": False,
        "joint_range_newton_steps": 0,
        "joint_straight_share": 0.9,
    }
    """Arguments of the C core of an :class:`AliCompiled` that runs the Python reference."""


ALI: type[BrakingMethod] = AliCompiled if ALI_COMPILED else Ali
"""The class registered as ``"ali"``."""
