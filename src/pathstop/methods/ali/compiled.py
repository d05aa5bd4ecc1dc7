"""The compiled ``"ali"``: :class:`~pathstop.methods.ali.Ali`, bit for bit, in C.

:mod:`pathstop.methods.ali` is the reference implementation of the method and its
documentation. The optional C extension ``pathstop._ali_c`` (``src/pathstop/_ali_c.c``, built
by ``setup.py`` where a C compiler exists) is a port of it that gives the same bits -- the
same commands, path parameters and :class:`~pathstop.methods.base.StepOutcome` fields in every
step -- at a fraction of the cost per step. ``"ali"`` in :data:`pathstop.methods.METHODS` is
:class:`AliCompiled` when the extension imports, else :class:`~pathstop.methods.ali.Ali`;
setting the environment variable ``PATHSTOP_PURE_PYTHON=1`` before :mod:`pathstop` is imported
forces the Python class (and the stopper's Python diagnostics, ``pathstop.stopper.COMPILED_STEP``).
:data:`ALI_COMPILED` tells which one ``"ali"`` is.

An :class:`AliCompiled` runs with the same :class:`~pathstop.methods.ali.options.AliOptions`
and :class:`~pathstop.methods.ali.tuning.Tuning` as the reference and passes them to the core
when it is made. If a function the reference calls has been replaced (a method of ``Ali``,
``pathstop.curve.segment``, those of :mod:`pathstop.methods.ali.recoverable`), or the tuning
has a value the core does not take (a negative count), it runs the Python reference instead
(:attr:`AliCompiled.compiled` is ``False``), so that what runs is always what the Python code
says. Every option runs in the core,
:attr:`~pathstop.methods.ali.options.AliOptions.program_share` (stage 3b) included.
"""

from __future__ import annotations

import functools
import os
from dataclasses import fields
from typing import Any

import pathstop.curve as _curve
import pathstop.final_stop as _final_stop
import pathstop.methods.ali.final_approach as _approach
import pathstop.methods.ali.method as _method
import pathstop.methods.ali.recoverable as _recoverable
import pathstop.methods.axis_stop as _axis_stop
from pathstop.methods.ali.method import Ali
from pathstop.methods.ali.options import MAX_VIABLE_DEPTH, AliOptions
from pathstop.methods.ali.tuning import TUNING, Tuning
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

_REFERENCE_NAMES = (
    (_curve, ("segment", "tangent", "curvature", "SegmentCache")),
    (_method, ("SegmentCache", "reduced_acceleration_limit", "axis_stop_velocities")),
    (_method, ("own_stop_distance", "least_distance_to_turn", "eased_limit", "eased_limits")),
    (_method, ("can_keep_limits", "math", "StepOutcome", "ActiveConstraint")),
    (_method, ("SegmentBounds", "recoverable_braking")),
    (_recoverable, ("SegmentBounds", "recoverable_braking", "_rests", "math")),
    (_recoverable, ("_segment_bounds", "_worst_acceleration")),
    (_approach, ("eased", "eased_limit", "eased_limits", "reduced_acceleration_limit")),
    (_approach, ("own_stop_distance", "least_distance_to_turn", "reduced_acceleration_limits")),
    (_final_stop, ("_steps_for_ratio", "reduced_acceleration_limit")),
    (_axis_stop, ("_axis_velocity", "_ramp_down_loss", "axis_stop_velocities")),
)


def _reference_functions() -> tuple[object, ...]:
    """Everything the Python reference calls, as it is now (compared by identity)."""
    names = tuple(getattr(module, name) for module, group in _REFERENCE_NAMES for name in group)
    methods = tuple(
        value
        for cls in (Ali, _curve.SegmentCache, _recoverable.SegmentBounds)
        for _, value in sorted(vars(cls).items())
        if callable(value) or isinstance(value, (staticmethod, classmethod, property))
    )
    return names + methods


_REFERENCE = _reference_functions()


def _core_arguments(options: AliOptions, tuning: Tuning) -> dict[str, Any] | None:
    """The keyword arguments of the C core, or ``None`` if it cannot run this reference."""
    if _reference_functions() != _REFERENCE:
        return None
    try:
        arguments = _arguments_of(options, tuning)
    except TypeError:  # a field that cannot be hashed (a list): made without the cache
        arguments = _arguments_of.__wrapped__(options, tuning)
    return None if arguments is None else dict(arguments)


@functools.lru_cache(maxsize=64)
def _arguments_of(options: AliOptions, tuning: Tuning) -> tuple[tuple[str, Any], ...] | None:
    """:func:`_core_arguments` of these (frozen, hashable) objects, made once for each pair."""
    values: dict[str, Any] = {
        f.name: getattr(obj, f.name) for obj in (options, tuning) for f in fields(obj)
    }
    depth = values.pop("cubic_depth")
    values["viable_cubic_depth"] = options.viable_depth if depth is None else depth
    counts = [value for value in values.values() if type(value) is int]
    if min(counts) < 0 or tuning.replan_every < 1 or tuning.capacity_window < 1:
        return None
    if values["viable_cubic_depth"] > MAX_VIABLE_DEPTH:
        return None
    for name, value in values.items():
        if isinstance(value, (tuple, list)):
            values[name] = tuple(float(x) for x in value)
        elif value is None:
            continue  # program_share unset: the core takes None too (the seen share alone)
        elif type(value) is not int and type(value) is not bool:
            values[name] = float(value)
    return tuple(values.items())


if COMPILED_AVAILABLE:

    class AliCompiled(_AliCore, BrakingMethod):
        """Robust arc-length interpolation, compiled: :class:`~pathstop.methods.ali.Ali` in C.

        ``step``, ``reset`` and ``before_revision`` are those of the C type (no Python frame
        per step). See the module docstring for when it runs the Python reference instead.
        """

        name = "ali"
        own_final_stop = True

        def __init__(self, options: AliOptions | None = None, tuning: Tuning = TUNING) -> None:
            options = AliOptions() if options is None else options
            arguments = _core_arguments(options, tuning)
            self.compiled = arguments is not None
            """``False`` if this object runs the Python reference (see the module docstring)."""
            if arguments is None:
                super().__init__(**_UNUSED_CORE)  # a valid core that never steps
                reference = Ali(options, tuning)
                # instance attributes come before the C type's methods
                self.__dict__.update(
                    step=reference.step,
                    step_from_history=reference.step_from_history,
                    reset=reference.reset,
                    start_from=reference.start_from,
                    before_revision=reference.before_revision,
                )
            else:
                super().__init__(**arguments)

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
        "program_share": None,
        "recoverable": False,
    }
    """Arguments of the C core of an :class:`AliCompiled` that runs the Python reference."""


ALI: type[BrakingMethod] = AliCompiled if ALI_COMPILED else Ali
"""The class registered as ``"ali"``."""
