"""Small kinematics and programs for the stop-map tests (no KR16 needed)."""

from __future__ import annotations

import numpy as np

import pathstop


class PlanarArm:
    """A planar serial arm in the x-z plane: joint i turns about y; links of given lengths [m]."""

    def __init__(self, lengths: tuple[float, ...] = (0.5, 0.4, 0.1)) -> None:
        self.lengths = np.asarray(lengths, dtype=float)

    def tcp_positions(self, q: np.ndarray) -> np.ndarray:
        q = np.asarray(q, dtype=float)
        angles = np.cumsum(q, axis=1)
        x = (self.lengths * np.cos(angles)).sum(axis=1)
        z = (self.lengths * np.sin(angles)).sum(axis=1)
        return np.stack([x, np.zeros_like(x), z], axis=1)


class WrongShapeKinematics:
    def tcp_positions(self, q: np.ndarray) -> np.ndarray:
        return np.zeros((len(q), 2))


class UnpicklableKinematics(PlanarArm):
    def __init__(self) -> None:
        super().__init__()
        self.callback = lambda x: x  # lambdas cannot be pickled


def quintic(tau: np.ndarray) -> np.ndarray:
    tau = np.clip(tau, 0.0, 1.0)
    return 10 * tau**3 - 15 * tau**4 + 6 * tau**5


def blended_ptp(cycle_time: float = 0.004, n_samples: int = 480) -> np.ndarray:
    """Three axes [rad]: two point-to-point moves that overlap (a blend), at rest at both ends."""
    t = np.arange(n_samples) * cycle_time
    first = np.array([0.6, -0.4, 0.5])[None, :] * quintic((t - 0.04) / 1.0)[:, None]
    second = np.array([-0.3, 0.5, 0.4])[None, :] * quintic((t - 0.74) / 1.0)[:, None]
    return first + second


def limits_3axis(cycle_time: float = 0.004) -> pathstop.Limits:
    return pathstop.Limits([8.0, 8.0, 8.0], [80.0, 80.0, 80.0], cycle_time)
