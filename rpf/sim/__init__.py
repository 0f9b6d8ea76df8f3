"""Closed-loop simulation of motor-driven arms (layer 4).

`simulate` runs six PI voltage loops (`rpf.control`), the DC motors with armature
inductance (`rpf.motor`), the gear coupling of thesis Eq. 179 and the Pinocchio
rigid-body dynamics with a stiff integrator (LSODA, Radau or BDF). `table_6_2`,
`path_from_poses` and `spline_trajectory` build the thesis PUMA 560 path. See
``docs/sim.md``.
"""

from rpf.sim.closed_loop import (
    CONTROLLERS,
    FEEDFORWARDS,
    MAX_OUTPUT_SAMPLES,
    METHODS,
    SimResult,
    controllers_for,
    link_inertias,
    simulate,
)
from rpf.sim.path import (
    TABLE_6_2_DEG,
    PathPoints,
    Trajectory,
    path_from_poses,
    spline_trajectory,
    table_6_2,
)

__all__ = [
    "CONTROLLERS", "FEEDFORWARDS", "MAX_OUTPUT_SAMPLES", "METHODS", "PathPoints",
    "SimResult", "TABLE_6_2_DEG",
    "Trajectory", "controllers_for", "link_inertias", "path_from_poses", "simulate",
    "spline_trajectory", "table_6_2",
]
