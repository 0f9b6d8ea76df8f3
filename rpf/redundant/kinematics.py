"""Coupled planar arm kinematics: FK, all IK solutions, workspace.

With ``q = (t1, t2, p, p, ..., p)`` the end point in the arm plane is
``w = e^{i t2} f(p)``, ``f(p) = sum_k l_{k+1} e^{i k p}``, so ``|w|`` depends on
``p`` alone: ``|f(p)|^2 = c_0 + 2 sum_m c_m cos(m p)`` with ``c_m = sum_k l_k l_{k+m}``,
a polynomial of degree L-1 in ``cos p`` (Chebyshev form). Solving it gives every
``p``; ``t2`` follows from the argument of ``w`` and ``t1`` from the horizontal offset.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.polynomial import chebyshev as cheb

from rpf import transforms as tf
from rpf.redundant.arm import coupling_matrix, planar_geometry
from rpf.robot import Robot

IK_ACCEPT_TOL_M: float = 1e-10
"""Largest FK position error [m] of a returned IK solution."""
ROOT_IMAG_TOL: float = 1e-6
"""Largest imaginary part of a cos(p) root taken as real (double roots at the
workspace boundary come out slightly complex)."""
ROOT_REAL_TOL: float = 1e-9
"""How far outside [-1, 1] a real cos(p) root may be (clipped)."""
DUPLICATE_TOL_RAD: float = 1e-9
"""Solutions closer than this (all three angles) are one solution."""
NEWTON_STEPS: int = 3


def fk_motor(robot: Robot, q_motor) -> np.ndarray:
    """End pose (4, 4) or (N, 4, 4) from the motor angles [rad]."""
    q_motor = tf.check_finite(q_motor, "q_motor", (..., 3))
    return robot.fk(q_motor @ coupling_matrix(robot.n).T)


def _base_position(robot: Robot, p) -> np.ndarray:
    p = tf.check_finite(p, "target position", (3,))
    T_inv = tf.invert_pose(robot.base)
    return T_inv[:3, :3] @ p + T_inv[:3, 3]


def _series(lengths: np.ndarray) -> np.ndarray:
    """Chebyshev coefficients of |f(p)|^2 in x = cos p."""
    L = len(lengths)
    c = np.array([np.dot(lengths[: L - m], lengths[m:]) for m in range(L)])
    c[1:] *= 2.0
    return c


def _f(lengths: np.ndarray, p) -> np.ndarray:
    k = np.arange(len(lengths))
    return np.exp(1j * np.multiply.outer(np.asarray(p, float), k)) @ lengths


@dataclass(frozen=True)
class PlanarWorkspace:
    """Reachable set of the coupled arm (no joint limits).

    A point at horizontal distance ``h`` from the base axis and height ``z`` (base
    frame) is reachable iff ``h >= offset`` and
    ``rho_min <= sqrt(h^2 - offset^2 + z^2) <= rho_max``.
    """

    rho_min: float  # [m] smallest in-plane distance from the shoulder axis
    rho_max: float  # [m] largest, sum of the link lengths
    offset: float  # [m]

    def contains(self, points, base=None) -> np.ndarray:
        """Bool mask of reachable points (..., 3) [m].

        Points are in the base frame, or in the world when ``base`` is given."""
        pts = np.asarray(points, float)
        if base is not None:
            T_inv = tf.invert_pose(base)
            pts = pts @ T_inv[:3, :3].T + T_inv[:3, 3]
        h2 = pts[..., 0] ** 2 + pts[..., 1] ** 2
        rho2 = h2 - self.offset**2 + pts[..., 2] ** 2
        return (h2 >= self.offset**2) & (rho2 >= self.rho_min**2) & (
            rho2 <= self.rho_max**2)


def workspace(robot: Robot) -> PlanarWorkspace:
    """Workspace radii of the coupled arm (extrema of ``|f(p)|``).

    Examples
    --------
    >>> from rpf.redundant.arm import paper_design
    >>> ws = workspace(paper_design("proposed").robot())
    >>> round(ws.rho_max, 6)
    0.85
    """
    lengths, offset = planar_geometry(robot)
    s = _series(lengths)
    # d|f|^2/dp = -sin p * sum_m m s_m U_{m-1}(cos p): extrema at p = 0, pi and the
    # roots of the U-series, written here via the derivative of the T-series.
    cands = [1.0, -1.0]
    deriv = cheb.chebder(s)
    if len(deriv) > 1:
        r = cheb.chebroots(deriv)
        cands += [float(x.real) for x in r if abs(x.imag) < ROOT_IMAG_TOL
                  and abs(x.real) <= 1.0]
    values = np.sqrt(np.maximum(cheb.chebval(np.array(cands), s), 0.0))
    return PlanarWorkspace(float(values.min()), float(values.max()), offset)


@dataclass(frozen=True)
class PositionIK:
    """All motor-angle solutions for one end-point position.

    Attributes
    ----------
    target : ndarray, shape (3,)
        Requested position [m] (world frame).
    q : ndarray, shape (k, 3)
        Motor angles [rad] wrapped to (-pi, pi]; k = 0 when unreachable.
    error : ndarray, shape (k,)
        FK position error of each solution [m].
    base_free : bool
        True when theta1 is arbitrary (zero offset, point on the base axis);
        theta1 = 0 is returned.
    """

    target: np.ndarray
    q: np.ndarray
    error: np.ndarray
    base_free: bool = False

    @property
    def reachable(self) -> bool:
        """True when at least one solution exists."""
        return self.q.shape[0] > 0


def _plane_solutions(lengths: np.ndarray, w: complex) -> list[tuple[float, float]]:
    """All (theta2, p) with e^{i theta2} f(p) = w."""
    s = _series(lengths)
    g = s.copy()
    g[0] -= abs(w) ** 2
    dg = cheb.chebder(g)
    out = []
    for root in cheb.chebroots(g) if len(g) > 1 else []:
        if abs(root.imag) > ROOT_IMAG_TOL or abs(root.real) > 1.0 + ROOT_REAL_TOL:
            continue
        x = float(root.real)
        for _ in range(NEWTON_STEPS):
            slope = cheb.chebval(x, dg)
            if slope == 0.0:
                break
            x_new = x - cheb.chebval(x, g) / slope
            if not np.isfinite(x_new) or abs(x_new - x) > 1e-3:
                break
            x = x_new
        p0 = float(np.arccos(np.clip(x, -1.0, 1.0)))
        for p in (p0, -p0):
            t2 = float(np.angle(w) - np.angle(_f(lengths, p)))
            out.append((t2, p))
    return out


FAR_OUT_FACTOR: float = 2.0
"""Targets farther than this times the summed link lengths from joint 2 in the arm
plane are out of reach without solving (the reach is at most the sum; the factor
keeps a margin and avoids overflow in the polynomial for absurd targets)."""


def solve_position(robot: Robot, position) -> PositionIK:
    """Every motor-angle set putting the end point at ``position``.

    Parameters
    ----------
    robot : Robot
        A planar arm of ``rpf.redundant`` (coupled or not: joints 3..n move together).
    position : array_like, shape (3,)
        Target end point [m] in the world frame.

    Returns
    -------
    PositionIK
        Up to 4 (L - 1) solutions (L planar links); none when out of reach.

    Examples
    --------
    >>> from rpf.redundant.arm import paper_design
    >>> r = paper_design("proposed").robot()
    >>> sol = solve_position(r, fk_motor(r, [0.3, 0.4, -0.5])[:3, 3])
    >>> sol.reachable, bool(sol.error.max() < 1e-10)
    (True, True)
    """
    lengths, offset = planar_geometry(robot)
    target = np.array(tf.check_finite(position, "position", (3,)), float)
    px, py, pz = _base_position(robot, target)
    with np.errstate(over="ignore"):  # an absurd target: inf, then out of reach
        h2 = px * px + py * py
    base_free = False
    if h2 < offset**2:
        return PositionIK(target, np.empty((0, 3)), np.empty(0))
    x_plane = np.sqrt(max(h2 - offset**2, 0.0))
    if not np.hypot(x_plane, pz) <= FAR_OUT_FACTOR * np.abs(lengths).sum():
        return PositionIK(target, np.empty((0, 3)), np.empty(0))  # also overflow
    if h2 == 0.0:  # zero offset and a point on the base axis: theta1 is free
        base_free = True
        branches = [(0.0, 0.0)]
    else:
        branches = [(float(np.arctan2(py, px) - np.arctan2(-offset, X)), X)
                    for X in {x_plane, -x_plane}]
    cands = []
    for t1, X in branches:
        for t2, p in _plane_solutions(lengths, complex(X, pz)):
            cands.append(tf.wrap_to_pi(np.array([t1, t2, p])))
    q, err = [], []
    for qm in cands:
        if any(np.abs(tf.wrap_to_pi(qm - other)).max() < DUPLICATE_TOL_RAD
               for other in q):
            continue
        e = float(np.linalg.norm(fk_motor(robot, qm)[:3, 3] - target))
        if e <= IK_ACCEPT_TOL_M:
            q.append(qm)
            err.append(e)
    order = np.lexsort(np.array(q).T[::-1]) if q else []
    return PositionIK(target, np.array(q).reshape(-1, 3)[order],
                      np.array(err)[order], base_free)


def solve_position_numeric(robot: Robot, position, q0, *, tol_m: float = 1e-12):
    """Motor angles from a start ``q0`` by least squares, or None.

    A local solver used to check ``solve_position``; returns None when it ends farther
    than ``tol_m`` [m] from the target.
    """
    from scipy.optimize import least_squares

    target = tf.check_finite(position, "position", (3,))
    res = least_squares(lambda qm: fk_motor(robot, qm)[:3, 3] - target,
                        tf.check_finite(q0, "q0", (3,)), xtol=1e-15, ftol=1e-15,
                        gtol=1e-15, method="lm")
    if np.linalg.norm(res.fun) > tol_m:
        return None
    return tf.wrap_to_pi(res.x)
