"""Inertia consistency, limits, text escaping, collision geometry and the SRDF."""

from __future__ import annotations

import dataclasses
import io
import warnings
import xml.etree.ElementTree as ET

import numpy as np
import pinocchio as pin
import pytest

import rpf
from rpf.formats import _inertia, _layout
from rpf.formats.srdf import collision_matrix, to_srdf
from rpf.formats.urdf import UNKNOWN_LIMIT, limits_text
from rpf.report.sections import _interop_checks as checks

NAMES = rpf.list_robots()
SRDF_TEST_SAMPLES = 300
"""Random configurations of the SRDF tests (the command's default is 10000)."""


# ---------------------------------------------------------------- inertia checks
def test_triangle_inequality_flags_armstrong_puma_links_1_and_3():
    robot = rpf.load_robot("puma560")
    assert _inertia.inconsistent_links(robot) == [0, 2]
    lines = _inertia.describe(robot)
    assert lines[0].startswith("link 1:") and lines[1].startswith("link 3:")
    assert "0.0075 kg m^2" in lines[1]  # 0.086 - 0.066 - 0.0125
    for name in ("puma560_thesis", "planar_redundant_proposed", "abb_irb1400"):
        assert _inertia.describe(rpf.load_robot(name)) == []


def test_load_warns_on_inconsistent_inertia(tmp_path):
    from rpf.formats.toml_read import load_file, robot_path

    text = robot_path("puma560").read_text(encoding="utf-8")
    path = tmp_path / "armstrong.toml"
    path.write_text(text, encoding="utf-8")
    with pytest.warns(_inertia.InertiaWarning,
                      match=r"armstrong\.toml.*link 1.*link 3"):
        load_file(path)
    with warnings.catch_warnings():
        warnings.simplefilter("error", _inertia.InertiaWarning)
        load_file(robot_path("puma560_thesis"))


def test_fixed_axis_equivalent_keeps_joint_space_dynamics(rng):
    """Link 1 only turns about z_0: the consistent tensor gives the same M and tau
    as the robot file's (Pinocchio on a model built from the original tensor)."""
    robot = rpf.load_robot("puma560")
    model, data = rpf.build_model(robot)
    exact = pin.Model(model)
    b = robot.inertials[0]
    R = rpf.transforms.matrix_from_dh(robot.a[0], robot.d[0], robot.alpha[0], 0.0)
    exact.inertias[1] = pin.SE3(R[:3, :3], R[:3, 3]).act(
        pin.Inertia(b.mass, b.com, b.inertia))
    assert not np.allclose(exact.inertias[1].inertia, model.inertias[1].inertia)
    d2 = exact.createData()
    for _ in range(5):
        q, qd, qdd = rng.uniform(-2, 2, (3, 6))
        np.testing.assert_allclose(pin.rnea(exact, d2, q, qd, qdd),
                                   pin.rnea(model, data, q, qd, qdd), rtol=0,
                                   atol=1e-12)
        np.testing.assert_allclose(pin.crba(exact, d2, q), pin.crba(model, data, q),
                                   rtol=0, atol=1e-12)
    assert _inertia.is_consistent(model.inertias[1].inertia)


def test_thin_rods_stay_exact_in_rpf_and_get_the_floor_in_mujoco():
    robot = rpf.load_robot("planar_redundant_conventional")
    model, _ = rpf.build_model(robot)
    moments = np.linalg.eigvalsh(model.inertias[2].inertia)
    assert moments[0] == 0.0  # the rod about its own axis, exactly
    text = rpf.to_urdf(robot)
    assert f'boundinertia="{_inertia.MUJOCO_INERTIA_FLOOR!r}"' in text
    mujoco = pytest.importorskip("mujoco", reason="MuJoCo is in the interop extra")
    m = mujoco.MjModel.from_xml_string(text)
    bid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "body2")
    assert m.body_inertia[bid].min() == pytest.approx(_inertia.MUJOCO_INERTIA_FLOOR)


