"""URDF import against Pinocchio run on the original ROS-Industrial files.

Data: tests/data/ros_industrial (ros-industrial/fanuc 8fee5e30, ros-industrial/
kuka_experimental e78bbd15; BSD-3-Clause and Apache-2.0, see its README).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import rpf
from rpf.errors import NotRPFError
from rpf.formats.urdf_import import import_urdf

pin = pytest.importorskip("pinocchio")

DATA = Path(__file__).resolve().parent / "data" / "ros_industrial"
URDFS = sorted(p.name for p in (DATA / "urdf").glob("*.urdf"))
RPF_URDFS = [u for u in URDFS if not u.startswith("lbr_iiwa")]
ATOL_FK = 1e-9
"""Acceptance: FK against Pinocchio on the original file [m] and rotation entries."""
ATOL_IK = 1e-9
"""Acceptance: every valid IK row reproduces the pose [m] / rotation entries."""
ATOL_Q_RAD = 1e-7
"""The generating q is among the IK rows (wrapped difference) [rad]; looser than the
pose tolerance because joint angles near a wrist singularity are ill-conditioned."""
RTOL_DYN = 1e-10
"""Acceptance: mass matrix and inverse dynamics relative to Pinocchio."""
N_Q = 50


def _pin_model(path):
    model = pin.buildModelFromUrdf(str(path))
    return model, model.createData()


def _pin_q(model, joints, q):
    qp = pin.neutral(model)
    for k, name in enumerate(joints):
        qp[model.joints[model.getJointId(name)].idx_q] = q[k]
    return qp


def _pin_fk(model, data, frame, qp):
    pin.framesForwardKinematics(model, data, qp)
    return data.oMf[model.getFrameId(frame)].homogeneous.copy()


@pytest.mark.parametrize("urdf", URDFS)
def test_from_urdf_fk_equals_pinocchio_on_original(urdf, rng):
    res = import_urdf(DATA / "urdf" / urdf)
    robot = res.robot
    model, data = _pin_model(DATA / "urdf" / urdf)
    assert res.tip_link == "tool0"
    qs = rng.uniform(robot.lower, robot.upper, (N_Q, robot.n))
    for q in qs:
        T_pin = _pin_fk(model, data, res.tip_link, _pin_q(model, res.joints, q))
        np.testing.assert_allclose(robot.fk(q), T_pin, atol=ATOL_FK)
    np.testing.assert_allclose(robot.fk(qs), [robot.fk(q) for q in qs], atol=1e-15)


@pytest.mark.parametrize("urdf", URDFS)
def test_from_urdf_limits_are_the_urdf_limits(urdf):
    import xml.etree.ElementTree as ET

    res = import_urdf(DATA / "urdf" / urdf)
    root = ET.parse(DATA / "urdf" / urdf).getroot()
    limits = {
        j.get("name"): j.find("limit") for j in root.iter("joint")
        if j.get("type") == "revolute"
    }
    for k, name in enumerate(res.joints):
        lim = limits[name]
        assert res.robot.lower[k] == float(lim.get("lower"))
        assert res.robot.upper[k] == float(lim.get("upper"))
        assert res.robot.velocity_limit[k] == float(lim.get("velocity"))
        assert res.robot.effort_limit[k] == np.inf  # the files give effort="0"


@pytest.mark.parametrize("urdf", RPF_URDFS)
def test_from_urdf_rpf_sample_ik_returns_generating_q(urdf, rng):
    robot = rpf.from_urdf(DATA / "urdf" / urdf)
    assert robot.is_rpf and robot.n == 6
    for q in rng.uniform(robot.lower, robot.upper, (N_Q, 6)):
        T = robot.fk(q)
        sol = rpf.ik.solve(robot, T)
        assert sol.valid.any()
        for row in sol.q[sol.valid]:
            np.testing.assert_allclose(robot.fk(row), T, atol=ATOL_IK)
        wrapped = np.abs(np.angle(np.exp(1j * (sol.q[sol.valid] - q))))
        assert (wrapped.max(axis=1) < ATOL_Q_RAD).any(), q


def test_from_urdf_kinds_of_the_sample():
    kinds = {u: rpf.from_urdf(DATA / "urdf" / u).kind for u in RPF_URDFS}
    assert kinds == {
        "kr10r1420.urdf": "puma", "kr16_2.urdf": "puma", "kr6r700sixx.urdf": "puma",
        "lrmate200ib.urdf": "fanuc", "m10ia.urdf": "fanuc", "m16ib20.urdf": "fanuc",
    }


def test_from_urdf_lbr_iiwa_is_non_rpf_with_reason(rng):
    res = import_urdf(DATA / "urdf" / "lbr_iiwa_14_r820.urdf")
    robot = res.robot
    assert robot.n == 7 and not robot.is_rpf
    reason = getattr(robot, "rpf_reason", "") or next(
        c.text for c in res.checks if not c.ok
    )
    assert "7" in reason or "joint" in reason
    with pytest.raises(NotRPFError):
        rpf.ik.solve(robot, robot.fk(np.zeros(7)))
    with pytest.raises(NotRPFError):
        _ = robot.K
    model, data = _pin_model(DATA / "urdf" / "lbr_iiwa_14_r820.urdf")
    for _ in range(5):
        q = rng.uniform(0.8 * robot.lower, 0.8 * robot.upper)
        q0 = np.clip(q + rng.normal(0.0, 0.2, 7), robot.lower, robot.upper)
        out = rpf.ik.solve_numeric(robot, robot.fk(q), q0)
        assert out.converged
        T_pin = _pin_fk(model, data, "tool0", _pin_q(model, res.joints, out.q))
        np.testing.assert_allclose(T_pin, robot.fk(q), atol=1e-6)


def _assert_dynamics_equal_pinocchio(res, model, data, rng, n_states):
    """rpf's M and tau of the imported robot equal Pinocchio on the original file."""
    robot = res.robot
    for _ in range(n_states):
        q = rng.uniform(robot.lower, robot.upper)
        qd, qdd = rng.normal(0.0, 1.0, (2, robot.n))
        qp = _pin_q(model, res.joints, q)
        M_pin = pin.crba(model, data, qp)
        M_pin = np.triu(M_pin) + np.triu(M_pin, 1).T
        tau_pin = pin.rnea(model, data, qp, qd, qdd)
        M = rpf.dynamics.mass_matrix(robot, q)
        tau = rpf.dynamics.inverse_dynamics(robot, q, qd, qdd)
        assert np.abs(M - M_pin).max() <= RTOL_DYN * np.abs(M_pin).max()
        assert np.abs(tau - tau_pin).max() <= RTOL_DYN * np.abs(tau_pin).max()


