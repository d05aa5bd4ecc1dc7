"""Exceptions raised by pathstop.

Only bad input raises. Expected run-time conditions inside the control loop (an infeasible step,
the path ending before standstill, a corrupt sample) are reported as a status, never raised.
"""

from __future__ import annotations

__all__ = ["PathstopError", "InvalidInputError", "MissingExtraError"]


class PathstopError(Exception):
    """Base class of every exception raised by pathstop."""


class InvalidInputError(PathstopError, ValueError):
    """An argument is malformed; the message names the field, the axis and the value."""


class MissingExtraError(PathstopError, ImportError):
    """An optional dependency is not installed; the message says which extra to install."""

    def __init__(self, package: str, extra: str, purpose: str) -> None:
        super().__init__(
            f"{purpose} needs the optional package '{package}': "
            f"install it with `pip install pathstop[{extra}]`"
        )
