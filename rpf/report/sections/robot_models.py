"""Report section "Robot models": D-H/K tables, home poses vs the thesis, pictures."""

from __future__ import annotations

import numpy as np

from rpf.errors import NotRPFError
from rpf.kinematics import arm_geometry
from rpf.report import Erratum, Section, md_table
from rpf.formats.toml_read import list_robots, load_robot

ORDER = 10
TITLE = "Robot models"

SEED_ROBOTS = (
    "abb_irb1400",
    "fanuc_arcmate120il",
    "puma560",
    "puma560_thesis",
    "planar_redundant_proposed",
    "planar_redundant_conventional",
)

# Thesis home poses: Table 2.9 point 6 (IRB 1400) and Table 2.15 point 6 (ARC Mate
# 120iL); position in mm and the n, s, a columns as printed.
THESIS_HOME = {
    "abb_irb1400": (
        "Table 2.9 point 6",
        (955.0, 0.0, 1195.0),
        ((0, 0, -1), (0, 1, 0), (1, 0, 0)),
    ),
    "fanuc_arcmate120il": (
        "Table 2.15 point 6",
        (1113.0, 0.0, 1575.0),
        ((0, 0, 1), (0, -1, 0), (1, 0, 0)),
    ),
}


def _dh_table(robot) -> str:
    rows = []
    for i in range(robot.n):
        rows.append(
            [
                i + 1,
                f"{robot.a[i] * 1000:.3f}",
                f"{robot.d[i] * 1000:.3f}",
                f"{np.rad2deg(robot.alpha[i]):.1f}",
                f"{np.rad2deg(robot.theta_offset[i]):.1f}",
                int(robot.joint_sign[i]),
                f"{np.rad2deg(robot.lower[i]):.1f} / {np.rad2deg(robot.upper[i]):.1f}",
            ]
        )
    return md_table(
        [
            "i",
            "a [mm]",
            "d [mm]",
            "alpha [deg]",
            "theta offset [deg]",
            "sign",
            "limits [deg]",
        ],
        rows,
    )


def _classification(robot) -> str:
    try:
        K = robot.K
    except NotRPFError as exc:
        return f"not an RPF arm ({exc})"
    ks = ", ".join(f"{k:+d}" for k in K)
    if not robot.is_rpf:
        return f"K = ({ks}), but not an RPF arm (coupled joints or offset wrist)"
    return f"K = ({ks}); kind: **{robot.kind}**"


def build(ctx) -> Section:
    import matplotlib.pyplot as plt

    from rpf.plot import plot_arm

    available = set(list_robots())
    parts = [
        f"The library holds {len(available)} robot files "
        f"(`rpf robots`, `docs/robots.md`). The seed robots follow.\n"
    ]
    figures = []
    home_rows = []
    for name in SEED_ROBOTS:
        if name not in available:
            parts.append(f"### `{name}`\n\n**missing from the library**\n")
            continue
        robot = load_robot(name)
        parts.append(
            f"### {robot.name} (`{name}`)\n\n{_classification(robot)}. "
            f"Source: {robot.source}\n\n{_dh_table(robot)}"
        )
        q_home = robot.q_home
        T = robot.fk(q_home if robot.coupling is None else q_home)
        if name in THESIS_HOME:
            where, p_mm, nsa = THESIS_HOME[name]
            R = np.column_stack(nsa).astype(float)
            dp = np.abs(T[:3, 3] * 1000.0 - np.asarray(p_mm)).max()
            dR = np.abs(T[:3, :3] - R).max()
            home_rows.append(
                [
                    robot.name,
                    where,
                    "(" + ", ".join(f"{x:.3f}" for x in p_mm) + ")",
                    "(" + ", ".join(f"{x:.6f}" for x in T[:3, 3] * 1000) + ")",
                    f"{dp:.3g}",
                    f"{dR:.3g}",
                ]
            )
        fig = plt.figure(figsize=(4.5, 4.5))
        ax = fig.add_subplot(projection="3d")
        plot_arm(arm_geometry(robot, q_home), ax=ax)
        ax.set_title(f"{robot.name} at home")
        path = ctx.save_figure(fig, f"robot_{name}_home")
        figures.append(path)
        parts.append(f"![{robot.name} at home, drawn from its URDF]({path})\n")
    parts.insert(
        1,
        "Home poses against the thesis (flange position in mm; the "
        "orientation difference is the largest entry of R_rpf - R_thesis):\n\n"
        + md_table(
            [
                "robot",
                "thesis",
                "thesis p [mm]",
                "rpf p [mm]",
                "max abs dp [mm]",
                "max abs dR",
            ],
            home_rows,
        ),
    )
    errata = (
        Erratum("thesis Figure 2.12 caption", "Generic PUMA kinematic model",
                "Generic Fanuc kinematic model (Figure 2.11 is the PUMA one; Table 2.3 "
                "gives the Fanuc table with alpha2 = 180 deg)"),
    )
    return Section(TITLE, "\n".join(parts), tuple(figures), errata)
