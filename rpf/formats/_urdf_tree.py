"""URDF text to a checked kinematic tree, and the serial chain through it (layer 1).

Helper of ``rpf.formats.urdf_import``: ``parse_tree`` reads links (with their
``<inertial>``) and joints (origin, axis, limits, ``<mimic>``) with ``xml.etree``;
``find_chain`` walks from a base link to a tip link. Every error names the element.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass

import numpy as np

from rpf import transforms as tf
from rpf.errors import RobotFileError

MOVABLE_TYPES: frozenset[str] = frozenset({"revolute", "continuous"})
"""Joint types that become rpf joints."""
KNOWN_TYPES: frozenset[str] = frozenset(
    {"revolute", "continuous", "prismatic", "fixed", "floating", "planar"}
)
AXIS_NORM_MIN: float = 1e-9
"""Shortest accepted ``<axis xyz>`` vector (it is normalised) [unitless]."""
DEFAULT_TIPS: tuple[str, ...] = ("tool0", "flange")
"""Tip links tried in this order when no ``tip_link`` is given."""


class UrdfImportError(RobotFileError):
    """A URDF/xacro cannot be imported; the message names the file and element."""


@dataclass(frozen=True)
class UrdfInertial:
    """A link's ``<inertial>``: pose of the centre-of-mass frame in the link [m]."""

    mass: float
    origin: np.ndarray  # (4, 4) pose of the inertia frame in the link frame
    inertia: np.ndarray  # (3, 3) about the com, axes of the inertia frame [kg m^2]


@dataclass(frozen=True)
class UrdfJoint:
    """One ``<joint>``: type, parent/child link names, origin, unit axis, limits."""

    name: str
    type: str
    parent: str
    child: str
    origin: np.ndarray  # (4, 4) pose of the joint frame in the parent link frame
    axis: np.ndarray  # (3,) unit vector in the joint frame
    lower: float | None
    upper: float | None
    velocity: float | None
    effort: float | None
    mimic: str | None  # name of the joint it mimics
    mimic_multiplier: float = 1.0  # value = multiplier * mimicked value + offset
    mimic_offset: float = 0.0


@dataclass(frozen=True)
class UrdfTree:
    """The links and joints of one URDF ``<robot>``."""

    name: str
    source: str
    links: dict[str, UrdfInertial | None]
    joints: dict[str, UrdfJoint]
    parent_joint: dict[str, str]  # child link -> joint name
    children: dict[str, list[str]]  # link -> joint names, document order
    roots: list[str]


def _fail(source: str, where: str, what: str):
    raise UrdfImportError(f"{source}: {where}: {what}")


def _numbers(source, where, el, attr, count, default=None) -> np.ndarray:
    text = el.get(attr) if el is not None else None
    if text is None:
        if default is None:
            _fail(source, where, f"attribute {attr!r} is missing")
        return np.array(default, dtype=float)
    try:
        values = np.array([float(t) for t in text.split()], dtype=float)
    except ValueError:
        _fail(source, where, f"{attr}={text!r} must be {count} numbers")
    if values.shape != (count,):
        _fail(source, where, f"{attr}={text!r} must be {count} numbers")
    if not np.isfinite(values).all():
        _fail(source, where, f"{attr}={text!r} contains NaN or inf")
    return values


def _scalar(source, where, el, attr, required=False) -> float | None:
    if el is None or el.get(attr) is None:
        if required:
            _fail(source, where, f"attribute {attr!r} is missing")
        return None
    return float(_numbers(source, where, el, attr, 1)[0])


def _origin(source, where, el) -> np.ndarray:
    origin = el.find("origin")
    xyz = _numbers(source, f"{where} <origin>", origin, "xyz", 3, (0.0, 0.0, 0.0))
    rpy = _numbers(source, f"{where} <origin>", origin, "rpy", 3, (0.0, 0.0, 0.0))
    return tf.pose_from_xyz_rpy(xyz, rpy)


