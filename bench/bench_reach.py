"""Reach-study throughput: IK evaluations per second per core, in-process and on a
Dask LocalCluster with 1 and 2 workers, and the worked estimate for a study of
100 robots x 10^4 placements x 10^4 targets (10^10 IK calls) on a cluster.

One IK evaluation = one target at one placement for one robot: the eight closed-form
branches, the joint-limit check with 2 pi copies and the branch choice (the Jacobian
measures, ``measures=False`` here, about double the cost when on).
"""

from __future__ import annotations

import os

import numpy as np
from _timing import best_time

import rpf
from rpf import reach

ROBOTS = ["abb_irb1400", "kuka_kr6_r900_sixx"]
N_TARGETS = 4096
N_PLACEMENTS = 32
REPEATS = 3
STUDY_CALLS = 100 * 10_000 * 10_000  # robots x placements x targets


def _inputs():
    rng = np.random.default_rng(0)
    robot = rpf.load_robot(ROBOTS[0])
    q = robot.lower + rng.random((N_TARGETS, 6)) * (robot.upper - robot.lower)
    grid = reach.grid_placements(x=(-0.3, 0.3, 0.6 / 7), yaw=(0.0, 3 * np.pi / 2,
                                                            np.pi / 2))
    return robot.fk(q), grid[:N_PLACEMENTS]


def _rate(fn) -> float:
    calls = len(ROBOTS) * N_TARGETS * N_PLACEMENTS
    return calls / best_time(fn, REPEATS)


def main() -> None:
    targets, grid = _inputs()
    kw = dict(keep_solutions=False, measures=False)
    reach.study(ROBOTS, targets[:64], grid[:2], **kw)  # warm caches (and any JIT)
    rows = [("in-process", 1, _rate(lambda: reach.study(ROBOTS, targets, grid, **kw)))]
    try:
        from distributed import Client, LocalCluster
    except ImportError:
        print("dask.distributed is not installed: cluster rows skipped")
    else:
        for workers in (1, 2):
            with LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                              dashboard_address=None) as cluster, Client(cluster) as c:
                reach.study(ROBOTS, targets[:64], grid[:2], client=c, **kw)
                rate = _rate(lambda c=c: reach.study(ROBOTS, targets, grid, client=c,
                                                     **kw))
                rows.append((f"LocalCluster, {workers} worker(s)", workers, rate))
    print(f"{len(ROBOTS)} robots x {N_PLACEMENTS} placements x {N_TARGETS} targets, "
          f"best of {REPEATS}; this machine has {os.cpu_count()} cores")
    print(f"{'run':<28} {'IK evaluations/s':>18} {'per core':>12}")
    for name, cores, rate in rows:
        print(f"{name:<28} {rate:>18,.0f} {rate / cores:>12,.0f}")
    per_core = max(r / c for _, c, r in rows)
    cluster_core = rows[-1][2] / rows[-1][1]
    print()
    print(f"Worked estimate for {STUDY_CALLS:.0e} IK calls (100 robots x 1e4 "
          f"placements x 1e4 targets):")
    print(f"- one core at the best rate measured here ({per_core:,.0f}/s): "
          f"{STUDY_CALLS / per_core / 3600:,.1f} h")
    for cores in (64, 256, 1024):
        hours = STUDY_CALLS / (cluster_core * cores) / 3600
        print(f"- {cores} cores at the measured cluster rate per core "
              f"({cluster_core:,.0f}/s): {hours:,.2f} h")


if __name__ == "__main__":
    main()
