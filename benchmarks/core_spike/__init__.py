"""Spike for one compiled core from one source: the hot kernel four ways, compiled and not.

The kernel is the exact check of a step after the curve is evaluated at it, inside the bisection
that finds the nearest feasible ``s`` (30 halvings), as :mod:`pathstop.speed_change` and
``ali`` run it: :mod:`.kernel_lists` as the reference is written today (lists of floats),
:mod:`.kernel_typed` the same with Cython's pure-Python-mode types, :mod:`.kernel_arrays` over
C arrays (typed memoryviews of numpy arrays), :mod:`.kernel_flat` over flat
``array.array("d")`` buffers typed as C arrays. Each runs as plain Python and compiled by
Cython from the same file. ``python -m benchmarks.core_spike`` builds them in a temporary
directory, checks that all give the same bits, times them and writes
``benchmarks/results/core-spike.md``.
"""
