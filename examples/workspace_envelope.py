"""The 2-3 and 1-2-3 workspace envelopes of the ABB IRB 1400 (thesis Fig. 4.6).

Runs the FBP method, checks it against dense sampling, writes the 1-2-3 envelope as
an STL file and saves a figure (headless with MPLBACKEND=Agg).

Usage: ``python examples/workspace_envelope.py [OUT_DIR]``; the files go to OUT_DIR
(created if needed), by default to a new temporary folder.
"""

import sys
import tempfile
from pathlib import Path

import matplotlib.pyplot as plt

import rpf
from rpf import plot
from rpf import workspace as ws

out_dir = Path(sys.argv[1] if len(sys.argv) > 1 else tempfile.mkdtemp(prefix="rpf_"))
out_dir.mkdir(parents=True, exist_ok=True)
robot = rpf.load_robot("abb_irb1400")
env = ws.envelope_23(robot, "wrist", step_deg=1.0, delta=0.01)  # 1 deg, 10 mm
swept = ws.envelope_123(robot, env)
check = ws.validate_envelope(env, step_fine_deg=0.2)
print(f"area {env.area:.3f} m^2 (sampled {check.area_sampled:.3f}), "
      f"volume {swept.volume:.3f} m^3, reach {env.max_reach * 1e3:.0f} mm")
print(f"FBP vs dense sampling: Hausdorff {check.hausdorff * 1e3:.1f} mm "
      f"(resolution {check.resolution * 1e3:.1f} mm)")
ws.save_mesh(swept, out_dir / "irb1400_envelope.stl")

fig = plt.figure(figsize=(11, 4.5))
plot.plot_envelope_23(env, ax=fig.add_subplot(1, 2, 1))
plot.plot_envelope_123(swept, ax=fig.add_subplot(1, 2, 2, projection="3d"))
fig.savefig(out_dir / "irb1400_envelope.png", dpi=90)
print("wrote irb1400_envelope.stl and irb1400_envelope.png in", out_dir)