# ---------------------------------------------------------------- limits
def test_unknown_limits_are_no_limit_not_placeholders():
    robot = rpf.load_robot("abb_irb1400")
    assert limits_text(robot) == "velocity limits: unknown; effort limits: unknown."
    root = ET.fromstring(rpf.to_urdf(robot))
    for lim in root.iter("limit"):
        assert float(lim.get("effort")) == UNKNOWN_LIMIT == 0.0
        assert float(lim.get("velocity")) == UNKNOWN_LIMIT
    assert "10000" not in rpf.to_urdf(robot) and "1e4" not in rpf.to_urdf(robot)


def test_datasheet_limits_reach_urdf_and_mujoco():
    robot = rpf.load_robot("yaskawa_gp7")
    root = ET.fromstring(rpf.to_urdf(robot))
    lims = list(root.iter("limit"))
    np.testing.assert_allclose([float(x.get("effort")) for x in lims],
                               robot.effort_limit, rtol=1e-15)
    np.testing.assert_allclose([float(x.get("velocity")) for x in lims],
                               robot.velocity_limit, rtol=1e-15)
    mujoco = pytest.importorskip("mujoco", reason="MuJoCo is in the interop extra")
    m = mujoco.MjModel.from_xml_string(rpf.to_urdf(robot))
    assert m.jnt_actfrclimited.all()
    np.testing.assert_allclose(m.jnt_actfrcrange[:, 1], robot.effort_limit)
    m0 = mujoco.MjModel.from_xml_string(rpf.to_urdf(rpf.load_robot("abb_irb1400")))
    assert not m0.jnt_actfrclimited.any()  # effort 0 = unlimited in MuJoCo


# ---------------------------------------------------------------- escaping
NASTY = 'Arm -- "A&B" <x> \'q\' -'


def test_to_urdf_escapes_every_text():
    robot = dataclasses.replace(rpf.load_robot("puma560_thesis"), name=NASTY,
                                source="see <a> & b -- c -")
    text = rpf.to_urdf(robot)
    root = ET.fromstring(text)  # well-formed: comments have no "--"
    assert root.get("name") == NASTY
    model = pin.buildModelFromXML(text)
    assert model.nq == 6
    import yourdfpy

    yourdfpy.URDF.load(io.StringIO(text), load_meshes=False,
                       build_collision_scene_graph=False)
    head = text[: text.index("<robot ")]
    assert "--" not in head.replace("<!--", "").replace("-->", "")
    ET.fromstring(to_srdf(robot, samples=10))


# ---------------------------------------------------------------- geometry, SRDF
@pytest.mark.parametrize("name", NAMES)
def test_collision_capsules_apart_at_zero(name):
    lay = _layout.layout(rpf.load_robot(name))
    gaps = _layout.body_distances(lay, np.zeros((1, lay.robot.n)))
    assert all(float(g[0]) > 0.0 for g in gaps.values())


def test_adjacent_pairs_follow_the_chain():
    robot = rpf.load_robot("abb_irb1400")
    adjacent, never = collision_matrix(robot, samples=SRDF_TEST_SAMPLES)
    assert adjacent
    for a, b in adjacent:
        ia, ib = int(a[4:]), int(b[4:])
        lay = _layout.layout(robot)
        between = lay.bodies[ia:ib - 1]
        assert ib > ia and all(not x.collision for x in between)
    assert not set(adjacent) & set(never)


def test_srdf_group_states_and_determinism():
    robot = rpf.load_robot("puma560")
    text = to_srdf(robot, samples=SRDF_TEST_SAMPLES)
    assert text == to_srdf(robot, samples=SRDF_TEST_SAMPLES)
    root = ET.fromstring(text)
    states = {s.get("name"): s for s in root.iter("group_state")}
    assert set(states) == set(robot.configurations)
    qn = [float(j.get("value")) for j in states["qn"].iter("joint")]
    np.testing.assert_allclose(qn, robot.configurations["qn"], rtol=0, atol=0)
    chain = root.find("group/chain")
    assert chain.get("base_link") == "base_link" and chain.get("tip_link") == "tool0"
    mimic = to_srdf(rpf.load_robot("planar_redundant_proposed"), samples=10)
    home = ET.fromstring(mimic).find("group_state")
    assert [j.get("name") for j in home.iter("joint")] == ["joint1", "joint2",
                                                           "joint3"]


