"""Numerical IK with Pinocchio: damped least squares on SE(3)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from rpf import transforms as tf
from rpf.model import END_FRAME, build_model, end_frame_id
from rpf.robot import Robot

NUMERIC_TOL_POS_M: float = 1e-10
"""Convergence: translation part of ``log6`` [m]."""
NUMERIC_TOL_ROT_RAD: float = 1e-10
"""Convergence: rotation part of ``log6`` [rad]."""
MIN_DAMPING: float = 1e-12
"""Smallest Levenberg-Marquardt damping (keeps J J^T + lambda I invertible)."""
ERROR_DAMPING: float = 1e-3
"""Damping grows as ``ERROR_DAMPING * |e|^2`` far from the target (LM schedule)."""
MAX_STEP_RAD: float = 0.5
"""Largest joint step [rad] per iteration (trust region)."""


@dataclass(frozen=True, eq=False)
class NumericIKResult:
    """Outcome of `solve_numeric`.

    Attributes
    ----------
    q : ndarray, shape (nq,)
        Final joint values [rad].
    converged : bool
        Both error parts below their tolerances.
    iterations : int
        Iterations used.
    error_pos : float
        Final position error [m].
    error_rot : float
        Final orientation error [rad].
    """

    q: np.ndarray
    converged: bool
    iterations: int
    error_pos: float
    error_rot: float


def _model_of(robot_or_model, data):
    if isinstance(robot_or_model, Robot):
        return build_model(robot_or_model)
    if isinstance(robot_or_model, tuple) and len(robot_or_model) == 2:
        return robot_or_model
    if isinstance(robot_or_model, pin.Model):
        return robot_or_model, (robot_or_model.createData() if data is None else data)
    raise TypeError(
        "robot_or_model must be an rpf.Robot, a pinocchio.Model or a (model, data) "
        f"pair, got {type(robot_or_model).__name__}"
    )


def solve_numeric(robot_or_model, T, q0, *, frame: str = END_FRAME, data=None,
                  max_iter: int = 200, tol_pos: float = NUMERIC_TOL_POS_M,
                  tol_rot: float = NUMERIC_TOL_ROT_RAD,
                  respect_limits: bool = True) -> NumericIKResult:
    """Solve IK numerically (Levenberg-Marquardt on SE(3)).

    Parameters
    ----------
    robot_or_model : Robot, pinocchio.Model or (Model, Data)
        An rpf robot (its model from ``rpf.model.build_model``) or a raw model such
        as ``rpf.model.load_example_robot("ur5")``.
    T : ndarray, shape (4, 4)
        Target pose of ``frame`` in the model's world frame [m].
    q0 : ndarray, shape (nq,)
        Start joint values [rad].
    frame : str
        Frame to place ("tool0" = ``robot.fk`` for rpf robots).
    data : pinocchio.Data, optional
        Work data for a raw model.
    max_iter : int
        Iteration budget.
    tol_pos, tol_rot : float
        Convergence tolerances of the ``log6`` error [m], [rad].
    respect_limits : bool
        Project every iterate onto the model's position limits.

    Returns
    -------
    NumericIKResult

    Notes
    -----
    The error is ``e = log6(oMf^-1 oMdes)`` (local frame); its Jacobian is
    ``-Jlog6(iMd^-1) J_local`` with the frame Jacobian in the LOCAL frame, and the
    step ``dq = -J^T (J J^T + lambda I)^-1 e`` uses the damping
    ``lambda = MIN_DAMPING + ERROR_DAMPING |e|^2``, capped at ``MAX_STEP_RAD``.
    One start gives one solution; use several starts (or the closed form) for all.
    """
    model, data = _model_of(robot_or_model, data)
    fid = end_frame_id(model, frame)
    T = tf.repair_pose(T, "T")
    if T.shape != (4, 4):
        raise ValueError(f"T must have shape (4, 4), got {T.shape}")
    q = tf.check_finite(q0, "q0", (model.nq,)).copy()
    if max_iter < 1:
        raise ValueError(f"max_iter must be >= 1, got {max_iter}")
    oMdes = pin.SE3(T[:3, :3].copy(), T[:3, 3].copy())
    lo, hi = model.lowerPositionLimit, model.upperPositionLimit
    clip = respect_limits and model.nq == model.nv
    if clip:
        q = np.clip(q, lo, hi)
    converged, it = False, 0
    for it in range(1, max_iter + 1):  # noqa: B007 (it is reported)
        pin.framesForwardKinematics(model, data, q)
        iMd = data.oMf[fid].actInv(oMdes)
        err = pin.log6(iMd).vector
        if np.linalg.norm(err[:3]) < tol_pos and np.linalg.norm(err[3:]) < tol_rot:
            converged = True
            break
        J = pin.computeFrameJacobian(model, data, q, fid, pin.LOCAL)
        J = -pin.Jlog6(iMd.inverse()) @ J
        lam = MIN_DAMPING + ERROR_DAMPING * float(err @ err)
        dq = -J.T @ np.linalg.solve(J @ J.T + lam * np.eye(6), err)
        step = np.abs(dq).max()
        if step > MAX_STEP_RAD:
            dq *= MAX_STEP_RAD / step
        q = pin.integrate(model, q, dq)
        if clip:
            q = np.clip(q, lo, hi)
    pin.framesForwardKinematics(model, data, q)
    M = data.oMf[fid]
    e_pos = float(np.linalg.norm(M.translation - T[:3, 3]))
    e_rot = float(tf.rotation_angle_between(M.rotation, T[:3, :3]))
    return NumericIKResult(q, converged, it, e_pos, e_rot)