def _inertial(source: str, link: ET.Element, name: str) -> UrdfInertial | None:
    el = link.find("inertial")
    if el is None:
        return None
    where = f"link {name!r} <inertial>"
    mass = _scalar(source, f"{where} <mass>", el.find("mass"), "value", required=True)
    if mass < 0.0:
        _fail(source, f"{where} <mass>", f"value={mass} must be >= 0 kg")
    inertia_el = el.find("inertia")
    if inertia_el is None:
        _fail(source, where, "<inertia> is missing")
    six = [
        _scalar(source, f"{where} <inertia>", inertia_el, k, required=True)
        for k in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")
    ]
    ixx, ixy, ixz, iyy, iyz, izz = six
    inertia = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
    return UrdfInertial(mass, _origin(source, where, el), inertia)


def _joint(source: str, el: ET.Element) -> UrdfJoint:
    name = el.get("name")
    if not name:
        _fail(source, "<joint>", "attribute 'name' is missing")
    where = f"joint {name!r}"
    jtype = el.get("type")
    if jtype not in KNOWN_TYPES:
        _fail(source, where, f"type={jtype!r} must be one of {sorted(KNOWN_TYPES)}")
    links = []
    for tag in ("parent", "child"):
        sub = el.find(tag)
        if sub is None or not sub.get("link"):
            _fail(source, where, f"<{tag} link=...> is missing")
        links.append(sub.get("link"))
    axis = _numbers(source, f"{where} <axis>", el.find("axis"), "xyz", 3, (1, 0, 0))
    norm = float(np.linalg.norm(axis))
    if jtype != "fixed" and norm < AXIS_NORM_MIN:
        _fail(source, f"{where} <axis>", f"xyz={axis.tolist()} must be non-zero")
    limit = el.find("limit")
    lw = f"{where} <limit>"
    lower = _scalar(source, lw, limit, "lower")
    upper = _scalar(source, lw, limit, "upper")
    if jtype == "revolute":
        if limit is None:
            _fail(source, where, "a revolute joint needs <limit lower upper>")
        lower = 0.0 if lower is None else lower
        upper = 0.0 if upper is None else upper
        if lower > upper:
            _fail(source, lw, f"lower={lower} must be < upper={upper} [rad]")
        if lower == upper:  # exporters write 0, 0 for "no limit": the caller decides
            lower = upper = None
    mimic = el.find("mimic")
    mimic_name, mult, off = None, 1.0, 0.0
    if mimic is not None:
        mimic_name = mimic.get("joint")
        if not mimic_name:
            _fail(source, f"{where} <mimic>", "attribute 'joint' is missing")
        mult = _scalar(source, f"{where} <mimic>", mimic, "multiplier")
        off = _scalar(source, f"{where} <mimic>", mimic, "offset")
        mult = 1.0 if mult is None else mult
        off = 0.0 if off is None else off
    return UrdfJoint(
        name=name,
        type=jtype,
        parent=links[0],
        child=links[1],
        origin=_origin(source, where, el),
        axis=axis / norm if norm >= AXIS_NORM_MIN else np.array([1.0, 0.0, 0.0]),
        lower=lower,
        upper=upper,
        velocity=_scalar(source, lw, limit, "velocity"),
        effort=_scalar(source, lw, limit, "effort"),
        mimic=mimic_name,
        mimic_multiplier=mult,
        mimic_offset=off,
    )


