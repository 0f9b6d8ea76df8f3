"""Joints 2 and 3 of an RPF arm as a planar 2R chain.

With joint 1 at theta1 = 0 and the wrist joints fixed, a point of the arm has, in
D-H frame 0, the coordinates ``(w, l, h)``: ``w`` along x1 (horizontal, radial),
``l`` along -K1 z1 (lateral, constant) and ``h`` along z0 (height), with::

    (w, h) = (a1, d1) + diag(1, K1) R(theta2) [(a2, 0) + R(K2 theta3) u]

where R is a planar rotation and ``u`` the in-plane position of the point relative
to the axis of joint 3 (with the y sign K2), obtained from the D-H matrices
(standard D-H with alpha2 in {0, pi} and alpha1 = +-pi/2).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rpf.robot import Robot

POINTS: tuple[str, ...] = ("wrist", "flange", "tool")
"""Points whose envelope can be computed: wrist centre, flange (D-H frame 6), tool."""


@dataclass(frozen=True)
class ArmPlane:
    """Planar 2R model of joints 2 and 3 for one arm point."""

    origin: np.ndarray  # (2,) (a1, d1) [m]: joint-2 axis in the (w, h) plane
    k1: int
    k2: int
    a2: float  # [m]
    u: np.ndarray  # (2,) [m]
    lateral: float  # l [m]
    sign: np.ndarray  # (2,) joint signs of joints 2, 3
    offset: np.ndarray  # (2,) theta offsets of joints 2, 3 [rad]
    lower: np.ndarray  # (2,) limits of q2, q3 [rad]
    upper: np.ndarray

    def forward(self, q2, q3) -> np.ndarray:
        """Arm-plane coordinates (w, h) [m] at joint values q2, q3.

        q2, q3 broadcast [rad]; returns (..., 2).
        """
        t2 = self.sign[0] * np.asarray(q2, float) + self.offset[0]
        t3 = self.sign[1] * np.asarray(q3, float) + self.offset[1]
        phi = t2 + self.k2 * t3
        x = self.a2 * np.cos(t2) + self.u[0] * np.cos(phi) - self.u[1] * np.sin(phi)
        y = self.a2 * np.sin(t2) + self.u[0] * np.sin(phi) + self.u[1] * np.cos(phi)
        return np.stack([self.origin[0] + x, self.origin[1] + self.k1 * y], axis=-1)

    def inverse(self, wh) -> np.ndarray:
        """Both (q2, q3) branches that reach (w, h).

        Returns (..., 2, 2) [rad], NaN where (w, h) is out of reach.

        Joint values are not yet limited; see ``reachable``.
        """
        wh = np.asarray(wh, float)
        tx = wh[..., 0] - self.origin[0]
        ty = self.k1 * (wh[..., 1] - self.origin[1])
        L2 = float(np.hypot(*self.u))
        gamma = float(np.arctan2(self.u[1], self.u[0]))
        r2 = tx**2 + ty**2
        cb = (r2 - self.a2**2 - L2**2) / (2.0 * self.a2 * L2)
        with np.errstate(invalid="ignore"):
            beta = np.arccos(np.where(np.abs(cb) <= 1.0, cb, np.nan))
        out = np.empty(wh.shape[:-1] + (2, 2))
        for k, b in enumerate((beta, -beta)):
            elbow = np.arctan2(L2 * np.sin(b), self.a2 + L2 * np.cos(b))
            t2 = np.arctan2(ty, tx) - elbow
            t3 = self.k2 * (b - gamma)
            out[..., k, 0] = (t2 - self.offset[0]) * self.sign[0]
            out[..., k, 1] = (t3 - self.offset[1]) * self.sign[1]
        return out

    def reachable(self, wh) -> np.ndarray:
        """True where (w, h) is reached within the joint limits.

        Limits of q2 and q3 are compared modulo 2 pi.
        """
        q = self.inverse(wh)
        two_pi = 2.0 * np.pi
        with np.errstate(invalid="ignore"):
            shifted = self.lower + np.mod(q - self.lower, two_pi)
            ok = np.all(shifted <= self.upper + 1e-12, axis=-1)
        return np.any(ok & ~np.isnan(q).any(axis=-1), axis=-1)

    def max_reach(self, n: int = 20001) -> float:
        """Largest distance from the joint-2 axis within the limits.

        The distance depends on q3 only: ``a2^2 + |u|^2 + 2 a2 |u| cos(beta)`` with
        ``beta = K2 theta3 + atan2(u_y, u_x)``; the stretch beta = 0 counts when a
        q3 inside the limits (mod 2 pi) reaches it.
        """
        hi = min(self.upper[1], self.lower[1] + 2.0 * np.pi)
        q3 = np.linspace(self.lower[1], hi, n)
        gamma = np.arctan2(self.u[1], self.u[0])
        q3_stretch = (-self.k2 * gamma - self.offset[1]) * self.sign[1]
        q3_stretch = self.lower[1] + np.mod(q3_stretch - self.lower[1], 2.0 * np.pi)
        if q3_stretch <= hi:
            q3 = np.append(q3, q3_stretch)
        p = self.forward(np.full_like(q3, self.lower[0]), q3) - self.origin
        return float(np.max(np.hypot(p[:, 0], p[:, 1])))


def arm_plane(robot: Robot, point: str = "wrist", wrist_q=None) -> ArmPlane:
    """The ``ArmPlane`` of the wrist centre, flange or tool point.

    ``wrist_q`` (q4, q5, q6) [rad] fixes the wrist for the flange and tool points;
    default: the joint values with theta4 = theta5 = theta6 = 0 (wrist stretched).
    """
    if not isinstance(robot, Robot):
        raise TypeError(f"robot must be an rpf.Robot (rpf.load_robot(name)), got "
                        f"{type(robot).__name__}")
    robot.check_rpf()
    if point not in POINTS:
        raise ValueError(f"point must be one of {POINTS}, got {point!r}")
    K1, K2 = robot.K[0], robot.K[1]
    q = np.zeros(6)
    if wrist_q is None:
        q[3:] = -robot.theta_offset[3:] * robot.joint_sign[3:]
    else:
        from rpf import transforms as tf

        q[3:] = tf.check_finite(wrist_q, "wrist_q", (3,))
    A = robot.dh_matrices(q)
    if point == "wrist":
        p3 = A[3][:3, 3]  # origin of frame 4 = wrist centre, in frame 3
    else:
        T = A[3] @ A[4] @ A[5] @ (robot.tool if point == "tool" else np.eye(4))
        p3 = T[:3, 3]
    ca, sa = np.cos(robot.alpha[2]), np.sin(robot.alpha[2])
    m = np.array([robot.a[2] + p3[0], p3[1] * ca - p3[2] * sa, p3[1] * sa + p3[2] * ca])
    p2z = m[2] + robot.d[2]
    lateral = -K1 * (robot.d[1] + K2 * p2z)
    return ArmPlane(
        origin=np.array([robot.a[0], robot.d[0]]), k1=K1, k2=K2, a2=float(robot.a[1]),
        u=np.array([m[0], K2 * m[1]]), lateral=float(lateral),
        sign=robot.joint_sign[1:3].copy(), offset=robot.theta_offset[1:3].copy(),
        lower=robot.lower[1:3].copy(), upper=robot.upper[1:3].copy(),
    )
