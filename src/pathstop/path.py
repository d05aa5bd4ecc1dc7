"""The desired-path buffer: the samples received so far, in per-step units.

The desired trajectory is a sequence of joint positions ``q_d(0), q_d(1), ...``, one per cycle.
The path parameter ``s`` is a real number in samples: ``s = m`` is sample ``m``. Samples are kept
as plain Python floats: the per-step code works on short vectors, where floats beat numpy calls.
"""

from __future__ import annotations

from collections.abc import Sequence

__all__ = ["DesiredPath"]


class DesiredPath:
    """Samples ``q_d(0..k)`` received so far.

    Parameters
    ----------
    n_axes
        Number of axes of every sample.
    """

    __slots__ = ("n_axes", "samples", "revision")

    def __init__(self, n_axes: int) -> None:
        self.n_axes = n_axes
        self.samples: list[list[float]] = []
        self.revision = 0  # incremented whenever received samples are replaced

    def __len__(self) -> int:
        return len(self.samples)

    @property
    def newest(self) -> int:
        """Index ``k`` of the newest sample."""
        return len(self.samples) - 1

    def append(self, sample: list[float]) -> None:
        """Append the next sample (a list of ``n_axes`` finite floats)."""
        self.samples.append(sample)

    def replace(self, start: int, samples: Sequence[list[float]]) -> None:
        """Replace samples from index ``start`` on by ``samples`` (a sensor correction).

        Samples beyond the end of ``samples`` are dropped only if they were replaced; the
        buffer keeps its length when ``samples`` is shorter than the part it replaces.
        """
        end = start + len(samples)
        self.samples[start:end] = [list(s) for s in samples]
        self.revision += 1