def parse_tree(text: str, source: str) -> UrdfTree:
    """Parse URDF text into a checked tree (one parent per link, no loops).

    Raises
    ------
    UrdfImportError
        Malformed XML, no ``<robot>``, duplicate names, unknown links, non-finite
        numbers, a link with two parents, or a loop; the message names the element.
    """
    try:
        root = ET.fromstring(text)
    except ET.ParseError as exc:
        raise UrdfImportError(f"{source}: not well-formed XML: {exc}") from exc
    if root.tag != "robot":
        _fail(source, f"<{root.tag}>", "the root element must be <robot>")
    links: dict[str, UrdfInertial | None] = {}
    for el in root.findall("link"):
        name = el.get("name")
        if not name:
            _fail(source, "<link>", "attribute 'name' is missing")
        if name in links:
            _fail(source, f"link {name!r}", "defined twice")
        links[name] = _inertial(source, el, name)
    joints: dict[str, UrdfJoint] = {}
    parent_joint: dict[str, str] = {}
    children: dict[str, list[str]] = {name: [] for name in links}
    for el in root.findall("joint"):
        j = _joint(source, el)
        if j.name in joints:
            _fail(source, f"joint {j.name!r}", "defined twice")
        for role, link in (("parent", j.parent), ("child", j.child)):
            if link not in links:
                _fail(source, f"joint {j.name!r} <{role}>", f"no link named {link!r}")
        if j.child in parent_joint:
            _fail(
                source,
                f"link {j.child!r}",
                f"is the child of two joints ({parent_joint[j.child]!r} and "
                f"{j.name!r}): a loop, URDF describes trees only",
            )
        joints[j.name] = j
        parent_joint[j.child] = j.name
        children[j.parent].append(j.name)
    if not links:
        _fail(source, "<robot>", "has no <link>")
    for j in joints.values():
        if j.mimic is not None and j.mimic not in joints:
            _fail(source, f"joint {j.name!r} <mimic>", f"no joint named {j.mimic!r}")
    roots = [name for name in links if name not in parent_joint]
    reached = set(roots)
    stack = list(roots)
    while stack:
        for jn in children[stack.pop()]:
            child = joints[jn].child
            if child not in reached:
                reached.add(child)
                stack.append(child)
    if len(reached) != len(links):
        cyc = sorted(set(links) - reached)
        _fail(source, f"links {cyc}", "form a loop (each has a parent, no root)")
    return UrdfTree(
        name=root.get("name") or "robot",
        source=source,
        links=links,
        joints=joints,
        parent_joint=parent_joint,
        children=children,
        roots=roots,
    )


def _depths(tree: UrdfTree, base: str) -> dict[str, int]:
    depth = {base: 0}
    stack = [base]
    order = [base]
    while stack:
        link = stack.pop()
        for jn in tree.children[link]:
            child = tree.joints[jn].child
            depth[child] = depth[link] + 1
            stack.append(child)
            order.append(child)
    return {k: depth[k] for k in order}


def find_chain(
    tree: UrdfTree, base_link: str | None, tip_link: str | None
) -> tuple[str, str, list[str]]:
    """Base link, tip link and the joint names from base to tip (all types).

    ``base_link`` defaults to the root link; ``tip_link`` to ``tool0``, else
    ``flange``, else the deepest link below the base (the first one in document
    order at that depth).
    """
    source = tree.source
    if base_link is None:
        base_link = _default_root(tree, tip_link)
    elif base_link not in tree.links:
        _fail(source, f"base link {base_link!r}", _unknown(tree, base_link))
    below = _depths(tree, base_link)
    if tip_link is None:
        tip_link = next((t for t in DEFAULT_TIPS if t in below), None)
        if tip_link is None:
            deepest = max(below.values())
            tip_link = next(k for k, v in below.items() if v == deepest)
    elif tip_link not in tree.links:
        _fail(source, f"tip link {tip_link!r}", _unknown(tree, tip_link))
    path: list[str] = []
    link = tip_link
    while link != base_link:
        jn = tree.parent_joint.get(link)
        if jn is None:
            _fail(
                source,
                f"tip link {tip_link!r}",
                f"no chain from base link {base_link!r} to it ({tip_link!r} is not "
                f"below {base_link!r}; links below it: {sorted(below)})",
            )
        path.append(jn)
        link = tree.joints[jn].parent
    return base_link, tip_link, path[::-1]


def _root_of(tree: UrdfTree, link: str) -> str:
    while link in tree.parent_joint:
        link = tree.joints[tree.parent_joint[link]].parent
    return link


def _default_root(tree: UrdfTree, tip_link: str | None) -> str:
    """The single root, or the root above the (default) tip when there are several."""
    if len(tree.roots) == 1:
        return tree.roots[0]
    tips = [tip_link] if tip_link is not None else list(DEFAULT_TIPS)
    for tip in tips:
        if tip in tree.links:
            return _root_of(tree, tip)
    _fail(tree.source, "<robot>", f"has several root links {tree.roots}; name the "
          "base link (base_link=... / --base)")


def _unknown(tree: UrdfTree, name: str) -> str:
    import difflib

    close = difflib.get_close_matches(name, list(tree.links), n=3)
    hint = f" (did you mean {', '.join(close)}?)" if close else ""
    return f"no such link{hint}; links: {list(tree.links)}"
