"""The paper's motor trajectories, with analytic derivatives."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

CASE1_SPAN_S: tuple[float, float] = (0.0, 2.0 * np.pi)
"""Case 1 time span [s]: one common period of cos 4t, cos 2t and cos t (the paper
prints none)."""
CASE2_SPAN_S: tuple[float, float] = (0.0, 5.0)
"""Case 2 time span [s] (the paper prints none)."""
CASE2_THETA3: tuple[float, float] = (0.1, 0.6)
"""Case 2 theta3(t) = 0.1 e^(0.6 t) [rad]: the paper does not print theta3; rpf uses
the exponential form of theta1 and theta2 (rising from 0.1 to 2.0 rad over 5 s)."""
DEFAULT_SAMPLES: int = 1001


@dataclass(frozen=True, eq=False)
class MotorTrajectory:
    """Motor angles, velocities and accelerations sampled in time.

    Attributes
    ----------
    name : str
        "case 1" or "case 2".
    t : ndarray, shape (N,)
        Time [s].
    q, qd, qdd : ndarray, shape (N, 3)
        Motor coordinates theta1, theta2, theta3 [rad, rad/s, rad/s^2]; the joints
        follow ``q_joint = C @ q`` (joints 3..n equal theta3).
    """

    name: str
    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray

    def joints(self, n_joints: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Joint trajectories (q, qd, qdd), each (N, n_joints)."""
        from rpf.redundant.arm import coupling_matrix

        C = coupling_matrix(n_joints)
        return self.q @ C.T, self.qd @ C.T, self.qdd @ C.T


MAX_SAMPLES: int = 10_000_000
"""Most time samples of a trajectory (a few hundred MB of joint and torque arrays)."""


def _time(span, n_samples: int) -> np.ndarray:
    if (isinstance(n_samples, bool) or not isinstance(n_samples, int | np.integer)
            or not 2 <= n_samples <= MAX_SAMPLES):
        raise ValueError(
            f"n_samples must be an integer in 2..{MAX_SAMPLES} (MAX_SAMPLES), got "
            f"{n_samples!r}"
        )
    t0, t1 = (float(x) for x in span)
    if not (np.isfinite(t0) and np.isfinite(t1) and t1 > t0):
        raise ValueError(f"time span must be finite with end > start, got {span}")
    return np.linspace(t0, t1, int(n_samples))


def case1(n_samples: int = DEFAULT_SAMPLES, span=CASE1_SPAN_S) -> MotorTrajectory:
    """Case 1 (Eqs. 11-13): -0.5 cos 4t, 1 - cos 2t, 3 - 4 cos t.

    Examples
    --------
    >>> tr = case1(3)
    >>> tr.q[0].tolist()
    [-0.5, 0.0, -1.0]
    """
    t = _time(span, n_samples)
    q = np.column_stack([-0.5 * np.cos(4 * t), 1.0 - np.cos(2 * t),
                         3.0 - 4.0 * np.cos(t)])
    qd = np.column_stack([2.0 * np.sin(4 * t), 2.0 * np.sin(2 * t), 4.0 * np.sin(t)])
    qdd = np.column_stack([8.0 * np.cos(4 * t), 4.0 * np.cos(2 * t), 4.0 * np.cos(t)])
    return MotorTrajectory("case 1", t, q, qd, qdd)


def case2(n_samples: int = DEFAULT_SAMPLES, span=CASE2_SPAN_S,
          theta3=CASE2_THETA3) -> MotorTrajectory:
    """Case 2 (Eqs. 13-14): e^(0.7t)/25, e^(0.5t)/3, A e^(b t).

    ``theta3 = (A, b)``; the default is ``CASE2_THETA3`` (not printed in the paper).

    Examples
    --------
    >>> tr = case2(2, span=(0.0, 1.0))
    >>> tr.q[0].round(6).tolist()
    [0.04, 0.333333, 0.1]
    """
    t = _time(span, n_samples)
    amp3, rate3 = (float(x) for x in theta3)
    amps = np.array([1.0 / 25.0, 1.0 / 3.0, amp3])
    rates = np.array([0.7, 0.5, rate3])
    q = amps * np.exp(np.outer(t, rates))
    return MotorTrajectory("case 2", t, q, q * rates, q * rates**2)


def trajectory(case: int, n_samples: int = DEFAULT_SAMPLES) -> MotorTrajectory:
    """The trajectory of paper case 1 or 2 over its documented span."""
    if case == 1:
        return case1(n_samples)
    if case == 2:
        return case2(n_samples)
    raise ValueError(f"case must be 1 or 2, got {case!r}")
