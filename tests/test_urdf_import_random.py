"""Randomised round trips: to_urdf, rewrite with other conventions, from_urdf.

The rewrite works on the parsed URDF (``xml.etree``), not on rpf's layout: every link
frame is rotated and moved (a child of a revolute joint only along its axis, so
the joint stays a rotation about its origin), with joint origins, axes and inertial
origins compensated; some axes are flipped with their limits negated; fixed joints
are inserted in front of links; a vendor base frame and a tool frame are added.
The imported robot must give the same FK (q mapped through the flips), the same IK
solution sets, the same mass matrix and, for the coupled planar arm (``<mimic>``
joints on the chain), the same coupling matrix.
"""

from __future__ import annotations

import tomllib
import xml.etree.ElementTree as ET

import numpy as np
import pytest

import rpf
from rpf import transforms as tf
from rpf.formats.toml_read import robot_from_dict
from rpf.formats.toml_write import dumps
from rpf.formats.urdf_import import import_urdf

ATOL_FK = 1e-9
"""Acceptance: FK of the rewritten import against the library robot [m]."""
ATOL_IK = 1e-9
"""Acceptance: every valid IK row reproduces the pose."""
ATOL_Q_RAD = 1e-7
"""Two IK rows are the same solution (wrapped difference) [rad]."""
RTOL_M = 1e-9
"""Mass matrix of the rewritten import relative to the library robot."""
N_REWRITES = 2
N_Q = 10
LIBRARY = rpf.list_robots()
"""Every library robot (the whole set runs in a few seconds)."""


def _pose_attrs(T):
    return {"xyz": " ".join(repr(float(v)) for v in T[:3, 3]),
            "rpy": " ".join(repr(float(v)) for v in tf.rpy_from_matrix(T[:3, :3]))}


def _read_origin(el):
    o = el.find("origin")
    if o is None:
        return np.eye(4)
    xyz = [float(v) for v in o.get("xyz", "0 0 0").split()]
    rpy = [float(v) for v in o.get("rpy", "0 0 0").split()]
    return tf.pose_from_xyz_rpy(xyz, rpy)


def _write_origin(el, T):
    o = el.find("origin")
    if o is None:
        o = ET.SubElement(el, "origin")
    o.attrib.update(_pose_attrs(T))


def _random_rotation(rng):
    return tf.matrix_from_rpy(rng.uniform(-np.pi, np.pi, 3))


def rewrite(text: str, rng: np.random.Generator):
    """Rewritten URDF, joint flips {name: -1}, the added base and tool poses."""
    root = ET.fromstring(text)
    for link in root.iter("link"):
        for tag in ("visual", "collision"):
            for el in link.findall(tag):
                link.remove(el)
    joints = root.findall("joint")
    parent_of = {j.find("child").get("link"): j for j in joints}
    frames = {}
    for link in root.findall("link"):
        name = link.get("name")
        j = parent_of.get(name)
        if j is None:
            frames[name] = np.eye(4)  # the root stays: it is the world frame
            continue
        R = _random_rotation(rng)
        if j.get("type") in ("revolute", "continuous"):
            axis = np.array([float(v) for v in j.find("axis").get("xyz").split()])
            p = rng.uniform(-0.3, 0.3) * axis / np.linalg.norm(axis)
        else:
            p = rng.uniform(-0.3, 0.3, 3)
        frames[name] = tf.pose_from_rotation_translation(R, p)
    for link in root.findall("link"):
        inertial = link.find("inertial")
        if inertial is not None:
            G = frames[link.get("name")]
            _write_origin(inertial, tf.invert_pose(G) @ _read_origin(inertial))
    flips = {}
    for j in joints:
        parent, child = j.find("parent").get("link"), j.find("child").get("link")
        G_p, G_c = frames[parent], frames[child]
        _write_origin(j, tf.invert_pose(G_p) @ _read_origin(j) @ G_c)
        if j.get("type") not in ("revolute", "continuous"):
            continue
        axis_el = j.find("axis")
        axis = np.array([float(v) for v in axis_el.get("xyz").split()])
        axis = G_c[:3, :3].T @ axis
        if rng.random() < 0.5:
            axis = -axis
            flips[j.get("name")] = -1
            lim = j.find("limit")
            lo, hi = float(lim.get("lower")), float(lim.get("upper"))
            lim.set("lower", repr(-hi))
            lim.set("upper", repr(-lo))
        axis_el.set("xyz", " ".join(repr(float(v)) for v in axis))
    # a flipped joint or driver reverses the sign of a <mimic> multiplier
    for j in joints:
        mimic = j.find("mimic")
        if mimic is not None:
            sign = flips.get(j.get("name"), 1) * flips.get(mimic.get("joint"), 1)
            mult = float(mimic.get("multiplier", "1"))
            mimic.set("multiplier", repr(sign * mult))
            offset = float(mimic.get("offset", "0"))
            mimic.set("offset", repr(flips.get(j.get("name"), 1) * offset))
    # extra fixed joints: a new link in front of some links
    for k, j in enumerate(list(root.findall("joint"))):
        if rng.random() < 0.4:
            E = tf.pose_from_rotation_translation(
                _random_rotation(rng), rng.uniform(-0.2, 0.2, 3))
            parent = j.find("parent").get("link")
            extra = f"extra_{k}"
            ET.SubElement(root, "link", name=extra)
            fixed = ET.SubElement(root, "joint", name=f"extra_joint_{k}", type="fixed")
            ET.SubElement(fixed, "parent", link=parent)
            ET.SubElement(fixed, "child", link=extra)
            _write_origin(fixed, E)
            j.find("parent").set("link", extra)
            _write_origin(j, tf.invert_pose(E) @ _read_origin(j))
    # vendor base frame (a side link of the root) and a tool frame below tool0 (its
    # pose is given in the original tool0 frame)
    root_link = next(lk.get("name") for lk in root.findall("link")
                     if lk.get("name") not in parent_of)
    tool = tf.pose_from_rotation_translation(_random_rotation(rng),
                                             rng.uniform(-0.1, 0.1, 3))
    for name, parent, T in (("vendor_base", root_link, tf.pose_from_xyz_rpy(
            rng.uniform(-1, 1, 3), rng.uniform(-3, 3, 3))),
            ("tcp", "tool0", tf.invert_pose(frames["tool0"]) @ tool)):
        ET.SubElement(root, "link", name=name)
        fixed = ET.SubElement(root, "joint", name=f"{name}_joint", type="fixed")
        ET.SubElement(fixed, "parent", link=parent)
        ET.SubElement(fixed, "child", link=name)
        _write_origin(fixed, T)
    # a vendor world above the old root: the chain now starts there
    base = tf.pose_from_xyz_rpy(rng.uniform(-1, 1, 3), rng.uniform(-3, 3, 3))
    ET.SubElement(root, "link", name="vendor_world")
    fixed = ET.SubElement(root, "joint", name="vendor_world_joint", type="fixed")
    ET.SubElement(fixed, "parent", link="vendor_world")
    ET.SubElement(fixed, "child", link=root_link)
    _write_origin(fixed, base)
    return ET.tostring(root, encoding="unicode"), flips, base, tool


