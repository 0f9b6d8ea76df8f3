"""URDF generator: fills ``urdf_templates/`` from a ``Robot`` (layer 1).

One D-H row i becomes a revolute joint ``joint{i}`` (origin ``Tz(d_i) Rz(offset_i)``,
axis ``0 0 sign_i``) into link ``link{i}_in``, plus a fixed joint
``Tx(a_i) Rx(alpha_i)``
into ``link{i}``, which is D-H frame i and carries link i's inertial. ``flange`` is D-H
frame n and ``tool0`` is the end frame of ``robot.fk``. Output is deterministic.
"""

from __future__ import annotations

import functools
from string import Template
from xml.sax.saxutils import escape

import numpy as np

from rpf import transforms as tf
from rpf._data_paths import data_dir
from rpf.robot import Robot

UNKNOWN_VELOCITY_RAD_S: float = 100.0
"""URDF velocity limit written when the robot gives none (URDF needs a number)."""
UNKNOWN_EFFORT_NM: float = 1.0e4
"""URDF effort limit written when the robot gives none."""
LINK_RADIUS_FRACTION: float = 0.025
"""Visual link radius as a fraction of the arm's total D-H length."""
MIN_LINK_RADIUS_M: float = 0.005
MIN_SEGMENT_M: float = 1e-9
"""Segments shorter than this get no cylinder."""


@functools.cache
def _template(name: str) -> Template:
    return Template((data_dir("urdf_templates") / name).read_text(encoding="utf-8"))


def _num(x) -> str:
    value = float(x)
    return repr(value + 0.0)  # + 0.0 turns -0.0 into 0.0


def _vec(v) -> str:
    return " ".join(_num(x) for x in v)


def _cylinder(radius: float, start, end, material: str) -> str:
    start, end = np.asarray(start, float), np.asarray(end, float)
    axis = end - start
    length = float(np.linalg.norm(axis))
    if length < MIN_SEGMENT_M:
        return ""
    u = axis / length
    # rotate the cylinder's z axis onto u: about y by the polar angle, then about z
    rpy = (
        0.0,
        float(np.arccos(np.clip(u[2], -1.0, 1.0))),
        float(np.arctan2(u[1], u[0])),
    )
    out = ""
    for tag in ("visual", "collision"):
        mat = f'\n      <material name="{material}"/>' if tag == "visual" else ""
        out += _template("cylinder.xml").substitute(
            tag=tag,
            xyz=_vec((start + end) / 2.0),
            rpy=_vec(rpy),
            radius=_num(radius),
            length=_num(length),
            material=mat,
        )
    return out


def _inertial(robot: Robot, i: int) -> str:
    if robot.inertials is None:
        return ""
    b = robot.inertials[i]
    inertia = b.inertia
    return _template("inertial.xml").substitute(
        xyz=_vec(b.com),
        mass=_num(b.mass),
        ixx=_num(inertia[0, 0]),
        ixy=_num(inertia[0, 1]),
        ixz=_num(inertia[0, 2]),
        iyy=_num(inertia[1, 1]),
        iyz=_num(inertia[1, 2]),
        izz=_num(inertia[2, 2]),
    )


def _mimic_tags(robot: Robot) -> dict[int, str]:
    """``<mimic>`` tags per joint index for a coupled robot (q = C q_actuated)."""
    if robot.coupling is None:
        return {}
    C = robot.coupling
    nonzero = [np.flatnonzero(row) for row in C]
    if any(len(nz) != 1 for nz in nonzero):
        raise ValueError(
            f"{robot.name}: coupling rows must each drive a joint from exactly one "
            f"actuated coordinate to be written as URDF <mimic> tags, got\n{C}"
        )
    tags, driver = {}, {}
    for i, nz in enumerate(nonzero):
        j = int(nz[0])
        if j not in driver:
            driver[j] = i
            continue
        k = driver[j]
        tags[i] = (
            f'\n    <mimic joint="joint{k + 1}" multiplier="{_num(C[i, j] / C[k, j])}"'
            f' offset="0.0"/>'
        )
    return tags


def _fixed(name, parent, child, T) -> str:
    return _template("fixed_joint.xml").substitute(
        name=name,
        parent=parent,
        child=child,
        xyz=_vec(T[:3, 3]),
        rpy=_vec(tf.rpy_from_matrix(T[:3, :3])),
    )


def to_urdf(robot: Robot) -> str:
    """URDF text of ``robot``: links, limits, inertials, geometry, mimic.

    Examples
    --------
    >>> from rpf import load_robot
    >>> text = to_urdf(load_robot("abb_irb1400"))
    >>> text.count('type="revolute"')
    6
    """
    n = robot.n
    total = float(np.sum(np.abs(robot.a)) + np.sum(np.abs(robot.d)))
    radius = max(MIN_LINK_RADIUS_M, LINK_RADIUS_FRACTION * total)
    mimic = _mimic_tags(robot)
    links = ["base_link"] + [f"link{i}" for i in range(1, n + 1)]
    parts = [_fixed("base_joint", "world", "base_link", robot.base)]
    for i in range(n):
        # d_i segment along z_{i-1} and a marker of joint i's axis, in frame i-1
        geom = _cylinder(radius, (0, 0, 0), (0, 0, robot.d[i]), "rpf_link")
        geom += _cylinder(
            1.3 * radius,
            (0, 0, robot.d[i] - 1.5 * radius),
            (0, 0, robot.d[i] + 1.5 * radius),
            "rpf_joint",
        )
        inertial = _inertial(robot, i - 1) if i > 0 else ""
        parts.append(
            _template("link.xml").substitute(
                name=links[i], inertial=inertial, geometry=geom
            )
        )
        velocity = robot.velocity_limit[i]
        effort = robot.effort_limit[i]
        parts.append(
            _template("revolute_joint.xml").substitute(
                name=f"joint{i + 1}",
                parent=links[i],
                child=f"link{i + 1}_in",
                xyz=_vec((0.0, 0.0, robot.d[i])),
                rpy=_vec((0.0, 0.0, robot.theta_offset[i])),
                axis=_vec((0.0, 0.0, robot.joint_sign[i])),
                lower=_num(robot.lower[i]),
                upper=_num(robot.upper[i]),
                effort=_num(effort if np.isfinite(effort) else UNKNOWN_EFFORT_NM),
                velocity=_num(
                    velocity if np.isfinite(velocity) else UNKNOWN_VELOCITY_RAD_S
                ),
                mimic=mimic.get(i, ""),
            )
        )
        # a_i segment along x_i, in the frame after the joint rotation
        geom = _cylinder(radius, (0, 0, 0), (robot.a[i], 0, 0), "rpf_link")
        parts.append(
            _template("link.xml").substitute(
                name=f"link{i + 1}_in", inertial="", geometry=geom
            )
        )
        A = tf.matrix_from_dh(robot.a[i], 0.0, robot.alpha[i], 0.0)
        parts.append(_fixed(f"link{i + 1}_dh", f"link{i + 1}_in", f"link{i + 1}", A))
    parts.append(
        _template("link.xml").substitute(
            name=links[n], inertial=_inertial(robot, n - 1), geometry=""
        )
    )
    parts.append(_fixed("flange_joint", links[n], "flange", np.eye(4)))
    parts.append('  <link name="flange"/>')
    parts.append(_fixed("tool0_joint", "flange", "tool0", robot.tool))
    parts.append('  <link name="tool0"/>')
    return _template("robot.urdf").substitute(
        name=escape(robot.name, {'"': "&quot;"}),
        source=escape(robot.source).replace("--", "- -"),
        n=n,
        body="\n".join(parts),
    )
