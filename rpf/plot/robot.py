"""Pictures of robot arms (from the URDF geometry).

``plot_arm(robot, q)`` draws a ``Robot`` at a joint vector (radians) or at a named
configuration; ``plot_arm(arm_geometry(robot, q))`` draws an already posed
``ArmGeometry``. Axes are labelled in mm.
"""

from __future__ import annotations

import numpy as np

_COLOURS = {"rpf_link": (0.85, 0.55, 0.15), "rpf_joint": (0.25, 0.25, 0.3)}
_CYLINDER_FACETS = 16
_MARGIN_MM = 100.0
"""Space left around the arm in every axis direction [mm]."""
_TRIAD_FRACTION = 0.3
"""Length of the end-frame axes as a fraction of the drawing's half-width."""


def _axes3d(ax):
    import matplotlib.pyplot as plt

    if ax is None:
        fig = plt.figure(figsize=(5, 5))
        ax = fig.add_subplot(projection="3d")
    return ax


def _resolve(arm, q):
    """``(geometry, end_frame_or_None)`` from a Robot + q or an ArmGeometry."""
    from rpf.kinematics import ArmGeometry, arm_geometry
    from rpf.robot import Robot

    if isinstance(arm, ArmGeometry):
        if q is not None:
            raise TypeError(
                "plot_arm: q is given twice (the ArmGeometry is already posed); "
                "call plot_arm(robot, q) or plot_arm(geometry)"
            )
        return arm, None
    if not isinstance(arm, Robot):
        raise TypeError(
            "plot_arm: the first argument must be a Robot (then q [rad] or a "
            f"configuration name) or an ArmGeometry, got {type(arm).__name__}"
        )
    if q is None:
        q = arm.q_home
    elif isinstance(q, str):
        if q not in arm.configurations:
            names = ", ".join(arm.configurations) or "none"
            raise ValueError(
                f"plot_arm: {arm.name} has no configuration {q!r} (it has: {names})"
            )
        q = arm.configurations[q]
    geometry = arm_geometry(arm, q)
    return geometry, arm.fk(geometry.q)


def plot_arm(
    arm,
    q=None,
    ax=None,
    *,
    frames: bool = True,
    alpha: float = 1.0,
    colour=None,
    label: str | None = None,
):
    """Draw a robot arm in 3-D (URDF cylinders); axes labelled in mm.

    Parameters
    ----------
    arm : Robot or ArmGeometry
        A robot (posed at ``q``) or the result of ``rpf.kinematics.arm_geometry``.
    q : array_like (n,) [rad] or str, optional
        Joint vector, or the name of one of ``robot.configurations``; default the
        robot's home. Not allowed with an ``ArmGeometry`` (already posed).
    ax : matplotlib 3-D Axes, optional
        Where to draw; a new figure when None.
    frames : bool
        Mark the end point; for a Robot also draw the end frame (x red, y green,
        z blue).
    alpha, colour, label
        Transparency, one colour for the cylinders and the centre line instead of the
        URDF materials (to overlay several configurations) and a legend label.

    Returns
    -------
    Axes
    """
    if q is not None and hasattr(q, "plot_surface"):  # old call plot_arm(geometry, ax)
        q, ax = None, q
    geometry, end = _resolve(arm, q)
    ax = _axes3d(ax)
    u = np.linspace(0.0, 2.0 * np.pi, _CYLINDER_FACETS)
    h = np.array([-0.5, 0.5])
    for T, r, length, mat in zip(
        geometry.poses,
        geometry.radii,
        geometry.lengths,
        geometry.materials,
        strict=True,
    ):
        uu, hh = np.meshgrid(u, h)
        local = np.stack([r * np.cos(uu), r * np.sin(uu), length * hh], axis=-1)
        world = local @ T[:3, :3].T + T[:3, 3]
        ax.plot_surface(
            *(1000.0 * world[..., k] for k in range(3)),
            shade=True,
            color=colour or _COLOURS.get(mat, (0.5, 0.5, 0.5)),
            alpha=alpha,
            linewidth=0,
        )
    p = 1000.0 * geometry.joint_positions
    ax.plot(p[:, 0], p[:, 1], p[:, 2], "-", color=colour or "k", lw=1, label=label)
    lo, hi = p.min(axis=0), p.max(axis=0)
    centre, half = (lo + hi) / 2.0, max(hi - lo) / 2.0 + _MARGIN_MM
    if frames:
        ax.scatter(p[-1, 0], p[-1, 1], p[-1, 2], color="red", s=12)
        if end is not None:
            o = 1000.0 * end[:3, 3]
            for k, c in enumerate(("red", "green", "blue")):
                tip = o + _TRIAD_FRACTION * half * end[:3, k]
                ax.plot(*([o[i], tip[i]] for i in range(3)), color=c, lw=2)
    ax.set_xlabel("x [mm]")
    ax.set_ylabel("y [mm]")
    ax.set_zlabel("z [mm]")
    for k, setter in enumerate((ax.set_xlim, ax.set_ylim, ax.set_zlim)):
        setter(centre[k] - half, centre[k] + half)
    ax.set_title(geometry.name)
    return ax
