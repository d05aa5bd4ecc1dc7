"""The project's arc-length interpolation, ``"ali"``, one module per part of the method.

- :mod:`~pathstop.methods.ali.options`: :class:`AliOptions`, what a user sets.
- :mod:`~pathstop.methods.ali.tuning`: the private numerics (iteration counts, resolutions).
- :mod:`~pathstop.methods.ali.final_approach`: the one-axis final stop of Section II-B.
- :mod:`~pathstop.methods.ali.method`: :class:`Ali`, the method, in Python: the reference.
- :mod:`~pathstop.methods.ali.compiled`: :class:`~pathstop.methods.ali.compiled.AliCompiled`,
  the same bits from the C extension, and :data:`ALI`, the class registered as ``"ali"``.
"""

from __future__ import annotations

from pathstop.methods.ali.compiled import ALI, ALI_COMPILED, COMPILED_AVAILABLE, PURE_PYTHON
from pathstop.methods.ali.method import Ali
from pathstop.methods.ali.options import MAX_VIABLE_DEPTH, AliOptions

__all__ = [
    "ALI",
    "ALI_COMPILED",
    "COMPILED_AVAILABLE",
    "MAX_VIABLE_DEPTH",
    "PURE_PYTHON",
    "Ali",
    "AliOptions",
]
