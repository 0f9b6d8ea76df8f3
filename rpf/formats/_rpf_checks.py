"""The RPF conditions of a D-H chain, each with its measured deviation (layer 1).

Used by ``rpf import`` to say in readable terms how far an imported chain is from
the RPF class (thesis Section 2.2: every K in {-1, +1}, spherical wrist).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rpf.robot import SPHERICAL_WRIST_TOL_M, Robot

ANGLE_TOL_RAD: float = 1e-9
"""Largest angle [rad] between two axes and exact perpendicular/parallel for the check
to hold: an exact-RPF tolerance, far tighter than ``K_TOL`` on sin/cos (about 4.5e-5
rad), so that a file's rounded angles (1.5708 for pi/2) show up as deviations."""
ROUND_OFF_RAD: float = 1e-15
"""Angle deviations below this [rad] are shown as 0 (cos(pi/2) round-off)."""
# (joint index i, "perpendicular" or "parallel") for axes i and i + 1 (thesis Eq. 3)
_ANGLE_CONDITIONS = (
    (1, "perpendicular"),
    (2, "parallel"),
    (3, "perpendicular"),
    (4, "perpendicular"),
    (5, "perpendicular"),
)


@dataclass(frozen=True)
class RpfCheck:
    """One RPF condition: what it asks, the measured deviation, whether it holds."""

    condition: str
    deviation: float  # in ``unit``, >= 0
    unit: str
    ok: bool

    @property
    def text(self) -> str:
        """Readable line, e.g. "axes 5 and 6 meet: 0.162 m apart"."""
        if self.unit == "joints":
            return self.condition
        what = "apart" if self.unit == "m" else "off"
        state = "ok" if self.ok else "FAILS"
        return f"{self.condition}: {self.deviation:.6g} {self.unit} {what} ({state})"


def rpf_checks(robot: Robot) -> list[RpfCheck]:
    """Every RPF condition of ``robot`` with its deviation (exact-RPF tolerances)."""
    out = [
        RpfCheck(
            f"6 revolute joints: the chain has {robot.n}", 0.0, "joints", robot.n == 6
        )
    ]
    for i, kind in _ANGLE_CONDITIONS:
        if i >= robot.n:
            break
        alpha = float(robot.alpha[i - 1])
        if kind == "perpendicular":
            dev = abs(np.arcsin(np.clip(abs(np.cos(alpha)), 0.0, 1.0)))
        else:
            dev = abs(np.arcsin(np.clip(abs(np.sin(alpha)), 0.0, 1.0)))
        dev = 0.0 if dev < ROUND_OFF_RAD else float(dev)
        ok = dev <= ANGLE_TOL_RAD
        out.append(
            RpfCheck(
                f"axes {i} and {i + 1} {kind} (alpha{i} = "
                f"{np.rad2deg(alpha):.6g} deg)",
                float(np.rad2deg(dev)),
                "deg",
                ok,
            )
        )
    if robot.n >= 6:
        for key, value, cond in (
            ("a4", robot.a[3], "axes 4 and 5 meet"),
            ("a5", robot.a[4], "axes 5 and 6 meet"),
            ("d5", robot.d[4], "axes 4 and 6 meet axis 5 in one point"),
        ):
            out.append(
                RpfCheck(
                    f"{cond} ({key} = {value:.6g} m)",
                    float(abs(value)),
                    "m",
                    abs(value) <= SPHERICAL_WRIST_TOL_M,
                )
            )
    return out


def first_failure(robot: Robot) -> str:
    """The first failed condition as a sentence, "" when all hold."""
    for check in rpf_checks(robot):
        if not check.ok:
            return check.text
    return ""
