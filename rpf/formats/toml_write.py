"""Writing robot files: ``dumps`` and ``save`` (layer 1), the inverse of ``toml_read``.

A saved file is in D-H form, lengths in mm and angles in degrees, and loads back with
``rpf.formats.toml_read.load_file`` to the same robot (up to the round-off of mm and degrees).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from rpf import transforms as tf
from rpf.robot import Robot
from rpf.formats.toml_read import MOTOR_KEYS


def _fmt(x) -> str:
    if isinstance(x, str):
        return (
            '"' + x.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n") + '"'
        )
    if isinstance(x, bool):
        return "true" if x else "false"
    arr = np.asarray(x, dtype=float)
    if arr.ndim == 0:
        v = float(arr)
        return "inf" if v == np.inf else ("-inf" if v == -np.inf else repr(v))
    return "[" + ", ".join(_fmt(v) for v in arr) + "]"


def dumps(robot: Robot) -> str:
    """Robot file text (TOML, D-H form in mm and degrees) for ``robot``."""
    deg = np.rad2deg
    lines = [
        f"name = {_fmt(robot.name)}",
        f"brand = {_fmt(robot.brand)}",
        f"source = {_fmt(robot.source)}",
        f"verified = {_fmt(robot.verified)}",
        f"notes = {_fmt(robot.notes)}",
        "",
    ]
    for key in ("base", "tool"):
        T = getattr(robot, key)
        if not np.array_equal(T, np.eye(4)):
            lines += [
                f"[{key}]",
                f"xyz_mm = {_fmt(T[:3, 3] * 1000.0)}",
                f"rpy_deg = {_fmt(deg(tf.rpy_from_matrix(T[:3, :3])))}",
                "",
            ]
    for name, C in (
        ("coupling", robot.coupling),
        ("motor_coupling", robot.motor_coupling),
    ):
        if C is not None:
            rows = ", ".join(_fmt(row) for row in C)
            lines += [f"[{name}]", f"matrix = [{rows}]", ""]
    if robot.configurations:
        lines.append("[configurations]")
        lines += [f"{k}_deg = {_fmt(deg(v))}" for k, v in robot.configurations.items()]
        lines.append("")
    for i in range(robot.n):
        lines += [
            "[[joint]]",
            f"a_mm = {_fmt(robot.a[i] * 1000.0)}",
            f"d_mm = {_fmt(robot.d[i] * 1000.0)}",
            f"alpha_deg = {_fmt(deg(robot.alpha[i]))}",
            f"offset_deg = {_fmt(deg(robot.theta_offset[i]))}",
            f"sign = {int(robot.joint_sign[i])}",
            f"lim_deg = {_fmt(deg([robot.lower[i], robot.upper[i]]))}",
        ]
        if np.isfinite(robot.velocity_limit[i]):
            lines.append(f"vel_rad_s = {_fmt(robot.velocity_limit[i])}")
        if np.isfinite(robot.effort_limit[i]):
            lines.append(f"effort_nm = {_fmt(robot.effort_limit[i])}")
        if robot.inertials is not None:
            b = robot.inertials[i]
            inertia = b.inertia
            six = [
                inertia[0, 0],
                inertia[1, 1],
                inertia[2, 2],
                inertia[0, 1],
                inertia[0, 2],
                inertia[1, 2],
            ]
            lines += [
                "[joint.inertial]",
                f"mass_kg = {_fmt(b.mass)}",
                f"com_m = {_fmt(b.com)}",
                f"inertia_kg_m2 = {_fmt(six)}",
            ]
        if robot.motors is not None:
            m = robot.motors[i]
            lines.append("[joint.motor]")
            for fname, (stem, sufs) in MOTOR_KEYS.items():
                value = getattr(m, fname)
                if np.isfinite(value):
                    suffix = next(iter(sufs))
                    key = f"{stem}_{suffix}" if suffix else stem
                    lines.append(
                        f"{key} = {_fmt(value / sufs[suffix])}"
                    )  # float factors
        lines.append("")
    return "\n".join(lines)


def save(robot: Robot, path) -> Path:
    """Write ``robot`` to a TOML robot file; ``load_file`` reads it back."""
    path = Path(path)
    path.write_text(dumps(robot), encoding="utf-8")
    return path