def test_from_urdf_kr16_dynamics_equal_pinocchio_on_original(rng):
    path = DATA / "urdf" / "kr16_2.urdf"
    res = import_urdf(path)
    robot = res.robot
    assert robot.inertials is not None
    model, data = _pin_model(path)
    _assert_dynamics_equal_pinocchio(res, model, data, rng, 10)


def test_from_urdf_text_equals_path():
    path = DATA / "urdf" / "m10ia.urdf"
    a = rpf.from_urdf(path)
    b = rpf.from_urdf(path.read_text(encoding="utf-8"), name="m10ia")
    assert b.name == "m10ia" and a.name == "fanuc_m10ia"
    np.testing.assert_array_equal(a.fk(np.ones(6)), b.fk(np.ones(6)))


def test_from_urdf_custom_base_and_tip(rng):
    path = DATA / "urdf" / "kr16_2.urdf"
    res = import_urdf(path, base_link="link_1", tip_link="flange")
    assert res.joints == ("joint_a2", "joint_a3", "joint_a4", "joint_a5", "joint_a6")
    model, data = _pin_model(path)
    for q in rng.uniform(res.robot.lower, res.robot.upper, (10, 5)):
        qp = _pin_q(model, res.joints, q)
        pin.framesForwardKinematics(model, data, qp)
        T = (
            data.oMf[model.getFrameId("link_1")].inverse()
            * data.oMf[model.getFrameId("flange")]
        ).homogeneous
        np.testing.assert_allclose(res.robot.fk(q), T, atol=ATOL_FK)
    assert not res.robot.is_rpf


def test_from_urdf_fixed_children_inertials_merged_like_pinocchio(rng):
    """Extra masses on fixed child links (rotated, offset) are merged into the body."""
    text = (DATA / "urdf" / "kr16_2.urdf").read_text(encoding="utf-8")
    extra = (
        '<link name="motor_a3"><inertial><origin xyz="0.1 -0.2 0.05" '
        'rpy="0.3 -0.4 1.1"/><mass value="7.5"/><inertia ixx="0.3" ixy="0.01" '
        'ixz="-0.02" iyy="0.2" iyz="0.03" izz="0.25"/></inertial></link>'
        '<joint name="motor_a3_mount" type="fixed"><parent link="link_2"/>'
        '<child link="motor_a3"/><origin xyz="0.3 0.1 -0.1" rpy="0.5 0.2 -0.7"/>'
        '</joint>'
        '<link name="sensor"><inertial><origin xyz="0 0 0.02"/><mass value="1.2"/>'
        '<inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.02"/>'
        '</inertial></link><joint name="sensor_mount" type="fixed">'
        '<parent link="tool0"/><child link="sensor"/><origin xyz="0 0 0.05"/></joint>'
    )
    text = text.replace("<!-- END JOINTS -->", extra)
    res = import_urdf(text)
    robot = res.robot
    model = pin.buildModelFromXML(text)
    data = model.createData()
    assert robot.inertials[1].mass == pytest.approx(9.5)
    _assert_dynamics_equal_pinocchio(res, model, data, rng, 5)


def test_from_urdf_xacro_expansion_fk_equals_pinocchio(rng):
    from rpf.formats.xacro import expand

    xacro = DATA / "xacro" / "kuka_kr6_support" / "urdf" / "kr6r700sixx.xacro"
    text = expand(xacro)
    res = import_urdf(xacro)
    model = pin.buildModelFromXML(text)
    data = model.createData()
    for q in rng.uniform(res.robot.lower, res.robot.upper, (N_Q, 6)):
        T_pin = _pin_fk(model, data, res.tip_link, _pin_q(model, res.joints, q))
        np.testing.assert_allclose(res.robot.fk(q), T_pin, atol=ATOL_FK)
