"""Sub-commands ``rpf workspace`` and ``rpf singularity``."""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from rpf.cli._common import (
    add_robot_argument,
    check_writable,
    dump_json,
    finite_float,
    positive_float,
    print_table,
    q_rad_from_args,
)
from rpf.formats.toml_read import load_robot

MESH_SUFFIXES: tuple[str, ...] = (".stl", ".ply")
"""Mesh file types ``rpf workspace -o`` writes (trimesh)."""


def register(subparsers) -> None:
    """Add ``rpf workspace`` and ``rpf singularity``."""
    p = subparsers.add_parser(
        "workspace", help="2-3 and 1-2-3 workspace envelopes (FBP method)",
        description="Compute the 2-3 envelope (joints 2, 3 over their limits) by the "
        "Filtering Boundary Points method and the 1-2-3 envelope (revolved about "
        "joint 1); print area, volume and reach, optionally write the mesh.")
    add_robot_argument(p)
    p.add_argument("--point", choices=("wrist", "flange", "tool"), default="wrist",
                   help="envelope of the wrist centre (default), flange or tool point")
    p.add_argument("--step-deg", type=positive_float, default=0.5,
                   help="sampling step of joints 2 and 3 [deg] (default 0.5)")
    p.add_argument("--delta-mm", type=positive_float, default=5.0,
                   help="FBP offset delta and grid spacing [mm] (default 5)")
    p.add_argument("-o", "--out", metavar="FILE", action="append", dest="meshes",
                   help="write the closed 1-2-3 envelope mesh; the type follows "
                   f"the suffix ({', '.join(MESH_SUFFIXES)}); may be repeated")
    for old in ("--stl", "--ply"):  # the old spellings, kept as hidden aliases
        p.add_argument(old, action="append", dest="meshes", help=argparse.SUPPRESS)
    p.add_argument("--validate", action="store_true",
                   help="compare FBP with dense forward sampling (slower)")
    p.add_argument("--json", action="store_true", help="machine-readable output")
    p.set_defaults(func=_cmd_workspace)

    s = subparsers.add_parser(
        "singularity", help="singularity conditions C_b, C_i, det J22 at joint values",
        description="Evaluate the thesis singularity conditions (Eqs. 89-91, C_b "
        "corrected) and the Jacobian measures at joint values in degrees.")
    add_robot_argument(s)
    s.add_argument("--q-deg", nargs="+", type=finite_float, required=True, metavar="Q",
                   help="joint values q1..q6 [deg]")
    s.add_argument("--json", action="store_true", help="machine-readable output")
    s.set_defaults(func=_cmd_singularity)


def _cmd_workspace(args) -> int:
    from rpf import workspace as ws

    meshes = args.meshes or []
    for path in meshes:  # before the envelope is computed
        if Path(path).suffix.lower() not in MESH_SUFFIXES:
            raise ValueError(f"-o/--out {path!r}: the mesh file must end in "
                             f"{' or '.join(MESH_SUFFIXES)}")
        check_writable(path)
    robot = load_robot(args.robot)
    env = ws.envelope_23(robot, args.point, step_deg=args.step_deg,
                         delta=args.delta_mm / 1000.0)
    swept = ws.envelope_123(robot, env)
    for path in meshes:
        ws.save_mesh(swept, path)
    out = {
        "robot": robot.name, "point": args.point, "step_deg": args.step_deg,
        "delta_mm": args.delta_mm, "area_m2": env.area, "volume_m3": swept.volume,
        "max_reach_mm": env.max_reach * 1000.0,
        "n_samples": len(env.samples), "n_boundary_points": len(env.boundary_points),
        "n_outer": len(env.outer), "n_inner": len(env.inner),
        "theta1_range_deg": np.rad2deg(swept.theta1_range),
    }
    if meshes:  # the closed mesh is built only when written
        out.update(mesh_faces=len(swept.faces), mesh_volume_m3=swept.mesh_volume)
    if args.validate:
        chk = ws.validate_envelope(env)
        out.update(hausdorff_mm=chk.hausdorff * 1000.0,
                   resolution_mm=chk.resolution * 1000.0,
                   area_sampled_m2=chk.area_sampled,
                   reach_polyline_mm=chk.reach_polyline * 1000.0)
    if args.json:
        print(dump_json(out))
        return 0
    print(f"{robot.name}: workspace of the {args.point} point "
          f"(q2/q3 step {args.step_deg} deg, delta {args.delta_mm} mm)")
    rows = [[k, f"{v:.6g}" if isinstance(v, float) else
             (np.array2string(v, precision=2) if isinstance(v, np.ndarray) else v)]
            for k, v in out.items() if k not in ("robot", "point")]
    print_table(["quantity", "value"], rows)
    for path in meshes:
        print(f"wrote {path}")
    return 0


def _cmd_singularity(args) -> int:
    from rpf import singularity as sing

    robot = load_robot(args.robot)
    rep = sing.analyze(robot, q_rad_from_args(args.q_deg, robot.n))
    out = {
        "robot": robot.name, "q_deg": np.rad2deg(rep.q), "kinds": list(rep.kinds),
        "C_b_mm": rep.c_b * 1000.0, "C_i_mm": rep.c_i * 1000.0,
        "det_J22": rep.det_j22, "det_factor_mm": rep.det_factor * 1000.0,
        "det_J_m3": rep.det_j, "det_J_pinocchio_m3": rep.det_j_pinocchio,
        "boundary_angle_deg": np.rad2deg(rep.boundary_angle),
        "wrist_angle_deg": np.rad2deg(rep.wrist_angle),
        "manipulability": rep.manipulability, "condition_number": rep.condition_number,
        "sigma_min": rep.sigma_min,
    }
    if args.json:
        print(dump_json(out))
        return 0
    print(f"{robot.name}: {', '.join(rep.kinds)} "
          f"(Jacobian of '{rep.link}' in the {rep.frame} frame)")
    rows = [[k, f"{v:.6g}" if isinstance(v, float) else v]
            for k, v in out.items() if k not in ("robot", "q_deg", "kinds")]
    print_table(["quantity", "value"], rows)
    return 0
