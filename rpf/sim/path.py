"""The thesis Table 6.2 path and smooth trajectories.

The Table 6.2 path of the thesis and smooth joint trajectories through it.
"""

from __future__ import annotations

from bisect import bisect_right
from dataclasses import dataclass

import numpy as np
from scipy.interpolate import CubicSpline

from rpf import ik
from rpf import transforms as tf
from rpf.robot import Robot

TABLE_6_2_DEG: np.ndarray = np.array([
    [11.176, 0.777, 29.244, 0.0, 59.979, 11.176],
    [11.065, -8.112, 48.622, 0.0, 49.49, 11.065],
    [9.65, -12.695, 59.137, 0.0, 43.558, 19.65],
    [7.323, -15.546, 65.932, 0.0, 39.614, -4.677],
    [3.746, -16.905, 69.261, 0.0, 37.644, 3.746],
    [1.647, -16.499, 68.248, 0.0, 38.247, 1.647],
    [0.281, -15.04, 64.708, 0.0, 40.332, -0.281],
    [-1.578, -11.779, 56.998, 0.0, 44.781, -1.578],
    [-1.822, -8.37, 49.202, 0.0, 49.167, -1.822],
])
"""Thesis Table 6.2 as printed: points 1..9 (rows), theta1..theta6 [deg]."""
THETA6_TYPO_POINTS: tuple[int, ...] = (2, 3, 6)
"""0-based rows of Table 6.2 whose theta6 is a typing error (points 3, 4 and 7)."""
SEGMENT_TIME_S: float = 1.0
"""Default time between two consecutive path points [s]."""
HOLD_START_S: float = 0.5
"""Default rest at the first point before the motion starts [s]."""
HOLD_END_S: float = 0.5
"""Default rest at the last point after the motion [s] (10 s for the 10 points)."""
IK_MATCH_TOL_RAD: float = 1e-6
"""Largest |q_IK - q_printed| accepted when the path is rebuilt from its poses [rad]."""


def table_6_2(correct_theta6: bool = True) -> np.ndarray:
    """Joint values of Table 6.2 [rad], shape (9, 6).

    With ``correct_theta6`` (default) the theta6 typos of points 3, 4 and 7 (19.65 for
    9.65, -4.677 for 7.323, -0.281 for 0.281) are replaced by theta1, which theta6
    equals at the six other points.
    """
    q = np.deg2rad(TABLE_6_2_DEG)
    if correct_theta6:
        rows = list(THETA6_TYPO_POINTS)
        q[rows, 5] = q[rows, 0]
    return q


@dataclass(frozen=True, eq=False)
class PathPoints:
    """Joint values of a path rebuilt from its poses, and how."""

    q: np.ndarray  # (n_points, 6) [rad]
    poses: np.ndarray  # (n_points, 4, 4) [m]
    source: str  # "ik" or "joints"
    max_deviation: float  # max |q - q_printed| [rad]


def path_from_poses(robot: Robot, q_points=None, use_ik: bool = True) -> PathPoints:
    """Path joints rebuilt from their poses by the IK.

    Poses of the path points by FK, joints back through the closed-form IK.

    The thesis builds its path from poses (Figure 6.45) and prints the IK solutions
    (Table 6.2): rpf recomputes the poses ``robot.fk(q_printed)`` and picks the
    `rpf.ik.nearest` solution to each printed joint vector. The default points are
    Table 6.2 (theta6 corrected) followed by HOME, taken as ``robot.q_home`` (the
    thesis prints no HOME joint values; its zero pose is Figure 5.4).
    """
    if q_points is None:
        q_points = np.vstack([table_6_2(), robot.q_home])
    q_in = np.asarray(q_points, dtype=float)
    if q_in.ndim != 2 or q_in.shape[1] != robot.n:
        raise ValueError(f"path points must have shape (N, {robot.n}), "
                         f"got {q_in.shape}")
    poses = robot.fk(q_in)
    if not use_ik:
        return PathPoints(q_in.copy(), poses, "joints", 0.0)
    out = []
    for q, T in zip(q_in, poses, strict=True):
        sol = ik.nearest(robot, T, q, respect_limits=False)
        if sol is None:
            raise ValueError(f"no IK solution for the path point {np.rad2deg(q)} deg")
        out.append(sol)
    q_ik = np.array(out)
    dev = float(np.max(np.abs(q_ik - q_in)))
    if dev > IK_MATCH_TOL_RAD:
        raise ValueError(f"IK of the path poses departs {dev:.3g} rad from the joints")
    return PathPoints(q_ik, poses, "ik", dev)


