"""Workspace envelopes of RPF arms, RRW (thesis ch. 4) (layer 2).

- ``envelope_23``: the 2-3 envelope, the region of the arm plane that joints 2 and 3
  sweep within their limits, for the wrist centre, the flange or the tool point, with
  the Filtering Boundary Points (FBP) method of section 4.2 and closed boundary
  polylines (outer and inner);
- ``envelope_123``: the 1-2-3 envelope, the 2-3 envelope revolved about joint 1
  over its limits, as a triangle mesh (``save_mesh`` writes STL/PLY via trimesh), with
  its volume;
- ``validate_envelope``: the FBP boundary against an independent method (dense
  forward sampling of joints 2 and 3 and grid occupancy) and the analytic reach.

Arm-plane coordinates ``(w, h)`` [m] are taken in D-H frame 0 at theta1 = 0: ``w``
along x0 (radial), ``h`` along z0 (height); the point lies at the constant lateral
offset ``l`` along y0 (``Envelope.lateral``). ``robot.base`` maps the mesh to the world.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from rpf import transforms as tf

from rpf.robot import Robot
from rpf.workspace._contour import contours, nesting_depth, polygon_area
from rpf.workspace._planar import POINTS, ArmPlane, arm_plane
from rpf.workspace._revolve import SweptEnvelope, envelope_123, save_mesh

DEFAULT_STEP_DEG: float = 0.5
"""Sampling step of joints 2 and 3 [deg] for the envelope points."""
DEFAULT_DELTA_M: float = 0.005
"""FBP offset delta [m] (Eqs. 92-95) and the spacing of the occupancy grid."""

# The four FBP test points of Eqs. 93, 92, 94, 95 (P_i1..P_i4) in the (w, h) plane:
# (X +- delta cos t1, Y +- delta sin t1) is a step of +-delta along w.
_FBP_OFFSETS = np.array([[1.0, 1.0], [-1.0, 1.0], [-1.0, -1.0], [1.0, -1.0]])


MIN_LOOP_CELLS: float = 2.0
"""Boundary loops enclosing less than this many delta x delta grid cells are dropped."""

MAX_JOINT_SAMPLES: int = 60_000_000
"""Most (q2, q3) samples an envelope computes (0.05 deg over two full turns is 52 M).

