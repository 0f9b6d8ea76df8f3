"""Joint torques of both PUMA 560 models along the thesis Table 6.2 path.

A clamped cubic spline through points 1..9 and HOME, 1 s per segment.

Usage: ``python examples/dynamics_table62_torques.py [OUT_DIR]``; the figure goes to
OUT_DIR (created if needed), by default to a new temporary folder.
"""

import sys
import tempfile
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import numpy as np  # noqa: E402

import rpf  # noqa: E402
from rpf import dynamics as D  # noqa: E402
from rpf.dynamics.trajectory import spline_path, torque_profile  # noqa: E402
from rpf.plot.dynamics import plot_joint_torques  # noqa: E402

thesis = rpf.load_robot("puma560_thesis")
standard = rpf.load_robot("puma560")
points = [thesis.configurations[f"p{k}"] for k in range(1, 10)] + [thesis.q_home]
path = spline_path(np.array(points), segment_time=1.0, samples_per_segment=20)
profile = torque_profile(
    path,
    {
        "thesis rigid": lambda q, v, a: D.inverse_dynamics(thesis, q, v, a),
        "thesis + motors": lambda q, v, a: D.motor_inverse_dynamics(thesis, q, v, a),
        "puma560 rigid": lambda q, v, a: D.inverse_dynamics(standard, q, v, a),
    },
)
for label, tau in zip(profile.labels, profile.tau, strict=True):
    print(f"{label:16s} peak |tau| [N m]:", np.round(np.abs(tau).max(axis=0), 3))
axes = plot_joint_torques(profile)
out_dir = Path(sys.argv[1] if len(sys.argv) > 1 else tempfile.mkdtemp(prefix="rpf_"))
out_dir.mkdir(parents=True, exist_ok=True)
out = out_dir / "dynamics_table62_torques.png"
axes[0].figure.savefig(out, dpi=80)
print("figure:", out)