def _solution_set(sol):
    return sol.q[sol.valid]


def _same_sets(a, b) -> bool:
    if len(a) != len(b):
        return False
    for row in a:
        d = np.abs(np.angle(np.exp(1j * (b - row)))).max(axis=1)
        if d.min() > ATOL_Q_RAD:
            return False
    return True


def _check(name, rng):
    robot = rpf.load_robot(name)
    C = np.eye(robot.n) if robot.coupling is None else robot.coupling
    for _ in range(N_REWRITES):
        text, flips, base, tool = rewrite(rpf.to_urdf(robot), rng)
        res = import_urdf(text, tip_link="tcp")
        got = res.robot
        flip = np.array([flips.get(j, 1) for j in res.joints], dtype=float)
        assert got.n == robot.n and got.is_rpf == robot.is_rpf
        # actuated coordinates: the first joint driven by each column
        flip_act = np.array([flip[np.flatnonzero(col)[0]] for col in C.T])
        if robot.coupling is not None:
            np.testing.assert_allclose(got.coupling, flip[:, None] * C * flip_act)
        qa = rng.uniform(-1.0, 1.0, (N_Q, C.shape[1]))
        q = qa @ C.T
        if robot.coupling is None:
            q = rng.uniform(robot.lower, robot.upper, (N_Q, robot.n))
            qa = q
        np.testing.assert_allclose(
            got.fk(flip * q), base @ robot.fk(q) @ tool, atol=ATOL_FK
        )
        np.testing.assert_array_equal(
            got.lower, np.where(flip > 0, robot.lower, -robot.upper)
        )
        # the imported robot (vendor base and tool) survives a robot file
        again = robot_from_dict(tomllib.loads(dumps(got)), "rewritten")
        np.testing.assert_allclose(again.fk(flip * q), got.fk(flip * q), atol=ATOL_FK)
        if robot.inertials is not None:
            M0 = rpf.dynamics.mass_matrix(robot, qa[0])
            M1 = rpf.dynamics.mass_matrix(got, flip_act * qa[0])
            np.testing.assert_allclose(M1 * np.outer(flip_act, flip_act), M0,
                                       atol=RTOL_M * np.abs(M0).max())
        if not robot.is_rpf:
            continue
        for qi in q:
            T = robot.fk(qi)
            mine = rpf.ik.solve(got, base @ T @ tool)
            ref = rpf.ik.solve(robot, T)
            for row in mine.q[mine.valid]:
                np.testing.assert_allclose(
                    got.fk(row), base @ T @ tool, atol=ATOL_IK
                )
            assert _same_sets(_solution_set(mine) * flip, _solution_set(ref))
            d = np.abs(np.angle(np.exp(1j * (mine.q[mine.valid] - flip * qi))))
            assert (d.max(axis=1) < ATOL_Q_RAD).any()


@pytest.mark.parametrize("name", LIBRARY)
def test_rewritten_urdf_imports_to_same_robot(name, rng):
    _check(name, rng)
