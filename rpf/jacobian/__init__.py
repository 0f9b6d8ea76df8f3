"""Jacobians through Pinocchio and the thesis RPFJM (layer 2).

Every Jacobian here has the rows ``[v; omega]`` (linear first, as Pinocchio) and one
column per joint velocity of the Pinocchio model (the rpf joints, in order). Three
reference frames (``frame=``) are offered, in Pinocchio's sense:

- ``"world"``: the spatial Jacobian in the world frame (Pinocchio ``WORLD``): omega in
  world axes and v the velocity of the body point that is at the world origin;
- ``"local"``: the body Jacobian in the end frame (Pinocchio ``LOCAL``): v the velocity
  of the frame origin and omega, both in the end-frame axes;
- ``"local_world_aligned"``: the classical geometric Jacobian (Pinocchio
  ``LOCAL_WORLD_ALIGNED``, Robotics Toolbox ``jacob0``): v of the frame origin and
  omega, both in world axes.

The world frame is rpf's world (``robot.base`` is the pose of D-H frame 0 in it).
"""

from __future__ import annotations

import math
import weakref

import numpy as np
import pinocchio as pin

from rpf import transforms as tf
from rpf.jacobian._appendix_a import APPENDIX_A_ERRATA, APPENDIX_A_PRINTED
from rpf.jacobian._appendix_bf import (
    APPENDIX_ASSUMPTIONS,
    APPENDIX_BF_ERRATA,
    APPENDIX_PRINTED,
)
from rpf.jacobian.thesis import (
    LENGTHS,
    appendix_theta,
    dh_lengths,
    evaluate_table,
    rpfjm,
    rpfjm_theta,
)
from rpf.model import END_FRAME, FLANGE_FRAME, end_frame_id, model_data
from rpf.robot import Robot

REFERENCE_FRAMES: dict[str, pin.ReferenceFrame] = {
    "world": pin.ReferenceFrame.WORLD,
    "local": pin.ReferenceFrame.LOCAL,
    "local_world_aligned": pin.ReferenceFrame.LOCAL_WORLD_ALIGNED,
}
"""Names accepted by ``frame=`` and the Pinocchio reference frame they mean."""


# the previous call: weakref(robot), frame, link, model, data, frame id, q shape,
# Pinocchio reference frame
_LAST: list = [lambda: None, None, None, None, None, None, None, None]
_FLOAT = np.dtype(np.float64)
_isfinite = math.isfinite
_BY_KEY: dict[tuple, tuple] = {}  # (id(robot), frame, link) -> the same entries


def _reference(frame: str) -> pin.ReferenceFrame:
    if frame not in REFERENCE_FRAMES:
        raise ValueError(f"frame must be one of {sorted(REFERENCE_FRAMES)}, "
                         f"got {frame!r}")
    return REFERENCE_FRAMES[frame]


def jacobian(robot, q, *, frame: str = "world", link: str = END_FRAME):
    """Geometric Jacobian of a frame of the robot by Pinocchio.

    Parameters
    ----------
    robot : Robot or pinocchio.Model or (Model, Data)
        Any rpf robot (RPF or not), or a Pinocchio model such as
        ``rpf.model.load_example_robot("ur5")`` (give its end frame as ``link``).
    q : array_like, shape (nq,) or (N, nq)
        Joint values [rad] of the Pinocchio model (``robot.n`` joints, or the
        actuated coordinates of a coupled robot).
    frame : {"world", "local", "local_world_aligned"}
        Reference frame, see the module docstring.
    link : str
        Frame name: ``"tool0"`` (``robot.fk``, default), ``"flange"`` (D-H frame n),
        ``"link3"`` (D-H frame 3), ...

    Returns
    -------
    ndarray, shape (6, nv) or (N, 6, nv)
        Rows [v; omega] [m/s, rad/s] per unit joint rate.

    Examples
    --------
    >>> import numpy as np
    >>> from rpf import load_robot
    >>> J = jacobian(load_robot("abb_irb1400"), np.zeros(6), frame="local")
    >>> J.shape
    (6, 6)
    """
    last = _LAST
    if not (last[1] is frame and last[2] is link and last[0]() is robot):
        entry = _BY_KEY.get((id(robot), frame, link))  # an earlier call's set-up
        if entry is not None and entry[0]() is robot:
            last[:] = entry
        else:
            last = None
    if (last is not None and type(q) is np.ndarray and q.shape == last[6]
            and q.dtype is _FLOAT and _isfinite(sum(q.tolist()))):
        # the hot path: the robot, frame and link of the previous call, one
        # float64 q; the checks are as cheap as they get
        return pin.computeFrameJacobian(last[3], last[4], q, last[5], last[7])
    ref = _reference(frame)
    model, data = model_data(robot)
    fid = end_frame_id(model, link)
    if isinstance(robot, Robot):
        key = (id(robot), frame, link)
        _LAST[:] = _BY_KEY[key] = (
            weakref.ref(robot, lambda _, k=key, d=_BY_KEY: d.pop(k, None)), frame,
            link, model, data, fid, (model.nq,), ref)
    arr = np.asarray(q)
    if arr.dtype == _FLOAT and arr.shape == (model.nq,) and np.isfinite(arr).all():
        # computeFrameJacobian returns a new array (it owns its data)
        return pin.computeFrameJacobian(model, data, arr, fid, ref)
    q = tf.check_finite(q, "q", (..., model.nq))
    flat = q.reshape(-1, model.nq)
    out = np.empty((flat.shape[0], 6, model.nv))
    for k, qk in enumerate(flat):
        out[k] = pin.computeFrameJacobian(model, data, qk, fid, ref)
    return out.reshape(q.shape[:-1] + (6, model.nv))


def jacobian_world(robot: Robot, q, link: str = END_FRAME) -> np.ndarray:
    """Spatial Jacobian in the world frame (Pinocchio WORLD)."""
    return jacobian(robot, q, frame="world", link=link)


def jacobian_local(robot: Robot, q, link: str = END_FRAME) -> np.ndarray:
    """Body Jacobian in the end frame (Pinocchio LOCAL)."""
    return jacobian(robot, q, frame="local", link=link)


def jacobian_aligned(robot: Robot, q, link: str = END_FRAME) -> np.ndarray:
    """Geometric Jacobian of the end frame in world axes."""
    return jacobian(robot, q, frame="local_world_aligned", link=link)


__all__ = [
    "APPENDIX_ASSUMPTIONS", "APPENDIX_A_ERRATA", "APPENDIX_A_PRINTED",
    "APPENDIX_BF_ERRATA", "APPENDIX_PRINTED", "END_FRAME", "FLANGE_FRAME", "LENGTHS",
    "REFERENCE_FRAMES", "appendix_theta", "dh_lengths", "evaluate_table", "jacobian",
    "jacobian_aligned", "jacobian_local", "jacobian_world", "rpfjm", "rpfjm_theta",
]
