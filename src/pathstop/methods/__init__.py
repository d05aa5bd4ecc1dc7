"""Braking methods: each computes one braking step; the :class:`~pathstop.Stopper` runs them."""

from __future__ import annotations

from pathstop.methods.ali import Ali
from pathstop.methods.ali_paper import AliPaper
from pathstop.methods.base import BrakingMethod, StepOutcome
from pathstop.methods.dpi import Dpi

__all__ = ["Ali", "AliPaper", "BrakingMethod", "Dpi", "StepOutcome", "METHODS", "make_method"]

METHODS: dict[str, type[BrakingMethod]] = {
    "dpi": Dpi,
    "ali-paper": AliPaper,
    "ali": Ali,
}
"""Available methods by name. ``"ali"`` is the project's best arc-length interpolation."""


def make_method(name: str) -> BrakingMethod:
    """Return a new method object for ``name`` (validated by the caller)."""
    return METHODS[name]()
