"""Computations behind the IK report section (private)."""

from __future__ import annotations

import numpy as np

from rpf import ik
from rpf import transforms as tf
from rpf.robot import Robot

PEER_SELF_TOL = 1e-6  # a peer solution reproduces its own pose [m], [rad]
MATCH_TOL_RAD = 1e-6
SINGULAR_SIN5 = 1e-6
QUICK_PEER_CASES = 256
LIMIT_SLACK_RAD = 1e-12
"""Round-off slack [rad] on a joint limit, the same as `rpf.ik.within_limits`."""


def pose_from_printed(pose: dict) -> np.ndarray:
    """Pose [m] from printed p [mm] and n, s, a (made orthonormal)."""
    R = tf.orthonormalize(np.column_stack([pose["n"], pose["s"], pose["a"]]))
    return tf.pose_from_rotation_translation(R, np.asarray(pose["p_mm"]) / 1000.0)


def fk_residual(robot: Robot, q: np.ndarray, T: np.ndarray) -> tuple[float, float]:
    """Largest position [m] and angle [rad] error of fk(q) vs T."""
    Tq = robot.fk(q)
    e_pos = float(np.abs(Tq[..., :3, 3] - T[..., :3, 3]).max(initial=0.0))
    e_rot = float(np.max(tf.rotation_angle_between(Tq[..., :3, :3], T[..., :3, :3]),
                         initial=0.0))
    return e_pos, e_rot


def rows_in_limits(robot: Robot, sol) -> np.ndarray:
    """Which rows of one `solve` result fit the joint limits (a 2 pi copy counts).

    Uses `rpf.ik.within_limits`; invalid rows are False.
    """
    return np.isin(np.arange(sol.q.shape[0]), ik.within_limits(robot, sol).branch)


def joints_outside(robot: Robot, q: np.ndarray) -> list[int]:
    """1-based joints of q [rad] with no 2 pi copy inside the limits."""
    out = []
    for j, v in enumerate(q):
        k = np.ceil((robot.lower[j] - LIMIT_SLACK_RAD - v) / (2 * np.pi))
        if v + 2 * np.pi * k > robot.upper[j] + LIMIT_SLACK_RAD:
            out.append(j + 1)
    return out


def _alpha(K) -> np.ndarray:
    return np.array([K[0] * np.pi / 2, 0.0 if K[1] > 0 else np.pi, K[2] * np.pi / 2,
                     K[3] * np.pi / 2, K[4] * np.pi / 2, 0.0 if K[5] > 0 else np.pi])


def printed_equation_checks(seed: int = 3) -> list[dict]:
    """Evaluate printed equations on arms with one K changed.

    The arms differ from the IRB 1400's K in one entry.

    Returns one dict per check with the equation, the K set, the printed result's
    error and rpf's general form's error (from the true joint angles by FK).
    """
    rng = np.random.default_rng(seed)
    out = []
    base_K = (-1, 1, 1, -1, 1, 1)
    cases = (("Eq. 9 (wrist centre)", 5), ("Eq. 19 (theta1)", 0),
             ("Eqs. 45-46 (theta4 projections)", 3), ("Eqs. 53-54 (theta5)", 4))
    for name, k_index in cases:
        K = list(base_K)
        K[k_index] = -K[k_index]
        robot = Robot.from_dh("check", a=[0.15, 0.6, -0.12, 0, 0, 0.0],
                              d=[0.475, 0.05, 0.03, 0.72, 0, 0.085], alpha=_alpha(K))
        q = rng.uniform(-2.0, 2.0, 6)
        th = robot.theta(q)
        F = robot.fk_frames(q)
        p6, a = F[6][:3, 3], F[6][:3, 2]
        if k_index == 5:
            printed = float(np.linalg.norm(p6 - robot.d[5] * a - F[4][:3, 3]))
            general = float(np.linalg.norm(p6 - K[5] * robot.d[5] * a - F[4][:3, 3]))
            unit = "m"
        elif k_index == 0:
            pw = F[4][:3, 3]
            D = robot.d[1] + K[1] * robot.d[2]
            r = np.sqrt(pw[0] ** 2 + pw[1] ** 2 - D**2)
            A = -np.sign(np.cos(th[0]) * pw[0] + np.sin(th[0]) * pw[1])
            t_printed = np.arctan2(-A * pw[1] * r - pw[0] * D,
                                   -A * pw[0] * r + pw[1] * D)
            t_general = np.arctan2(-A * pw[1] * r + K[0] * pw[0] * D,
                                   -A * pw[0] * r - K[0] * pw[1] * D)
            printed = float(abs(tf.wrap_to_pi(t_printed - th[0])))
            general = float(abs(tf.wrap_to_pi(t_general - th[0])))
            unit = "rad"
        elif k_index == 3:
            z4, x3, y3 = F[4][:3, 2], F[3][:3, 0], F[3][:3, 1]
            t_printed = np.arctan2(-(z4 @ x3), z4 @ y3)
            t_general = np.arctan2(K[3] * (z4 @ x3), -K[3] * (z4 @ y3))
            printed = float(abs(tf.wrap_to_pi(t_printed - th[3])))
            general = float(abs(tf.wrap_to_pi(t_general - th[3])))
            unit = "rad"
        else:
            x4, y4 = F[4][:3, 0], F[4][:3, 1]
            t_printed = np.arctan2(K[5] * (x4 @ a), -K[5] * (y4 @ a))
            t_general = np.arctan2(K[4] * K[5] * (x4 @ a), -K[4] * K[5] * (y4 @ a))
            printed = float(abs(tf.wrap_to_pi(t_printed - th[4])))
            general = float(abs(tf.wrap_to_pi(t_general - th[4])))
            unit = "rad"
        out.append({"equation": name, "K": tuple(K), "printed": printed,
                    "general": general, "unit": unit})
    return out


