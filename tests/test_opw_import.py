"""OPW import: the D-H + K forms of the peer README and the 2048 peer end frames."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from rpf import Robot
from rpf.formats.opw import opw_flange_pose
from rpf.transforms import rot_x, rot_y, rot_z, rotation_angle_between
from rpf.refdata import opw_cases

ATOL_POS_M = 1e-9
ATOL_ANG_RAD = 1e-9
ATOL_FORM = 1e-12
DEG = np.pi / 180.0


@pytest.fixture(scope="module")
def peer():
    return opw_cases()


def _robot(params: dict, name: str) -> Robot:
    p = dict(params)
    return Robot.from_opw(
        name,
        a1=p["a1"],
        a2=p["a2"],
        b=p["b"],
        c1=p["c1"],
        c2=p["c2"],
        c3=p["c3"],
        c4=p["c4"],
        offsets=p["offsets_rad"],
        sign_corrections=p["sign_corrections"],
        lower=[-2 * np.pi] * 6,
        upper=[2 * np.pi] * 6,
    )


def test_from_opw_reproduces_2048_peer_end_frames(peer):
    robots = {k: _robot(v, k) for k, v in peer["parameters"].items()}
    worst_p = worst_r = 0.0
    for case in peer["cases"]:
        T = robots[case["parameters"]].fk(np.deg2rad(case["joints_deg"]))
        R = Rotation.from_quat(case["quaternion_xyzw"]).as_matrix()
        worst_p = max(worst_p, np.abs(T[:3, 3] - case["translation_m"]).max())
        worst_r = max(worst_r, float(rotation_angle_between(T[:3, :3], R)))
    assert len(peer["cases"]) == 2048
    assert worst_p < ATOL_POS_M and worst_r < ATOL_ANG_RAD


def test_from_opw_abb_matches_readme_dh_form(peer):
    """ABB IRB 2400 form of shared/peer_cases/README.md (tool0 = F6 Rz(180))."""
    p = peer["parameters"]["Irb2400_10"]
    robot = _robot(p, "irb2400")
    np.testing.assert_allclose(robot.alpha / DEG, [-90, 0, -90, 90, -90, 0], atol=1e-12)
    np.testing.assert_allclose(
        robot.theta_offset / DEG, [0, -90, 0, 0, 0, 0], atol=1e-12
    )
    np.testing.assert_allclose(robot.d, [p["c1"], 0, 0, p["c3"], 0, p["c4"]])
    np.testing.assert_allclose(robot.a, [p["a1"], p["c2"], -p["a2"], 0, 0, 0])
    np.testing.assert_array_equal(robot.joint_sign, np.ones(6))
    np.testing.assert_allclose(robot.tool[:3, :3], rot_z(np.pi), atol=ATOL_FORM)
    assert robot.K == (-1, 1, -1, 1, -1, 1) and robot.kind == "puma"


def test_from_opw_kuka_matches_readme_dh_form(peer):
    """KUKA KR 6 R700 sixx form of the README (s1 = -1, tool0 = F6 Ry(180))."""
    p = peer["parameters"]["KukaKR6_R700_sixx"]
    robot = _robot(p, "kr6")
    np.testing.assert_allclose(robot.alpha / DEG, [-90, 0, 90, -90, 90, 0], atol=1e-12)
    np.testing.assert_allclose(
        robot.theta_offset / DEG, [0, 0, -90, 0, 0, 0], atol=1e-12
    )
    np.testing.assert_allclose(robot.d, [p["c1"], 0, 0, -p["c3"], 0, -p["c4"]])
    np.testing.assert_allclose(robot.a, [p["a1"], p["c2"], -p["a2"], 0, 0, 0])
    np.testing.assert_array_equal(robot.joint_sign, [-1, 1, 1, 1, 1, 1])
    np.testing.assert_allclose(robot.tool[:3, :3], rot_y(np.pi), atol=ATOL_FORM)
    assert robot.K == (-1, 1, 1, -1, 1, 1)


def test_from_opw_fanuc_set_gives_fanuc_kind():
    """Fanuc sign set F: alpha2 = 180 deg, K = (-1, -1, -1, 1, -1, 1), tool Rx(180)."""
    robot = Robot.from_opw(
        "m16",
        a1=0.15,
        a2=-0.1,
        b=0.0,
        c1=0.525,
        c2=0.77,
        c3=0.74,
        c4=0.1,
        offsets=np.deg2rad([0, 0, -90, 0, 0, 180]),
        sign_corrections=[1, 1, -1, -1, -1, -1],
    )
    assert robot.K == (-1, -1, -1, 1, -1, 1) and robot.kind == "fanuc"
    np.testing.assert_allclose(
        robot.alpha / DEG, [-90, 180, -90, 90, -90, 0], atol=1e-12
    )
    np.testing.assert_allclose(robot.d, [0.525, 0, 0, -0.74, 0, -0.1])
    np.testing.assert_allclose(robot.tool[:3, :3], rot_x(np.pi), atol=ATOL_FORM)


@pytest.mark.parametrize(
    "signs",
    [
        [1] * 6,
        [-1, 1, 1, -1, 1, -1],
        [1, 1, -1, -1, -1, -1],
        [-1, 1, -1, 1, -1, 1],
        [1, -1, 1, 1, -1, 1],
    ],
)
def test_from_opw_equals_paper_geometry_fk(signs, rng):
    params = dict(a1=0.15, a2=-0.12, b=0.05, c1=0.45, c2=0.6, c3=0.64, c4=0.1)
    offsets = rng.uniform(-np.pi, np.pi, 6)
    robot = Robot.from_opw("x", **params, offsets=offsets, sign_corrections=signs)
    for q in rng.uniform(-np.pi, np.pi, (20, 6)):
        theta = np.asarray(signs) * q - offsets
        np.testing.assert_allclose(
            robot.fk(q), opw_flange_pose(params, theta), atol=ATOL_FORM
        )
    assert robot.is_rpf


def test_from_opw_bad_signs_raise():
    with pytest.raises(ValueError, match="sign_corrections must be -1 or \\+1"):
        Robot.from_opw(
            "x",
            a1=0,
            a2=0,
            b=0,
            c1=1,
            c2=1,
            c3=1,
            c4=0.1,
            sign_corrections=[1, 1, 0, 1, 1, 1],
        )
    with pytest.raises(ValueError, match="OPW parameter c2"):
        Robot.from_opw("x", a1=0, a2=0, b=0, c1=1, c2=np.nan, c3=1, c4=0.1)