@dataclass(frozen=True, eq=False)
class Trajectory:
    """A C2 joint trajectory through timed knots.

    A C2 joint trajectory: clamped cubic spline through timed knots.

    Before the first and after the last knot the trajectory rests at that knot.
    """

    times: np.ndarray  # (n_knots,) [s]
    points: np.ndarray  # (n_knots, n) [rad]
    duration: float  # [s]

    def __post_init__(self):
        t = np.asarray(self.times, dtype=float)
        if t.ndim != 1 or t.size < 2 or np.any(np.diff(t) <= 0):
            raise ValueError("trajectory times must be >= 2 increasing values")
        if self.points.shape[0] != t.size:
            raise ValueError("trajectory needs one point per time")
        spline = CubicSpline(t, self.points, bc_type="clamped", axis=0)
        object.__setattr__(self, "_coef", np.ascontiguousarray(spline.c))
        object.__setattr__(self, "_knots", [float(x) for x in t])

    def _segment(self, t: float) -> int | None:
        # Index of the cubic at scalar t, None outside the knots (at rest).
        x = self._knots
        if t < x[0] or t > x[-1]:
            return None
        return min(bisect_right(x, t) - 1, len(x) - 2)

    @property
    def n(self) -> int:
        """Number of joints."""
        return int(self.points.shape[1])

    def evaluate(self, t):
        """Joint values, velocities, accelerations at t.

        ``(q, qd, qdd)`` at time(s) t, each of shape ``t.shape + (n,)``.
        """
        if np.ndim(t) == 0:  # fast path of the integrator's right-hand side
            tt = float(t)
            k = self._segment(tt)
            if k is None:
                rest = self.points[0] if tt < self._knots[0] else self.points[-1]
                zero = np.zeros(self.n)
                return rest.astype(float), zero, zero.copy()
            c3, c2, c1, c0 = self._coef[:, k]
            h = tt - self._knots[k]
            return (((c3 * h + c2) * h + c1) * h + c0,
                    (3.0 * c3 * h + 2.0 * c2) * h + c1, 6.0 * c3 * h + 2.0 * c2)
        t = np.asarray(t, dtype=float)
        x = self.times
        k = np.clip(np.searchsorted(x, t, side="right") - 1, 0, x.size - 2)
        h = np.clip(t, x[0], x[-1]) - x[k]
        moving = ((t >= x[0]) & (t <= x[-1]))[..., None]
        c3, c2, c1, c0 = self._coef[:, k]  # spline.c: highest power first
        h = h[..., None]
        q = ((c3 * h + c2) * h + c1) * h + c0
        qd = (3.0 * c3 * h + 2.0 * c2) * h + c1
        qdd = 6.0 * c3 * h + 2.0 * c2
        return q, np.where(moving, qd, 0.0), np.where(moving, qdd, 0.0)

    def jerk(self, t):
        """Third derivative at t, shape ``t.shape + (n,)`` [rad/s^3].

        Piecewise constant (``6 c3`` of each cubic), zero outside the knots; at a
        knot the value of the segment that starts there.
        """
        if np.ndim(t) == 0:
            k = self._segment(float(t))
            return np.zeros(self.n) if k is None else 6.0 * self._coef[0, k]
        t = np.asarray(t, dtype=float)
        x = self.times
        k = np.clip(np.searchsorted(x, t, side="right") - 1, 0, x.size - 2)
        moving = ((t >= x[0]) & (t <= x[-1]))[..., None]
        return np.where(moving, 6.0 * self._coef[0, k], 0.0)


def spline_trajectory(points, segment_time: float = SEGMENT_TIME_S,
                      hold_start: float = HOLD_START_S,
                      hold_end: float = HOLD_END_S) -> Trajectory:
    """Clamped cubic spline through equally timed points.

    Clamped cubic spline through ``points`` at equal ``segment_time`` spacing.

    Zero velocity at the first and last point; knots at ``hold_start + k *
    segment_time``; the trajectory lasts ``hold_start + (N - 1) segment_time +
    hold_end`` seconds (10 s for the 10 points, Table 6.2 + HOME, with the defaults).
    """
    pts = tf.check_finite(points, "points")
    if pts.ndim != 2 or pts.shape[0] < 2:
        raise ValueError(f"need >= 2 path points of shape (N, n), got {pts.shape}")
    if not (0 < segment_time < np.inf and 0 <= hold_start < np.inf
            and 0 <= hold_end < np.inf):
        raise ValueError("segment_time must be a finite number > 0 s and the holds "
                         f"finite and >= 0 s, got {segment_time}, {hold_start}, "
                         f"{hold_end}")
    times = hold_start + segment_time * np.arange(pts.shape[0])
    return Trajectory(times, pts, float(times[-1] + hold_end))