def puma_path_check(robot: Robot, rows_deg) -> dict:
    """FK/IK check of thesis Table 6.2 and its orientation steps."""
    q = np.deg2rad(np.asarray(rows_deg, dtype=float))
    T = robot.fk(q)
    found, labels = [], []
    for qi, Ti in zip(q, T, strict=True):
        sol = ik.solve(robot, Ti, q_seed=qi)
        dq = np.abs(tf.wrap_to_pi(sol.solutions - qi)).max(axis=1)
        k = int(np.argmin(dq))
        found.append(float(dq[k]))
        labels.append(tuple(int(c) for c in sol.config[np.flatnonzero(sol.valid)[k]]))
    corrected = q.copy()
    corrected[:, 5] = q[:, 0]
    Tc = robot.fk(corrected)
    step = tf.rotation_angle_between(T[:-1, :3, :3], T[1:, :3, :3])
    step_c = tf.rotation_angle_between(Tc[:-1, :3, :3], Tc[1:, :3, :3])
    suspect = np.flatnonzero(np.abs(q[:, 5] - q[:, 0]) > np.deg2rad(1e-3))
    return {"T": T, "found_rad": np.array(found), "labels": labels,
            "sum235_rad": q[:, 1] + q[:, 2] + q[:, 4],
            "step_printed_rad": step, "step_corrected_rad": step_c,
            "suspect_points": suspect + 1}


def _found(mine: np.ndarray, pq: np.ndarray) -> bool:
    dq = np.abs(tf.wrap_to_pi(mine - pq))
    if (dq.max(axis=1) < MATCH_TOL_RAD).any():
        return True
    if abs(np.sin(pq[4])) >= SINGULAR_SIN5:
        return False
    rest = dq[:, [0, 1, 2, 4]].max(axis=1) < MATCH_TOL_RAD
    plus = np.abs(tf.wrap_to_pi(mine[:, 3] + mine[:, 5] - pq[3] - pq[5]))
    minus = np.abs(tf.wrap_to_pi(mine[:, 3] - mine[:, 5] - pq[3] + pq[5]))
    return bool((rest & ((plus < MATCH_TOL_RAD) | (minus < MATCH_TOL_RAD))).any())


def peer_summary(quick: bool = False) -> list[dict]:
    """Counts and largest errors on the peer suite (``rpf.refdata.opw_cases``)."""
    from scipy.spatial.transform import Rotation

    from rpf.refdata import opw_cases

    data = opw_cases()
    rows = []
    for name, p in data["parameters"].items():
        geo = {k: p[k] for k in ("a1", "a2", "b", "c1", "c2", "c3", "c4")}
        robot = Robot.from_opw(name, **geo, offsets=p["offsets_rad"],
                               sign_corrections=p["sign_corrections"],
                               lower=np.full(6, -2 * np.pi),
                               upper=np.full(6, 2 * np.pi))
        cases = [c for c in data["cases"] if c["parameters"] == name]
        if quick:
            cases = cases[:QUICK_PEER_CASES]
        T = np.array([tf.pose_from_rotation_translation(
            Rotation.from_quat(c["quaternion_xyzw"]).as_matrix(), c["translation_m"])
            for c in cases])
        sol = ik.solve_batch(robot, T)
        e_pos, e_rot = fk_residual(robot, sol.q[sol.valid],
                                   np.repeat(T[:, None], 8, axis=1)[sol.valid])
        n_peer = n_peer_ok = n_found = n_true = 0
        for i, c in enumerate(cases):
            mine = sol.q[i][sol.valid[i]]
            n_true += _found(mine, np.deg2rad(c["joints_deg"]))
            P = np.deg2rad(np.array(c["solutions_deg"], dtype=float))
            P = P[np.isfinite(P).all(axis=1)]
            n_peer += len(P)
            Tp = robot.fk(P)
            ok = ((np.abs(Tp[:, :3, 3] - T[i, :3, 3]).max(axis=1) < PEER_SELF_TOL)
                  & (tf.rotation_angle_between(Tp[:, :3, :3], T[i, :3, :3])
                     < PEER_SELF_TOL))
            n_peer_ok += int(ok.sum())
            n_found += sum(_found(mine, pq) for pq in P[ok])
        rows.append({"robot": name, "K": robot.K, "kind": robot.kind,
                     "cases": len(cases), "rpf_solutions": int(sol.valid.sum()),
                     "max_pos_m": e_pos, "max_rot_rad": e_rot, "peer_solutions": n_peer,
                     "peer_self_consistent": n_peer_ok, "peer_found": n_found,
                     "true_found": n_true})
    return rows


def limits_text(robot: Robot, q: np.ndarray) -> str:
    """"yes" when q [rad] fits the joint limits, else "no: q1, q2" naming the joints."""
    if not np.all(np.isfinite(q)):
        return ""
    bad = joints_outside(robot, q)
    return "yes" if not bad else "no: " + ", ".join(f"q{j}" for j in bad)
