"""Look at a robot: its D-H table and data as text, and a picture at two configurations.

Usage: ``python examples/look_at_robot.py [OUT_DIR]``; the picture goes to OUT_DIR
(created if needed), by default to a new temporary folder.
"""

import sys
import tempfile
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import rpf  # noqa: E402
from rpf.plot import plot_arm  # noqa: E402

out_dir = Path(sys.argv[1] if len(sys.argv) > 1 else tempfile.mkdtemp(prefix="rpf_"))
out_dir.mkdir(parents=True, exist_ok=True)

robot = rpf.load_robot("kuka_kr16_2")
print(repr(robot))
print(robot)  # = robot.describe(): D-H table (mm, deg), K, kind, limits, data, source

fig = plt.figure(figsize=(10, 5))
plot_arm(robot, "home", ax=fig.add_subplot(1, 2, 1, projection="3d"))
q = np.deg2rad([40.0, -60.0, 60.0, 30.0, 45.0, 0.0])
ax = plot_arm(robot, q, ax=fig.add_subplot(1, 2, 2, projection="3d"))
ax.set_title("q = (40, -60, 60, 30, 45, 0) deg")
out = out_dir / "kuka_kr16_2.png"
fig.savefig(out, dpi=80)
print("figure:", out)