Each sample costs about 1 kB of temporaries in the FBP test (four neighbours, two
IK branches each), so this bounds the memory near the machine sizes rpf targets."""
MAX_GRID_CELLS: int = 60_000_000
"""Most cells of the ``delta`` occupancy grid of an envelope."""
BYTES_PER_SAMPLE: int = 1000
"""Approximate memory of one envelope sample or grid cell [B], for the messages."""


def check_sample_count(count: float, limit: int, what: str, hint: str) -> None:
    """ValueError when ``count`` exceeds ``limit``, saying how large it would be."""
    if not count <= limit:
        gb = count * BYTES_PER_SAMPLE / 1e9
        raise ValueError(
            f"{what} (about {gb:.3g} GB of memory), more than the maximum of "
            f"{limit}; {hint}"
        )

@dataclass(frozen=True)
class Envelope:
    """The 2-3 envelope of one point of an RPF arm.

    ``samples`` are the points reached on the q2 x q3 grid of step ``step`` [rad];
    ``boundary_points`` those FBP keeps (some diagonal neighbour at ``delta`` [m]
    unreachable); ``polylines`` the closed boundaries (last point = first; outer
    counter-clockwise, inner clockwise) of the occupancy grid ``occupancy`` (rows
    ``grid_h``, columns ``grid_w``, spacing ``delta``); ``area`` [m^2] their
    enclosed area; ``max_reach`` [m] the analytic largest distance from the axis of
    joint 2 (at ``joint2_axis``).
    """

    robot_name: str
    point: str
    step: float
    delta: float
    samples: np.ndarray
    boundary_points: np.ndarray
    polylines: tuple[np.ndarray, ...]
    is_outer: tuple[bool, ...]
    area: float
    grid_w: np.ndarray
    grid_h: np.ndarray
    occupancy: np.ndarray
    lateral: float
    joint2_axis: np.ndarray
    max_reach: float
    plane: ArmPlane

    @property
    def outer(self) -> tuple[np.ndarray, ...]:
        """The outer boundary polylines."""
        return tuple(p for p, o in zip(self.polylines, self.is_outer, strict=True) if o)

    @property
    def inner(self) -> tuple[np.ndarray, ...]:
        """The inner boundary polylines (holes), possibly none."""
        return tuple(p for p, o in zip(self.polylines, self.is_outer, strict=True)
                     if not o)


def _positive(value, name: str, unit: str) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float | np.number):
        raise TypeError(f"{name} must be a number [{unit}], got {value!r}")
    if not (np.isfinite(value) and value > 0):
        raise ValueError(f"{name} must be a finite number > 0 [{unit}], got {value!r}")
    return float(value)


def check_limits(limits, n: int, name: str) -> np.ndarray:
    """Check joint limits: an (n, 2) array with lower < upper.

    Returns the limits [rad] as a float array; raises ValueError otherwise.
    """
    lim = tf.check_finite(limits, name)
    if lim.shape != (n, 2):
        raise ValueError(f"{name} must have shape ({n}, 2) [rad], got {lim.shape}")
    if np.any(lim[:, 0] >= lim[:, 1]):
        raise ValueError(f"{name}: every lower limit must be < its upper limit, "
                         f"got {lim.tolist()}")
    return lim


def _joint_counts(plane: ArmPlane, step: float) -> list[float]:
    counts = []
    for k in range(2):
        hi = min(plane.upper[k], plane.lower[k] + 2.0 * np.pi)
        counts.append(np.ceil((hi - plane.lower[k]) / step) + 1.0)
    return counts


def _joint_grid(plane: ArmPlane, step: float, name: str = "step_deg"):
    counts = _joint_counts(plane, step)
    check_sample_count(
        counts[0] * counts[1], MAX_JOINT_SAMPLES,
        f"{name} = {np.rad2deg(step):g} deg gives {counts[0]:.4g} x {counts[1]:.4g} "
        "joint samples", f"use a larger {name} (MAX_JOINT_SAMPLES)")
    axes = [np.linspace(plane.lower[k], min(plane.upper[k], plane.lower[k] + 2 * np.pi),
                        int(counts[k])) for k in range(2)]
    return np.meshgrid(axes[0], axes[1], indexing="ij")


def fbp_test_points(p, theta1, delta: float) -> np.ndarray:
    """The four FBP test points of thesis Eqs. 92-95.

    Returns (..., 4, 3) in the order P_i1 (Eq. 93), P_i2 (92), P_i3 (94), P_i4 (95):
    ``(X +- delta cos t1, Y +- delta sin t1, Z +- delta)``, i.e. steps of +-delta
    along the radial direction of the arm plane at joint angle t1 and along z.
    """
    p = tf.check_finite(p, "p", (..., 3))
    c, s = np.cos(theta1), np.sin(theta1)
    radial = np.stack([c, s, np.zeros_like(c)], axis=-1)[..., None, :]
    return (p[..., None, :] + delta * _FBP_OFFSETS[:, :1] * radial
            + delta * _FBP_OFFSETS[:, 1:] * np.array([0.0, 0.0, 1.0]))


def fbp_boundary(plane: ArmPlane, points: np.ndarray, delta: float) -> np.ndarray:
    """Filtering Boundary Points (thesis section 4.2).

    A point is on the boundary when at least one of its four neighbours
    ``(w +- delta, h +- delta)`` (Eqs. 92-95 in the arm plane) cannot be reached
    with q2, q3 inside their limits (``ArmPlane.reachable``).
    """
    test = points[:, None, :] + delta * _FBP_OFFSETS
    return ~plane.reachable(test).all(axis=1)


def envelope_23(robot: Robot, point: str = "wrist", *,
                step_deg: float = DEFAULT_STEP_DEG, delta: float = DEFAULT_DELTA_M,
                wrist_q=None, limits=None) -> Envelope:
    """The 2-3 envelope of an RPF arm by the FBP method.

    Parameters
    ----------
    robot : Robot
        An RPF arm; joint 2 and 3 limits are respected (ranges over 2 pi count as
        a full turn).
    point : {"wrist", "flange", "tool"}
        Wrist centre, D-H frame 6 origin, or the tool point ``robot.fk``.
    step_deg : float
        Sampling step of q2 and q3 [deg].
    delta : float
        FBP offset [m]; also the spacing of the occupancy grid whose contours give
        the ordered boundary, so the boundary is resolved to about ``delta``.
    wrist_q : array_like, shape (3,), optional
        q4, q5, q6 [rad] for the flange and tool points (default theta4..6 = 0).
    limits : array_like, shape (2, 2), optional
        [[q2_min, q2_max], [q3_min, q3_max]] [rad] instead of the robot's limits.

    Returns
    -------
    Envelope
    """
    step_deg = _positive(step_deg, "step_deg", "deg")
    delta = _positive(delta, "delta", "m")
    plane = arm_plane(robot, point, wrist_q)
    if limits is not None:
        lim = check_limits(limits, 2, "limits of joints 2 and 3")
        plane = dataclasses.replace(plane, lower=lim[:, 0], upper=lim[:, 1])
    step = np.deg2rad(step_deg)
    Q2, Q3 = _joint_grid(plane, step)
    samples = plane.forward(Q2, Q3).reshape(-1, 2)
    lo = samples.min(axis=0) - 3 * delta
    hi = samples.max(axis=0) + 3 * delta
    cells = np.prod(np.ceil(hi / delta) - np.floor(lo / delta))
    check_sample_count(
        cells, MAX_GRID_CELLS, f"delta = {delta:g} m gives an occupancy grid of "
        f"{cells:.4g} cells", "use a larger delta (MAX_GRID_CELLS)")
    boundary = samples[fbp_boundary(plane, samples, delta)]
    # Cell centres at delta (k + 1/2): symmetric about w = 0 (used by the volume).
    grid_w = delta * (np.arange(np.floor(lo[0] / delta), np.ceil(hi[0] / delta)) + 0.5)
    grid_h = delta * (np.arange(np.floor(lo[1] / delta), np.ceil(hi[1] / delta)) + 0.5)
    W, H = np.meshgrid(grid_w, grid_h)
    occ = plane.reachable(np.stack([W, H], axis=-1))
    # Loops around fewer than MIN_LOOP_CELLS grid cells are features below the
    # resolution (an isolated cell at a sharp tip of the envelope), not boundaries.
    loops = [p for p in contours(occ, grid_w, grid_h)
             if abs(polygon_area(p)) >= MIN_LOOP_CELLS * delta**2]
    depth = nesting_depth(loops)
    return Envelope(
        robot_name=robot.name, point=point, step=float(step), delta=float(delta),
        samples=samples, boundary_points=boundary, polylines=tuple(loops),
        is_outer=tuple(d % 2 == 0 for d in depth),
        area=float(sum(polygon_area(p) for p in loops)), grid_w=grid_w, grid_h=grid_h,
        occupancy=occ, lateral=plane.lateral, joint2_axis=plane.origin.copy(),
        max_reach=plane.max_reach(), plane=plane,
    )


@dataclass(frozen=True)
class EnvelopeCheck:
    """FBP compared with dense forward sampling.

    ``hausdorff`` is the symmetric Hausdorff distance between the FBP boundary
    points and the boundary cells of the sampled occupancy; ``area_sampled`` the
    area of the cells hit by the dense samples (step ``step_fine`` [rad]);
    ``reach_polyline`` the largest distance of the outer polylines from the joint-2
    axis against the analytic ``reach_analytic``.
    """

    hausdorff: float
    area_fbp: float
    area_sampled: float
    reach_polyline: float
    reach_analytic: float
    step_fine: float
    resolution: float  # delta + the largest spacing of the envelope samples [m]


def validate_envelope(env: Envelope, step_fine_deg: float = 0.05) -> EnvelopeCheck:
    """Compare an envelope with dense forward sampling."""
    from scipy.spatial import cKDTree

    plane, delta = env.plane, env.delta
    step_fine_deg = _positive(step_fine_deg, "step_fine_deg", "deg")
    Q2, Q3 = _joint_grid(plane, np.deg2rad(step_fine_deg), "step_fine_deg")
    pts = plane.forward(Q2, Q3).reshape(-1, 2)
    j = np.floor(pts[:, 0] / delta - (env.grid_w[0] / delta - 0.5)).astype(int)
    i = np.floor(pts[:, 1] / delta - (env.grid_h[0] / delta - 0.5)).astype(int)
    hit = np.zeros(env.occupancy.shape, bool)
    hit[i, j] = True
    pad = np.pad(hit, 1)
    inner = (pad[:-2, 1:-1] & pad[2:, 1:-1] & pad[1:-1, :-2] & pad[1:-1, 2:])
    edge_i, edge_j = np.nonzero(hit & ~inner)
    edge = np.column_stack([env.grid_w[edge_j], env.grid_h[edge_i]])
    d1 = cKDTree(edge).query(env.boundary_points)[0].max()
    d2 = cKDTree(env.boundary_points).query(edge)[0].max()
    reach = max(float(np.hypot(*(p - env.joint2_axis).T).max()) for p in env.outer)
    Qc2, Qc3 = _joint_grid(plane, env.step)
    coarse = plane.forward(Qc2, Qc3)
    spacing = max(np.hypot(*np.diff(coarse, axis=0).T).max(),
                  np.hypot(*np.diff(coarse, axis=1).T).max())
    return EnvelopeCheck(
        hausdorff=float(max(d1, d2)), area_fbp=env.area,
        area_sampled=float(hit.sum() * delta**2), reach_polyline=reach,
        reach_analytic=env.max_reach, step_fine=float(np.deg2rad(step_fine_deg)),
        resolution=float(delta + spacing),
    )


__all__ = [
    "DEFAULT_DELTA_M", "DEFAULT_STEP_DEG", "MAX_GRID_CELLS", "MAX_JOINT_SAMPLES",
    "POINTS", "ArmPlane", "Envelope",
    "EnvelopeCheck", "SweptEnvelope", "arm_plane", "check_limits", "envelope_123",
    "envelope_23", "fbp_boundary", "fbp_test_points", "save_mesh", "validate_envelope",
]
