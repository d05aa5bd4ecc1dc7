"""Run ``"ali"`` with some of its options or private constants changed, for a test.

:func:`tuned` swaps the entry ``"ali"`` of :data:`pathstop.methods.METHODS` for a maker that
applies the changes, so ``simulate_stop(..., method="ali")`` and ``Stopper`` inside the block run
the changed method (compiled or Python, whichever the entry was). Nested blocks add up; the
inner one wins. Names are the fields of :class:`pathstop.AliOptions` and of
:class:`pathstop.methods.ali.tuning.Tuning`.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import fields, replace
from typing import Any
from unittest.mock import patch

from pathstop.methods import METHODS, AliOptions, BrakingMethod
from pathstop.methods.ali.tuning import TUNING, Tuning

OPTION_NAMES = frozenset(f.name for f in fields(AliOptions))
TUNING_NAMES = frozenset(f.name for f in fields(Tuning))


def split(changes: dict[str, Any]) -> tuple[dict[str, Any], dict[str, Any]]:
    """``changes`` as (options, tuning); an unknown name raises ``KeyError``."""
    unknown = set(changes) - OPTION_NAMES - TUNING_NAMES
    if unknown:
        raise KeyError(f"neither an AliOptions nor a Tuning field: {sorted(unknown)}")
    options = {k: v for k, v in changes.items() if k in OPTION_NAMES}
    tuning = {k: v for k, v in changes.items() if k in TUNING_NAMES}
    return options, tuning


def make(cls: Callable[..., BrakingMethod], **changes: Any) -> BrakingMethod:
    """An ``Ali`` or ``AliCompiled`` with ``changes`` from the defaults."""
    options, tuning = split(changes)
    return cls(replace(AliOptions(), **options), replace(TUNING, **tuning))


@contextmanager
def tuned(**changes: Any) -> Iterator[None]:
    """Within the block, ``"ali"`` runs with ``changes`` (see the module docstring)."""
    current = METHODS["ali"]
    base = getattr(current, "tuned_base", current)
    merged = {**getattr(current, "tuned_changes", {}), **changes}
    options, tuning = split(merged)

    def maker(given: AliOptions | None = None) -> BrakingMethod:
        return base(replace(given or AliOptions(), **options), replace(TUNING, **tuning))

    maker.tuned_base = base  # type: ignore[attr-defined]
    maker.tuned_changes = merged  # type: ignore[attr-defined]
    with patch.dict(METHODS, {"ali": maker}):
        yield
