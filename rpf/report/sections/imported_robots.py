"""Report section "Imported robots": ROS-Industrial URDFs through ``rpf.from_urdf``.

For each URDF shipped in ``rpf.refdata.ros_industrial()``: the classification, the
FK difference against Pinocchio run on the original file, the IK round trip, the OPW
parameters against the package's published file, and the KR 16-2 dynamics against
Pinocchio on its URDF. Every number is computed here.
"""

from __future__ import annotations

import warnings

import numpy as np

from rpf.report import Section, md_table

ORDER = 15
TITLE = "Imported robots (URDF and xacro)"

N_Q: int = 200
"""Random in-limit configurations per robot (``ctx.quick``: ``N_Q_QUICK``)."""
N_Q_QUICK: int = 10
NUMERIC_POSE_TOL_M: float = 1e-6
"""A numeric IK run reaches the pose when its position error is below this [m]."""


def _pin_fk(pin, model, data, frame_id, joints, q):
    qp = pin.neutral(model)
    for k, name in enumerate(joints):
        qp[model.joints[model.getJointId(name)].idx_q] = q[k]
    pin.framesForwardKinematics(model, data, qp)
    return data.oMf[frame_id].homogeneous, qp


def _ik_round_trip(robot, qs):
    """(worst pose error of valid rows, fraction of poses whose q is found)."""
    from rpf import ik

    worst, found = 0.0, 0
    for q in qs:
        T = robot.fk(q)
        sol = ik.solve(robot, T)
        rows = sol.q[sol.valid]
        if len(rows):
            worst = max(worst, float(np.abs(robot.fk(rows) - T).max()))
            wrapped = np.abs(np.angle(np.exp(1j * (rows - q)))).max(axis=1)
            found += bool(wrapped.min() < 1e-7)
    return worst, found / len(qs)


def _numeric(robot, qs, rng):
    from rpf import ik

    ok = 0
    for q in qs:
        q0 = np.clip(q + rng.normal(0.0, 0.2, robot.n), robot.lower, robot.upper)
        out = ik.solve_numeric(robot, robot.fk(q), q0)
        ok += bool(out.converged and out.error_pos < NUMERIC_POSE_TOL_M)
    return ok / len(qs)


def _classification(robot) -> str:
    from rpf.formats._rpf_checks import first_failure

    if robot.is_rpf:
        return f"RPF, {robot.kind}, K = {robot.K}"
    return f"not RPF: {getattr(robot, 'rpf_reason', '') or first_failure(robot)}"


def build(ctx) -> Section:
    import pinocchio as pin

    from rpf import dynamics, opw
    from rpf.formats.urdf_import import import_urdf
    from rpf.refdata import ros_industrial

    ref = ros_industrial()
    rng = np.random.default_rng(11)
    n_q = N_Q_QUICK if ctx.quick else N_Q
    rows, opw_rows, dyn_rows = [], [], []
    for entry in ctx.progress(ref["robots"], desc="imported robots"):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            res = import_urdf(entry["urdf"], name=entry["stem"])
        robot = res.robot
        model = pin.buildModelFromXML(entry["urdf"])
        data = model.createData()
        fid = model.getFrameId(res.tip_link)
        qs = rng.uniform(robot.lower, robot.upper, (n_q, robot.n))
        fk_err = max(
            float(np.abs(robot.fk(q) - _pin_fk(pin, model, data, fid, res.joints,
                                                  q)[0]).max())
            for q in qs
        )
        if robot.is_rpf:
            worst, frac = _ik_round_trip(robot, qs)
            ik_text = f"closed form: q found {frac:.0%}, worst pose error {worst:.1e}"
        else:
            ik_text = f"numeric: {_numeric(robot, qs[:5], rng):.0%} of 5 poses reached"
        rows.append([
            f"`{entry['package']}/{entry['urdf_file']}`", robot.n,
            _classification(robot), f"{fk_err:.1e}", ik_text,
        ])
        if entry["opw_yaml"] is not None:
            mine, pub = opw.to_opw(robot), opw.from_yaml(entry["opw_yaml"])
            dgeo = max(abs(mine[k] - pub[k]) for k in opw.LENGTH_KEYS)
            from rpf.robot import Robot

            published = Robot.from_opw(entry["stem"], **pub)
            dfk = float(np.abs(published.fk(qs) - robot.fk(qs)).max())
            same = mine["sign_corrections"] == pub["sign_corrections"]
            opw_rows.append([
                f"`{entry['opw_file']}`",
                ", ".join(f"{k} {pub[k]:g}" for k in opw.LENGTH_KEYS),
                f"{dgeo:.1e}", "yes" if same else "no", f"{dfk:.1e}",
            ])
        if robot.inertials is not None:
            worst_m = worst_tau = 0.0
            for q in qs[: min(n_q, 20)]:
                qd, qdd = rng.normal(0.0, 1.0, (2, robot.n))
                _, qp = _pin_fk(pin, model, data, fid, res.joints, q)
                M_pin = pin.crba(model, data, qp)
                M_pin = np.triu(M_pin) + np.triu(M_pin, 1).T
                tau_pin = pin.rnea(model, data, qp, qd, qdd)
                M = dynamics.mass_matrix(robot, q)
                tau = dynamics.inverse_dynamics(robot, q, qd, qdd)
                worst_m = max(worst_m, np.abs(M - M_pin).max() / np.abs(M_pin).max())
                worst_tau = max(worst_tau,
                                np.abs(tau - tau_pin).max() / np.abs(tau_pin).max())
            dyn_rows.append([entry["stem"], f"{worst_m:.1e}", f"{worst_tau:.1e}"])
    repos = sorted({(e["repository"], e["commit"][:8], e["licence"])
                    for e in ref["robots"]})
    cited = "; ".join(f"{r} at commit {c} ({lic})" for r, c, lic in repos)
    parts = [
        "`rpf.from_urdf` / `rpf import` read each ROS-Industrial URDF below (the "
        "package's `ROBOT.xacro` expanded with the PyPI xacro package; "
        f"{cited}), fit D-H frames to its joint axes with q = the URDF joint "
        "values, and classify the chain. FK is compared with Pinocchio run on the "
        f"original file at {n_q} random in-limit q (largest entry of T_rpf - T_pin); "
        "the IK round trip solves each pose in closed form and checks that the "
        "generating q is among the valid rows.\n",
        md_table(["URDF", "joints", "classification", "FK vs Pinocchio",
                  "IK round trip"], rows),
        "\nOPW parameters from `rpf.opw.to_opw` against the package's published "
        "file; the last column is the FK of the published offsets and sign "
        "corrections (`Robot.from_opw`) against the URDF [m]:\n",
        md_table(["published file", "published a1 .. c4 [m]", "max |rpf - published|",
                  "same signs", "FK of published set vs URDF"], opw_rows),
        "\nDynamics of the imported robots with `<inertial>` elements against "
        "Pinocchio on the original URDF (largest difference relative to the largest "
        "entry; gravity 9.81 m/s^2 along -z of base_link in both):\n",
        md_table(["robot", "mass matrix", "inverse dynamics"], dyn_rows),
    ]
    return Section(TITLE, "\n".join(parts))
