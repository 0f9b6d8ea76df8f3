"""Sub-command ``rpf ik``: the eight IK solutions of a pose."""

from __future__ import annotations

import numpy as np

from rpf import transforms as tf
from rpf.cli._common import add_robot_argument, dump_json, print_table
from rpf.formats.toml_read import load_robot


def register(subparsers) -> None:
    """Add ``rpf ik``."""
    p = subparsers.add_parser(
        "ik", help="closed-form inverse kinematics: all eight (A, E, W) branches",
        description="Solve the pose of the robot's end frame (mm, degrees) for all "
        "eight branches in the thesis order; NaN rows do not exist.")
    add_robot_argument(p)
    p.add_argument("--xyz-mm", nargs=3, type=float, required=True,
                   metavar=("X", "Y", "Z"),
                   help="position of the end frame [mm]")
    orient = p.add_mutually_exclusive_group(required=True)
    orient.add_argument("--nsa", nargs=9, type=float,
                        metavar=("n1", "n2", "n3", "s1", "s2", "s3", "a1", "a2", "a3"),
                        help="orientation as the n, s, a columns (thesis notation)")
    orient.add_argument("--rpy-deg", nargs=3, type=float, metavar=("R", "P", "Y"),
                        help="orientation as URDF roll, pitch, yaw [deg]")
    p.add_argument("--orthonormalize", action="store_true",
                   help="replace rounded n, s, a by the nearest rotation (SVD)")
    p.add_argument("--seed-deg", nargs=6, type=float, metavar="Q",
                   help="current joints [deg]; q4 is kept at a degenerate wrist")
    p.add_argument("--json", action="store_true", help="machine-readable output")
    p.set_defaults(func=_cmd_ik)


def pose_from_args(args) -> np.ndarray:
    """The target pose [m] from the command-line arguments."""
    p = np.asarray(args.xyz_mm, float) / 1000.0
    if args.nsa is not None:
        v = np.asarray(args.nsa, float)
        R = np.column_stack([v[0:3], v[3:6], v[6:9]])
        if args.orthonormalize:
            R = tf.orthonormalize(R)
    else:
        R = tf.matrix_from_rpy(np.deg2rad(args.rpy_deg))
    try:
        return tf.check_pose(tf.pose_from_rotation_translation(R, p), "target pose")
    except ValueError as exc:
        hint = "; add --orthonormalize for rounded n, s, a" if args.nsa else ""
        raise ValueError(f"{exc}{hint}") from exc


def _cmd_ik(args) -> int:
    from rpf import ik

    robot = load_robot(args.robot)
    T = pose_from_args(args)
    seed = None if args.seed_deg is None else np.deg2rad(args.seed_deg)
    sol = ik.solve(robot, T, q_seed=seed)
    q_deg = np.rad2deg(sol.q)
    if args.json:
        print(dump_json({
            "robot": robot.name,
            "branches": [
                {"A": int(c[0]), "E": int(c[1]), "W": int(c[2]), "valid": bool(v),
                 "wrist_singular": bool(s), "q_deg": q}
                for c, v, s, q in zip(sol.config, sol.valid, sol.wrist_singular, q_deg,
                                      strict=True)
            ],
        }))
        return 0
    rows = []
    for i, (c, v, s, q) in enumerate(zip(sol.config, sol.valid, sol.wrist_singular,
                                         q_deg, strict=True)):
        joints = [f"{x:.4f}" for x in q] if v else ["-"] * 6
        note = "wrist singular" if s else ("" if v else "unreachable")
        rows.append([i + 1, f"{c[0]:+d}, {c[1]:+d}, {c[2]:+d}", *joints, note])
    print(f"{robot.name}: {int(sol.n_valid)} of 8 branches exist (joint values in deg)")
    print_table(["#", "A, E, W", "q1", "q2", "q3", "q4", "q5", "q6", "note"], rows)
    return 0
