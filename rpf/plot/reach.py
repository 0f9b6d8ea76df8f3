"""Drawings of reach studies: heat maps over the placement grid, the best cell."""

from __future__ import annotations

import numpy as np

MM_PER_M = 1000.0


def plot_reach_map(study, robot=None, ax=None, *, value: str = "reach_fraction",
                   cmap: str = "viridis"):
    """Heat map of a study column over the placement grid (x, y in mm).

    Where the grid also varies z or yaw, each (x, y) cell shows the best value over
    them (largest reach).

    Parameters
    ----------
    study : rpf.reach.ReachStudy
    robot : str, optional
        Robot key (default: the first robot of the study).
    value : str
        Column of ``study.table`` to show (default ``reach_fraction``).

    Returns
    -------
    Axes
    """
    import matplotlib.pyplot as plt

    if ax is None:
        ax = plt.figure(figsize=(5.5, 4.5)).add_subplot()
    key = study.robots[0] if robot is None else robot
    t = study.table[study.table.robot == key]
    if t.empty:
        raise ValueError(f"robot {key!r} is not in the study ({study.robots})")
    cells = t.groupby(["x_m", "y_m"], sort=True)[value].max().reset_index()
    xs, ys = np.unique(cells.x_m), np.unique(cells.y_m)
    grid = np.full((ys.size, xs.size), np.nan)
    ix, iy = np.searchsorted(xs, cells.x_m), np.searchsorted(ys, cells.y_m)
    grid[iy, ix] = cells[value]

    def edges(v):
        if v.size == 1:
            return np.array([v[0] - 0.05, v[0] + 0.05])
        mid = 0.5 * (v[1:] + v[:-1])
        return np.concatenate([[2 * v[0] - mid[0]], mid, [2 * v[-1] - mid[-1]]])

    mesh = ax.pcolormesh(edges(xs) * MM_PER_M, edges(ys) * MM_PER_M, grid, cmap=cmap,
                         shading="flat")
    ax.figure.colorbar(mesh, ax=ax, label=value.replace("_", " "))
    ax.set_xlabel("base x [mm]")
    ax.set_ylabel("base y [mm]")
    ax.set_aspect("equal")
    ax.set_title(f"{key}: {value.replace('_', ' ')} over placements")
    return ax


def plot_reach_best(study, ax=None, *, rank: int = 1, target_index: int = 0):
    """The ranked candidate drawn at its placement with the targets (3D, mm).

    Parameters
    ----------
    study : rpf.reach.ReachStudy
        Run with ``keep_solutions=True``.
    rank : int
        Which candidate of ``study.best()`` (1 = best).
    target_index : int
        The arm is drawn at its solution for this target.

    Returns
    -------
    Axes
    """
    import matplotlib.pyplot as plt

    from rpf.kinematics import joint_positions

    row = study.best().iloc[rank - 1]
    key, k = row.robot, int(row.placement)
    if ax is None:
        ax = plt.figure(figsize=(6, 5)).add_subplot(projection="3d")
    P = study.placements[k]
    tp = study.targets[:, :3, 3] * MM_PER_M
    reached = ~np.isnan(study.solutions(key, k)).any(axis=1)
    ax.scatter(*tp[reached].T, s=6, color="C2", label="reached targets")
    if (~reached).any():
        ax.scatter(*tp[~reached].T, s=10, color="C3", marker="x",
                   label="unreachable targets")
    q = study.solutions(key, k)[target_index]
    if not np.isnan(q).any():
        robot = study.robot(key)
        pts = joint_positions(robot, q)
        pts = (pts @ P[:3, :3].T + P[:3, 3]) * MM_PER_M
        ax.plot(*pts.T, "-o", color="C0", lw=3, ms=4, label=f"{key}")
    base = P[:3, 3] * MM_PER_M
    ax.scatter(*base, s=40, color="k", marker="s", label="base")
    ax.set_xlabel("x [mm]")
    ax.set_ylabel("y [mm]")
    ax.set_zlabel("z [mm]")
    ax.set_title(f"rank {rank}: {key} at placement {k} "
                 f"(reach {row.reach_fraction:.0%})")
    ax.legend(loc="upper left", fontsize=8)
    return ax
