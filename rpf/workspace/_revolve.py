"""The 1-2-3 envelope: the 2-3 envelope revolved about joint 1."""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from typing import TYPE_CHECKING

import numpy as np

from rpf.robot import Robot
from rpf.workspace._mesh import closed_mesh, interleaved_steps, mirror_columns

if TYPE_CHECKING:  # pragma: no cover
    from rpf.workspace import Envelope

DEFAULT_THETA_STEP_DEG: float = 5.0
"""Angular step [deg] of the revolved mesh."""
MAX_THETA_STEPS: int = 36_000
"""Most theta1 rings of the revolved mesh (0.01 deg over a full turn)."""


@dataclass(frozen=True)
class SweptEnvelope:
    """The 1-2-3 envelope of an RPF arm.

    ``volume`` [m^3] is the volume of the solid swept by the 2-3 envelope as
    theta1 runs over ``theta1_range`` [rad], by cylindrical integration of the
    occupancy grid (overlaps of the two sides of the axis counted once).
    ``vertices`` (V, 3) [m] in the world frame and ``faces`` (F, 3) (computed on
    first use) form a closed, consistently wound surface with outward normals
    (``trimesh`` ``is_watertight`` and ``is_winding_consistent``) of that solid:
    for a partial turn it has the two end caps, and the parts of the envelope
    behind the joint-1 axis are united with the rest (``rpf.workspace._mesh``).
    ``mesh_volume`` [m^3] is the volume of the mesh; it differs from ``volume``
    by the discretisation: the chords of the theta1 step ``theta_step`` [rad]
    (factor sin(step)/step) and the corner cuts of the contours (see
    ``docs/workspace.md``). ``sheets`` are the boundary polylines of the envelope
    turned about joint 1, one (angles, points, 3) array [m, world frame] each, for
    drawing.
    """

    envelope: Envelope
    theta1_range: np.ndarray
    full_turn: bool
    volume: float
    theta_step: float
    thetas: np.ndarray  # the theta1 angles of the mesh [rad]
    base: np.ndarray  # (4, 4) pose of D-H frame 0 in the world
    sheets: tuple[np.ndarray, ...] = ()

    @cached_property
    def _mesh(self) -> tuple[np.ndarray, np.ndarray]:
        V, F = closed_mesh(self.envelope, self.thetas, self.full_turn)
        return V @ self.base[:3, :3].T + self.base[:3, 3], F

    @property
    def vertices(self) -> np.ndarray:
        """Mesh vertices (V, 3) [m] in the world frame."""
        return self._mesh[0]

    @property
    def faces(self) -> np.ndarray:
        """Mesh triangles (F, 3), outward normals (counter-clockwise)."""
        return self._mesh[1]

    @property
    def mesh_volume(self) -> float:
        """Volume enclosed by the mesh [m^3] (divergence theorem)."""
        V, F = self._mesh
        if not len(F):
            return 0.0
        p = V[F]
        return float(np.einsum("ij,ij->i", p[:, 0], np.cross(p[:, 1], p[:, 2])).sum()
                     / 6.0)


def swept_volume(env: Envelope, sweep: float) -> float:
    """Volume swept by the occupancy grid turned about joint 1.

    A cell at (w, h) turns on the circle of radius sqrt(w^2 + l^2) starting at the
    polar angle atan2(l, w); cells at w and -w share the circle, so their arcs are
    united before integrating ``covered angle * |w| dw dh``.
    """
    sweep = min(float(sweep), 2.0 * np.pi)
    w, occ, lat = env.grid_w, env.occupancy, env.lateral
    pos, neg = mirror_columns(w, env.delta)
    occ_p = occ[:, pos]
    occ_n = np.where(neg >= 0, occ[:, np.maximum(neg, 0)], False)
    wp = w[pos]
    gap = np.mod(np.arctan2(lat, -wp) - np.arctan2(lat, wp), 2.0 * np.pi)
    overlap = np.maximum(0.0, sweep - gap) + np.maximum(0.0, sweep - (2 * np.pi - gap))
    covered = sweep * (occ_p.astype(float) + occ_n) - overlap * (occ_p & occ_n)
    return float(np.sum(covered * wp) * env.delta**2)


