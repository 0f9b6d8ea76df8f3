"""The serial chain of a parsed URDF tree: poses, bodies, mimic coupling, FK (layer 1).

Helpers of ``rpf.formats.urdf_import``; numpy only.
"""

from __future__ import annotations

import numpy as np

from rpf.formats._urdf_tree import MOVABLE_TYPES, UrdfImportError, UrdfTree


def link_poses(tree: UrdfTree, base: str) -> dict[str, np.ndarray]:
    """Pose of every link below ``base`` in the base frame at q = 0."""
    poses = {base: np.eye(4)}
    stack = [base]
    while stack:
        link = stack.pop()
        for jn in tree.children[link]:
            j = tree.joints[jn]
            poses[j.child] = poses[link] @ j.origin
            stack.append(j.child)
    return poses


def bodies(tree, chain_joints, tip):
    """Links of each moving body (fixed-joint groups) and the side-branch joints."""
    on_chain = set(chain_joints)
    groups: list[list[str]] = []
    side: list[str] = []
    for jn in chain_joints:
        start = tree.joints[jn].child
        body, stack = [], [start]
        while stack:
            link = stack.pop()
            body.append(link)
            for cj in tree.children[link]:
                j = tree.joints[cj]
                if j.type == "fixed":
                    stack.append(j.child)
                elif cj not in on_chain:
                    side.append(cj)
        groups.append(body)
    return groups, side


def check_chain(tree: UrdfTree, path: list[str]) -> list[str]:
    actuated = []
    for jn in path:
        j = tree.joints[jn]
        if j.type == "fixed":
            continue
        where = f"{tree.source}: joint {jn!r}"
        if j.type not in MOVABLE_TYPES:
            raise UrdfImportError(
                f"{where} is {j.type}; rpf imports serial chains of revolute and "
                f"continuous joints only (choose another --base/--tip to leave it out)"
            )
        actuated.append(jn)
    if not actuated:
        raise UrdfImportError(
            f"{tree.source}: no revolute or continuous joint between the base and "
            f"the tip link"
        )
    return actuated


def coupling_matrix(tree: UrdfTree, actuated: list[str]):
    """Coupling matrix (n, m) of ``<mimic>`` joints on the chain, or None.

    A mimic joint's rpf value is ``multiplier * q_driver``; its URDF offset goes into
    the D-H offset and its limits, so FK stays the URDF's.
    """
    mimics = [jn for jn in actuated if tree.joints[jn].mimic is not None]
    if not mimics:
        return None
    drivers = [jn for jn in actuated if tree.joints[jn].mimic is None]
    C = np.zeros((len(actuated), len(drivers)))
    for i, jn in enumerate(actuated):
        factor, name, seen = 1.0, jn, {jn}
        while tree.joints[name].mimic is not None:
            factor *= tree.joints[name].mimic_multiplier
            name = tree.joints[name].mimic
            if name in seen or name not in actuated:
                why = "a cycle of <mimic> joints" if name in seen else (
                    f"joint {name!r}, which is not on the chain")
                raise UrdfImportError(
                    f"{tree.source}: joint {jn!r} on the chain mimics {why}; rpf "
                    f"couples chain joints to chain joints only"
                )
            seen.add(name)
        if factor == 0.0:
            raise UrdfImportError(
                f"{tree.source}: joint {jn!r} <mimic>: multiplier 0 locks the joint"
            )
        C[i, drivers.index(name)] = factor
    return C


def mimic_offsets(tree: UrdfTree, actuated: list[str]) -> np.ndarray:
    """URDF value minus rpf value of each chain joint (0 unless a mimic offset)."""
    out = np.zeros(len(actuated))
    for i, jn in enumerate(actuated):
        name, factor = jn, 1.0
        while tree.joints[name].mimic is not None:
            out[i] += factor * tree.joints[name].mimic_offset
            factor *= tree.joints[name].mimic_multiplier
            name = tree.joints[name].mimic
    return out


def chain_fk(tree: UrdfTree, path: list[str], q_urdf: np.ndarray) -> np.ndarray:
    """The URDF's own transform base -> tip for joint values (N, n) (Rodrigues)."""
    N = q_urdf.shape[0]
    T = np.broadcast_to(np.eye(4), (N, 4, 4)).copy()
    k = 0
    for jn in path:
        j = tree.joints[jn]
        T = T @ j.origin
        if j.type == "fixed":
            continue
        u = j.axis
        K = np.array([[0.0, -u[2], u[1]], [u[2], 0.0, -u[0]], [-u[1], u[0], 0.0]])
        s, c = np.sin(q_urdf[:, k]), np.cos(q_urdf[:, k])
        R = np.eye(4) + np.zeros((N, 4, 4))
        R[:, :3, :3] += s[:, None, None] * K + (1.0 - c)[:, None, None] * (K @ K)
        T = T @ R
        k += 1
    return T
