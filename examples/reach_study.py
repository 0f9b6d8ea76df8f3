"""Which of five robots, placed where, reaches a weld seam on a part.

A 400 mm seam along a box edge, torch tilted 30 deg, swept by five library robots
over a grid of base positions and yaw angles; prints the ranked candidates and saves
the heat map of the best one. Usage: reach_study.py [OUTPUT_DIR] (default: a
temporary folder).
"""

import sys
import tempfile
from pathlib import Path

import numpy as np

import rpf
from rpf import reach

out_dir = Path(sys.argv[1] if len(sys.argv) > 1 else tempfile.mkdtemp())
out_dir.mkdir(parents=True, exist_ok=True)

# the seam: 40 points along x at y = 0.6 m, z = 0.4 m (the top edge of a box); the
# torch points down and leans 30 deg towards -y, turning about its own axis
s = np.linspace(-0.2, 0.2, 40)
lean = rpf.transforms.rot_x(np.deg2rad(150.0))  # z axis down, tilted 30 deg
targets = np.tile(np.eye(4), (s.size, 1, 1))
targets[:, :3, :3] = lean @ rpf.transforms.rot_z(np.linspace(0.0, 0.5, s.size))
targets[:, :3, 3] = np.column_stack([s, np.full_like(s, 0.6), np.full_like(s, 0.4)])

robots = ["abb_irb1400", "abb_irb120_3_58", "fanuc_lrmate200id", "kuka_kr6_r900_sixx",
          "puma560"]
grid = reach.grid_placements(x=(-0.4, 0.4, 0.2), y=(-0.2, 0.2, 0.2),
                             yaw=(0.0, np.pi / 2, np.pi / 2))  # metres, radians
res = reach.study(robots, targets, grid, path=True)
best = res.best()
cols = ["rank", "robot", "x_m", "y_m", "yaw_deg", "reach_fraction",
        "branch_switches", "min_margin_rad", "peak_torque_nm"]
print(best[cols].head(8).to_string(index=False))

top = best.iloc[0]
print(f"best: {top.robot} at x = {top.x_m * 1e3:.0f} mm, y = {top.y_m * 1e3:.0f} mm, "
      f"yaw = {top.yaw_deg:.0f} deg: reaches {top.reach_fraction:.0%} of the seam")

ax = res.plot(robot=top.robot)
ax.figure.savefig(out_dir / "reach_map.png", dpi=90)
print(f"heat map written to {out_dir / 'reach_map.png'}")