def envelope_123(robot: Robot, env: Envelope | None = None, *, point: str = "wrist",
                 theta_step_deg: float = DEFAULT_THETA_STEP_DEG, joint1_limits=None,
                 **kw) -> SweptEnvelope:
    """Revolve the 2-3 envelope about joint 1 over its limits.

    Parameters
    ----------
    robot : Robot
        An RPF arm.
    env : Envelope, optional
        The 2-3 envelope (default: ``envelope_23(robot, point, **kw)``).
    theta_step_deg : float
        Angular step of the mesh [deg].
    joint1_limits : array_like, shape (2,), optional
        (q1_min, q1_max) [rad] instead of the robot's joint-1 limits.
    **kw
        Passed to ``envelope_23`` when ``env`` is None.

    Returns
    -------
    SweptEnvelope
    """
    from rpf.workspace import Envelope, check_limits, envelope_23

    if not isinstance(robot, Robot):
        raise TypeError(f"robot must be an rpf.Robot (rpf.load_robot(name)), got "
                        f"{type(robot).__name__}")
    if env is not None and not isinstance(env, Envelope):
        raise TypeError(f"env must be an Envelope from envelope_23, got "
                        f"{type(env).__name__}")
    lo1, hi1 = robot.lower[0], robot.upper[0]
    if joint1_limits is not None:
        lo1, hi1 = check_limits(np.reshape(joint1_limits, (1, -1)), 1,
                                "joint1_limits")[0]
    if env is None:
        env = envelope_23(robot, point, **kw)
    if not (np.isfinite(theta_step_deg) and theta_step_deg > 0):
        raise ValueError(f"theta_step_deg must be positive, got {theta_step_deg}")
    if 360.0 / theta_step_deg > MAX_THETA_STEPS:
        raise ValueError(
            f"theta_step_deg = {theta_step_deg:g} deg gives up to "
            f"{360.0 / theta_step_deg:.4g} mesh rings, more than MAX_THETA_STEPS = "
            f"{MAX_THETA_STEPS}; use a larger theta_step_deg"
        )
    s1, o1 = robot.joint_sign[0], robot.theta_offset[0]
    t_lo, t_hi = sorted((s1 * lo1 + o1, s1 * hi1 + o1))
    sweep = t_hi - t_lo
    full = sweep >= 2.0 * np.pi - 1e-12
    n_t = interleaved_steps(min(sweep, 2 * np.pi), np.deg2rad(theta_step_deg))
    thetas = (t_lo + np.arange(n_t) * 2 * np.pi / n_t if full
              else np.linspace(t_lo, t_hi, n_t + 1))
    R, p = robot.base[:3, :3], robot.base[:3, 3]
    c, s = np.cos(thetas)[:, None], np.sin(thetas)[:, None]
    sheets = []
    for loop in env.polylines:
        x = c * loop[None, :-1, 0] - s * env.lateral
        y = s * loop[None, :-1, 0] + c * env.lateral
        z = np.broadcast_to(loop[None, :-1, 1], x.shape)
        sheets.append(np.stack([x, y, z], axis=-1) @ R.T + p)
    return SweptEnvelope(
        envelope=env, theta1_range=np.array([t_lo, t_hi]), full_turn=bool(full),
        volume=swept_volume(env, sweep), theta_step=float(min(sweep, 2 * np.pi) / n_t),
        thetas=thetas, base=robot.base.copy(), sheets=tuple(sheets),
    )


def save_mesh(swept: SweptEnvelope, path) -> None:
    """Write the closed 1-2-3 envelope mesh as STL or PLY [m]."""
    import trimesh

    suffix = str(path).rsplit(".", 1)[-1].lower()
    if suffix not in ("stl", "ply"):
        raise ValueError(f"mesh file must end in .stl or .ply, got {path!r}")
    trimesh.Trimesh(swept.vertices, swept.faces, process=False).export(str(path))
