"""URDF import on other vendors' files: the arms of example-robot-data (BSD-3-Clause).

Universal Robots UR3/5/10, Franka Panda, Kinova Jaco, UFactory xArm 7, Unitree Z1,
SO-100/101, Blue Robotics Reach Bravo 7, PAL Talos arm and small test chains, each
read with ``rpf.from_urdf`` and compared with Pinocchio run on the same file: FK of
the chain, and where no side branch is left out, mass matrix and inverse dynamics.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest

import rpf
from rpf.formats.urdf_import import import_urdf

pin = pytest.importorskip("pinocchio")
erd = pytest.importorskip("example_robot_data.robots_loader")

ARMS = ("ur3_limited", "ur5", "ur10", "panda", "kinova", "xarm7", "z1", "so100",
        "so101", "bravo7_no_ee", "talos_arm", "double_pendulum",
        "double_pendulum_continuous", "finger_edu", "asr_twodof")
ATOL_FK = 1e-9
"""FK against Pinocchio on the original file [m]."""
RTOL_DYN = 1e-10
"""Mass matrix and inverse dynamics relative to Pinocchio."""
MAX_RANGE_RAD = 3.0
"""Random q within the limits clipped to +-this [rad]."""


def _path(name: str) -> str:
    loader = erd.ROBOTS[name]
    sub = f"{loader.path}/{loader.urdf_subpath}/{loader.urdf_filename}"
    return f"{erd.getModelPath(sub)}/{sub}"


def _pin_config(model, joints, q, qd=None):
    qp = pin.neutral(model)
    v = np.zeros(model.nv)
    for k, name in enumerate(joints):
        jm = model.joints[model.getJointId(name)]
        if jm.nq == 2:  # continuous joint: (cos, sin)
            qp[jm.idx_q:jm.idx_q + 2] = np.cos(q[k]), np.sin(q[k])
        else:
            qp[jm.idx_q] = q[k]
        if qd is not None:
            v[jm.idx_v] = qd[k]
    return qp, v


@pytest.mark.parametrize("name", ARMS)
def test_from_urdf_other_vendors_fk_and_dynamics_equal_pinocchio(name, rng):
    path = _path(name)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # side branches (fingers), 0/0 limits
        res = import_urdf(path)
    robot = res.robot
    model = pin.buildModelFromUrdf(path)
    data = model.createData()
    fb, ft = model.getFrameId(res.base_link), model.getFrameId(res.tip_link)
    lo = np.maximum(robot.lower, -MAX_RANGE_RAD)
    hi = np.minimum(robot.upper, MAX_RANGE_RAD)
    for q in rng.uniform(lo, hi, (20, robot.n)):
        qp, _ = _pin_config(model, res.joints, q)
        pin.framesForwardKinematics(model, data, qp)
        T = (data.oMf[fb].inverse() * data.oMf[ft]).homogeneous
        np.testing.assert_allclose(robot.fk(q), T, atol=ATOL_FK)
    if res.side_branches or model.nv != robot.n or res.base_link != model.frames[
            1].name or robot.inertials is None:
        return  # Pinocchio's model holds bodies the chain leaves out
    idx = [model.joints[model.getJointId(j)].idx_v for j in res.joints]
    for q in rng.uniform(lo, hi, (3, robot.n)):
        qd, qdd = rng.normal(0.0, 1.0, (2, robot.n))
        qp, v = _pin_config(model, res.joints, q, qd)
        _, a = _pin_config(model, res.joints, q, qdd)
        M = pin.crba(model, data, qp)
        M = (np.triu(M) + np.triu(M, 1).T)[np.ix_(idx, idx)]
        tau = pin.rnea(model, data, qp, v, a)[idx]
        M_rpf = rpf.dynamics.mass_matrix(robot, q)
        tau_rpf = rpf.dynamics.inverse_dynamics(robot, q, qd, qdd)
        assert np.abs(M_rpf - M).max() <= RTOL_DYN * np.abs(M).max()
        assert np.abs(tau_rpf - tau).max() <= RTOL_DYN * np.abs(tau).max()


def test_from_urdf_ur5_is_non_rpf_with_reason():
    robot = rpf.from_urdf(_path("ur5"))
    assert robot.n == 6 and not robot.is_rpf
    with pytest.raises(rpf.NotRPFError):
        rpf.ik.solve(robot, robot.fk(np.zeros(6)))


def test_from_urdf_panda_warns_about_fingers():
    from rpf.formats.urdf_import import SideBranchWarning

    with pytest.warns(SideBranchWarning, match="panda_finger_joint1"):
        res = import_urdf(_path("panda"))
    assert res.robot.n == 7 and res.tip_link == "panda_hand_tcp"
