"""Benchmark URDF/xacro import (``rpf.from_urdf``) against parsing the same file.

Run: ``python bench/bench_import.py``. Times are per import, best of several repeats
(``time.perf_counter``), in one process, for the ROS-Industrial URDFs of
``tests/data/ros_industrial`` (the file is read each time). Peers for scale:
Pinocchio's ``buildModelFromUrdf`` (kinematic tree only) and ``yourdfpy.URDF.load``
(no meshes). The issue's budget for one import is ``BUDGET_S``.
"""

from __future__ import annotations

from pathlib import Path

import pinocchio as pin
from _timing import best_per_call

import rpf

DATA = Path(__file__).resolve().parent.parent / "tests" / "data" / "ros_industrial"
BUDGET_S = 0.050
"""Issue 11: importing one URDF takes at most 50 ms."""
N_CALLS = 20
REPEATS = 5


def main() -> int:
    import yourdfpy

    rows = []
    for path in sorted((DATA / "urdf").glob("*.urdf")):
        rows.append((path.name, best_per_call(lambda p=path: rpf.from_urdf(p),
                                              N_CALLS, REPEATS),
                     best_per_call(lambda p=path: pin.buildModelFromUrdf(str(p)),
                                   N_CALLS, REPEATS),
                     best_per_call(lambda p=path: yourdfpy.URDF.load(
                         str(p), load_meshes=False, build_scene_graph=False),
                         N_CALLS, REPEATS)))
    xacro = DATA / "xacro" / "fanuc_m10ia_support" / "urdf" / "m10ia.xacro"
    rpf.from_urdf(xacro)  # first call imports the xacro package
    t_xacro = best_per_call(lambda: rpf.from_urdf(xacro), 3, REPEATS)
    print(f"{'file':24s} {'rpf.from_urdf':>14s} {'pinocchio':>10s} {'yourdfpy':>10s}"
          f" {'rpf/pin':>8s}")
    for name, t, t_pin, t_y in rows:
        print(f"{name:24s} {t * 1e3:11.2f} ms {t_pin * 1e3:7.2f} ms {t_y * 1e3:7.2f} ms"
              f" {t / t_pin:7.1f}x")
    worst = max(r[1] for r in rows)
    print(f"\nxacro m10ia.xacro (expand + import): {t_xacro * 1e3:.1f} ms")
    verdict = "within" if worst <= BUDGET_S else "OVER"
    print(f"slowest URDF import: {worst * 1e3:.2f} ms, {verdict} the "
          f"{BUDGET_S * 1e3:.0f} ms budget")
    return 0 if worst <= BUDGET_S else 1


if __name__ == "__main__":
    raise SystemExit(main())
