"""Braking methods: each computes one braking step; the :class:`~pathstop.Stopper` runs them."""

from __future__ import annotations

from collections.abc import Callable

from pathstop.errors import InvalidInputError
from pathstop.methods.ali import ALI, ALI_COMPILED, Ali, AliOptions
from pathstop.methods.ali_paper import AliPaper
from pathstop.methods.base import BrakingMethod, StepOutcome
from pathstop.methods.dpi import Dpi

__all__ = [
    "ALI_COMPILED",
    "Ali",
    "AliOptions",
    "AliPaper",
    "BrakingMethod",
    "Dpi",
    "StepOutcome",
    "METHODS",
    "check_options",
    "make_method",
]

METHODS: dict[str, Callable[..., BrakingMethod]] = {
    "dpi": Dpi,
    "ali-paper": AliPaper,
    "ali": ALI,
}
"""Available methods by name. ``"ali"`` is the project's best arc-length interpolation: the
compiled :class:`~pathstop.methods.ali.compiled.AliCompiled` where the C extension is built
(:data:`ALI_COMPILED`), else the Python reference :class:`~pathstop.methods.ali.Ali`. Each
entry makes a method object; ``"ali"`` takes its :class:`AliOptions`."""

OPTIONS_OF: dict[str, type] = {"ali": AliOptions}
"""The options class of each method that takes options."""


def check_options(options: AliOptions | None, method: str) -> AliOptions | None:
    """``options`` if it suits ``method``, else raise :class:`InvalidInputError`."""
    if options is None:
        return None
    wanted = OPTIONS_OF.get(method)
    if wanted is None:
        raise InvalidInputError(
            f"options: method {method!r} takes none (options are for "
            f"{', '.join(repr(m) for m in OPTIONS_OF)}), got {options!r}"
        )
    if not isinstance(options, wanted):
        raise InvalidInputError(
            f"options of method {method!r} must be a pathstop.{wanted.__name__}, "
            f"got {type(options).__name__}"
        )
    return options


def make_method(name: str, options: AliOptions | None = None) -> BrakingMethod:
    """Return a new method object for ``name`` with its ``options`` (validated by the caller)."""
    return METHODS[name]() if options is None else METHODS[name](options)
