"""Text form of `IKSolutions`: a table in degrees, or a summary for a batch."""

from __future__ import annotations

import numpy as np

LIMIT_SLACK_RAD: float = 1e-12
"""Joint values this far [rad] outside a limit still count as inside (round-off);
the same slack as `rpf.ik.within_limits`."""
_TWO_PI = 2.0 * np.pi


def _sign(v: int) -> str:
    return "+1" if v > 0 else "-1"


def out_of_limits(q: np.ndarray, lower: np.ndarray, upper: np.ndarray) -> np.ndarray:
    """True per joint where no 2 pi copy of q (..., 6) lies inside [lower, upper]."""
    lo = np.asarray(lower) - LIMIT_SLACK_RAD
    hi = np.asarray(upper) + LIMIT_SLACK_RAD
    k = np.ceil((lo - q) / _TWO_PI)  # the smallest copy q + 2 pi k >= lo
    return ~(q + _TWO_PI * k <= hi)


def table(sol, robot=None) -> str:
    """The rows of a single-pose result as text, angles in degrees.

    One line per row: its index, (A, E, W), whether it exists, q1..q6 [deg] and
    notes: "wrist singular" (theta4 took the reference), and with ``robot`` the
    joints with no 2 pi copy inside ``robot.lower`` / ``robot.upper``. A batch
    result gives a summary (see `summary`).
    """
    if sol.q.ndim == 3:
        return summary(sol)
    n = sol.q.shape[0]
    head = (f"IKSolutions: {int(sol.valid.sum())} of {n} branches valid"
            + (" (near-RPF: polished on the exact chain)" if sol.polished else ""))
    cols = "".join(f"{f'q{j + 1} [deg]':>11}" for j in range(6))
    lines = [head, f"{'row':>3}  {'A':>2} {'E':>2} {'W':>2}  valid{cols}  notes"]
    bad = None
    if robot is not None:
        bad = out_of_limits(np.nan_to_num(sol.q), robot.lower, robot.upper)
    for i in range(n):
        A, E, W = (int(v) for v in sol.config[i])
        if sol.valid[i]:
            qs = "".join(f"{v:11.4f}" for v in np.rad2deg(sol.q[i]))
        else:
            qs = "".join(f"{'-':>11}" for _ in range(6))
        notes = []
        if sol.valid[i] and sol.wrist_singular[i]:
            notes.append("wrist singular")
        if bad is not None and sol.valid[i] and bad[i].any():
            joints = ", ".join(f"q{j + 1}" for j in np.flatnonzero(bad[i]))
            notes.append(f"outside limits: {joints}")
        lines.append(f"{i:>3}  {_sign(A)} {_sign(E)} {_sign(W)}  "
                     f"{'yes' if sol.valid[i] else 'no':<5}{qs}  {'; '.join(notes)}"
                     .rstrip())
    return "\n".join(lines)


def summary(sol) -> str:
    """One-paragraph summary of a batch result."""
    N = sol.q.shape[0]
    per = sol.valid.sum(axis=-1)
    if N == 0:
        return "IKSolutions: batch of 0 poses"
    counts = np.bincount(per, minlength=sol.valid.shape[-1] + 1)
    dist = ", ".join(f"{k} valid: {c}" for k, c in enumerate(counts) if c)
    return (f"IKSolutions: batch of {N} poses x {sol.valid.shape[-1]} branches"
            + (" (near-RPF: polished)" if sol.polished else "")
            + f"; poses with {dist}; unreachable poses: {int((per == 0).sum())}; "
            f"wrist-singular rows: {int(sol.wrist_singular.sum())}")
