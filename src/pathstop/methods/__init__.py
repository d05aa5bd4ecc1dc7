"""Braking methods: each computes one braking step; the :class:`~pathstop.Stopper` runs them."""

from __future__ import annotations

from pathstop.methods.ali import Ali
from pathstop.methods.ali_compiled import ALI, ALI_COMPILED
from pathstop.methods.ali_paper import AliPaper
from pathstop.methods.base import BrakingMethod, StepOutcome
from pathstop.methods.dpi import Dpi

__all__ = [
    "ALI_COMPILED",
    "Ali",
    "AliPaper",
    "BrakingMethod",
    "Dpi",
    "StepOutcome",
    "METHODS",
    "make_method",
]

METHODS: dict[str, type[BrakingMethod]] = {
    "dpi": Dpi,
    "ali-paper": AliPaper,
    "ali": ALI,
}
"""Available methods by name. ``"ali"`` is the project's best arc-length interpolation: the
compiled :class:`~pathstop.methods.ali_compiled.AliCompiled` where the C extension is built
(:data:`ALI_COMPILED`), else the Python reference :class:`~pathstop.methods.ali.Ali`."""


def make_method(name: str) -> BrakingMethod:
    """Return a new method object for ``name`` (validated by the caller)."""
    return METHODS[name]()