@pytest.fixture(scope="module")
def bullet():
    """One PyBullet client in DIRECT mode for the whole module."""
    p = pytest.importorskip("pybullet", reason="PyBullet is in the interop extra")
    client = p.connect(p.DIRECT)
    yield client
    p.disconnect(physicsClientId=client)


@pytest.mark.parametrize("name", ["abb_irb1400", "puma560", "kuka_kr6_r900_2"])
def test_srdf_never_pairs_stay_apart_in_pybullet(name, bullet, tmp_path):
    """An independent check of the sampled "Never" pairs: PyBullet's closest points
    between those links at other random configurations are all positive."""
    import pybullet as p

    robot = rpf.load_robot(name)
    adjacent, never = collision_matrix(robot, samples=2000)
    assert never
    lay = _layout.layout(robot)
    bodies = [b.name for b in lay.bodies if b.collision]
    sometimes = [(a, b) for i, a in enumerate(bodies) for b in bodies[i + 1:]
                 if (a, b) not in adjacent and (a, b) not in never]
    hits = 0
    p.resetSimulation(physicsClientId=bullet)
    body = p.loadURDF(checks.urdf_file(robot, tmp_path), useFixedBase=True,
                      physicsClientId=bullet)
    index, movable = {}, []
    for j in range(p.getNumJoints(body, physicsClientId=bullet)):
        info = p.getJointInfo(body, j, physicsClientId=bullet)
        index[info[12].decode()] = j
        if info[2] == p.JOINT_REVOLUTE:
            movable.append(j)
    rng = np.random.default_rng(7)
    for q in rng.uniform(robot.lower, robot.upper, (100, robot.n)):
        for k, j in enumerate(movable):
            p.resetJointState(body, j, q[k], physicsClientId=bullet)
        for a, b in never:
            pts = p.getClosestPoints(body, body, 0.0, index[a], index[b],
                                     physicsClientId=bullet)
            assert all(pt[8] > 0 for pt in pts), (a, b, q)
        for a, b in sometimes:
            hits += bool(p.getClosestPoints(body, body, 0.0, index[a], index[b],
                                            physicsClientId=bullet))
    # the pairs left enabled do collide somewhere (the query is not vacuous)
    assert hits > 0 or not sometimes


def test_cli_srdf(tmp_path, capsys):
    from rpf.cli import main

    out = tmp_path / "puma.srdf"
    assert main(["srdf", "puma560", "--samples", "50", "-o", str(out)]) == 0
    root = ET.parse(out).getroot()
    assert root.tag == "robot" and root.find("group") is not None
    assert main(["srdf", "puma560", "--samples", "20", "-q"]) == 0
    assert "<disable_collisions" in capsys.readouterr().out
    assert main(["srdf", "puma560", "--samples", "0"]) != 0
    assert main(["srdf", "puma560", "-o", str(tmp_path / "nope" / "x.srdf")]) != 0
    assert "error" in capsys.readouterr().err


def test_report_section_interoperability_quick(tmp_path):
    pytest.importorskip("mujoco", reason="MuJoCo is in the interop extra")
    from rpf.report import ReportContext
    from rpf.report.sections import interoperability

    sec = interoperability.build(ReportContext(out_dir=tmp_path, quick=True))
    assert sec.title == "Interoperability"
    text = sec.markdown
    for name in interoperability.QUICK_ROBOTS:
        assert f"| {name} |" in text
    rows = [line for line in text.splitlines() if line.startswith("| puma560_thesis")]
    assert len(rows) == 2 and "FAIL" not in rows[0] and "differs" not in rows[1]
    assert "| puma560 | no (link 3) |" in text
    assert "link 3: principal moments" in text


def test_rpf_show_lists_limits_and_inconsistent_inertia(capsys):
    from rpf.cli import main

    assert main(["show", "puma560"]) == 0
    out = capsys.readouterr().out
    assert "velocity limits: unknown; effort limits: unknown." in out
    assert "inconsistent inertia: link 1:" in out
    assert "inconsistent inertia: link 3:" in out
    assert main(["show", "yaskawa_gp7"]) == 0
    out = capsys.readouterr().out
    assert "velocity limits [deg/s]: 375," in out and "inconsistent" not in out
