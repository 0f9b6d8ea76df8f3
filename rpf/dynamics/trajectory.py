"""Smooth joint paths through via points and the torques along them."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


MAX_PATH_SAMPLES: int = 10_000_000
"""Most samples `spline_path` evaluates (q, qd, qdd of 6 joints: about 1.4 GB)."""


@dataclass(frozen=True)
class JointPath:
    """A sampled joint trajectory: t (N,) [s], q, qd, qdd (N, n) [rad, /s, /s^2]."""

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    t_points: np.ndarray  # times of the via points [s]


def spline_path(points, segment_time: float = 1.0, samples_per_segment: int = 50):
    """Clamped cubic spline (zero end velocities) through joint via points.

    Parameters
    ----------
    points : array_like, shape (P, n)
        Via points [rad], visited in order at ``segment_time`` intervals.
    segment_time : float
        Duration of each segment [s].
    samples_per_segment : int

    Returns
    -------
    JointPath
    """
    from scipy.interpolate import CubicSpline

    pts = np.asarray(points, dtype=float)
    if pts.ndim != 2 or pts.shape[0] < 2 or not np.isfinite(pts).all():
        raise ValueError(f"points must be (P >= 2, n) finite values, got {pts.shape}")
    if not 0 < segment_time < np.inf:
        raise ValueError(f"segment_time must be a finite number > 0 s, got "
                         f"{segment_time}")
    if (isinstance(samples_per_segment, bool)
            or not isinstance(samples_per_segment, int | np.integer)
            or not 1 <= samples_per_segment
            or samples_per_segment * (pts.shape[0] - 1) > MAX_PATH_SAMPLES):
        raise ValueError(
            f"samples_per_segment must be an integer >= 1 with at most "
            f"MAX_PATH_SAMPLES = {MAX_PATH_SAMPLES} samples in all, got "
            f"{samples_per_segment!r} for {pts.shape[0] - 1} segments"
        )
    tp = np.arange(pts.shape[0]) * float(segment_time)
    spline = CubicSpline(tp, pts, axis=0, bc_type="clamped")
    t = np.linspace(0.0, tp[-1], (pts.shape[0] - 1) * int(samples_per_segment) + 1)
    return JointPath(t, spline(t), spline(t, 1), spline(t, 2), tp)


@dataclass(frozen=True)
class TorqueProfile:
    """Joint torques along a path for several models.

    ``tau`` has shape (k, N, n) [N m], one slice per entry of ``labels``.
    """

    t: np.ndarray
    tau: np.ndarray
    labels: tuple[str, ...]


def torque_profile(path: JointPath, models: dict) -> TorqueProfile:
    """Evaluate ``{label: fn(q, qd, qdd) -> tau}`` along ``path``."""
    taus = [np.asarray(fn(path.q, path.qd, path.qdd)) for fn in models.values()]
    return TorqueProfile(path.t, np.stack(taus), tuple(models))
