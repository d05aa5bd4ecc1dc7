"""Small generators of desired trajectories for the tests (per-step units unless said)."""

from __future__ import annotations

import numpy as np

import pathstop


def straight_line(direction, speed, n_samples=400, accel=0.0):
    """q(k) = u * (speed k + accel k^2 / 2): a line through the origin, shape (N, n)."""
    u = np.asarray(direction, dtype=float)
    k = np.arange(n_samples, dtype=float)
    return np.outer(speed * k + 0.5 * accel * k * k, u)


def gentle_curve(n_axes, speed, curvature, n_samples=400, seed=0):
    """A constant-speed curve with slowly turning direction (one rotation plane per axis pair)."""
    rng = np.random.default_rng(seed)
    phase = rng.uniform(0, 2 * np.pi, n_axes)
    k = np.arange(n_samples, dtype=float)
    angle = curvature * k
    base = np.stack([np.sin(angle + p) for p in phase], axis=1) / max(curvature, 1e-12)
    return speed * base


def blended_corner(speed=0.004, blend_steps=125, n_samples=400):
    """Two axes: -z at ``speed`` per step, smoothstep blend into +x, |v_z| + v_x = speed."""
    k = np.arange(n_samples, dtype=float)
    t0 = 0.5 * (n_samples - blend_steps)
    u = np.clip((k - t0) / blend_steps, 0.0, 1.0)
    w = u * u * (3 - 2 * u)
    vx, vz = speed * w, -speed * (1 - w)
    x = np.concatenate([[0.0], np.cumsum(vx[1:])])
    z = np.concatenate([[0.0], np.cumsum(vz[1:])])
    return np.stack([x, z], axis=1)


def corner_limits():
    """5 m/s^2 and 50 m/s^3 at 250 Hz, the limits of the blended-corner test."""
    return pathstop.Limits([5.0, 5.0], [50.0, 50.0], cycle_time=0.004)


def blended_corner_si(speed=1.0, blend_time=0.5, cycle_time=0.004, duration=1.6):
    """Two Cartesian axes (x, z) [m]: down at ``speed``, then sideways, smoothstep-blended."""
    n = int(round(duration / cycle_time)) + 1
    t = np.arange(n) * cycle_time
    t0 = 0.5 * (duration - blend_time)
    u = np.clip((t - t0) / blend_time, 0.0, 1.0)
    w = u * u * (3.0 - 2.0 * u)
    vx, vz = speed * w, -speed * (1.0 - w)
    x = np.concatenate([[0.0], np.cumsum(0.5 * (vx[1:] + vx[:-1]) * cycle_time)])
    z = np.concatenate([[0.0], np.cumsum(0.5 * (vz[1:] + vz[:-1]) * cycle_time)])
    return np.stack([x, z], axis=1)
