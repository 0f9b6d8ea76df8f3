"""Benchmark: rpf closed-form IK vs Robotics Toolbox ikine_a, rpf numeric IK and ikpy.

Run: ``python bench/bench_ik.py`` (needs the ``bench`` extra). One process, same
robot (Robotics Toolbox's ``Puma560``, rebuilt in rpf from the same D-H table), same
random reachable poses; prints the best-of-REPEATS time per pose, success rate,
ratios and the load average (other jobs on the machine inflate the timings).
"""

from __future__ import annotations

import os
import tempfile
import warnings

import _timing
import numpy as np

import rpf
from rpf import transforms as tf

N_POSES_SINGLE = 200  # poses for the per-call timings
N_BATCH = 10_000
REPEATS = 7
REPEATS_SLOW = 3  # RTB, numeric IK and ikpy (seconds per repeat)
N_NUMERIC = 100  # poses for the numerical solvers
N_IKPY = 30
SUCCESS_POS_M = 1e-6
SUCCESS_ROT_RAD = 1e-6
RTB_CONFIGS = ("lun", "lud", "lfn", "lfd", "run", "rud", "rfn", "rfd")


def best_time(fn, repeats=REPEATS) -> float:
    """Best wall time [s] of ``fn()`` over ``repeats`` runs."""
    return _timing.best_time(fn, repeats)


def rpf_from_rtb(dh_robot) -> rpf.Robot:
    """The kinematics of a Robotics Toolbox DHRobot as an rpf Robot (standard D-H)."""
    links = dh_robot.links
    return rpf.Robot.from_dh(
        dh_robot.name, a=[float(L.a) for L in links], d=[float(L.d) for L in links],
        alpha=[float(L.alpha) for L in links],
        theta_offset=[float(L.offset) for L in links],
        lower=np.full(6, -2 * np.pi), upper=np.full(6, 2 * np.pi))


def ok(robot, q, T) -> bool:
    Tq = robot.fk(q)
    return bool(np.abs(Tq[:3, 3] - T[:3, 3]).max() < SUCCESS_POS_M
                and tf.rotation_angle_between(Tq[:3, :3], T[:3, :3]) < SUCCESS_ROT_RAD)


def main() -> None:
    import roboticstoolbox as rtb
    from spatialmath import SE3

    load_start = os.getloadavg()
    rng = np.random.default_rng(0)
    puma_rtb = rtb.models.DH.Puma560()
    robot = rpf_from_rtb(puma_rtb)
    Q = rng.uniform(-np.pi, np.pi, (N_BATCH, 6))
    T = robot.fk(Q)
    assert np.allclose(puma_rtb.fkine(Q[0]).A, T[0], atol=1e-12), "FK mismatch with RTB"
    rows = []

    # rpf closed form, one pose (all eight branches)
    Ts = T[:N_POSES_SINGLE]
    rpf.ik.solve(robot, Ts[0])
    t_one = best_time(lambda: [rpf.ik.solve(robot, Ti) for Ti in Ts]) / N_POSES_SINGLE
    sols = [rpf.ik.solve(robot, Ti) for Ti in Ts]
    succ = np.mean([all(ok(robot, q, Ti) for q in s.solutions) and s.valid.any()
                    for s, Ti in zip(sols, Ts, strict=True)])
    n_branch = np.mean([s.n_valid for s in sols])
    rows.append(("rpf.ik.solve (1 pose, 8 branches)", t_one, succ, n_branch))
    seeds = Q[:N_POSES_SINGLE] + rng.normal(0.0, 0.1, (N_POSES_SINGLE, 6))
    t_seed = best_time(lambda: [rpf.ik.solve(robot, Ti, q_seed=qs)
                                for Ti, qs in zip(Ts, seeds, strict=True)])
    sols = [rpf.ik.solve(robot, Ti, q_seed=qs)
            for Ti, qs in zip(Ts, seeds, strict=True)]
    succ = np.mean([all(ok(robot, q, Ti) for q in s.solutions) and s.valid.any()
                    for s, Ti in zip(sols, Ts, strict=True)])
    rows.append(("rpf.ik.solve(..., q_seed=) (1 pose, 8 branches)",
                 t_seed / N_POSES_SINGLE, succ, np.mean([s.n_valid for s in sols])))

    # rpf closed form, batch
    rpf.ik.solve_batch(robot, T[:10])
    t_batch = best_time(lambda: rpf.ik.solve_batch(robot, T)) / N_BATCH
    sb = rpf.ik.solve_batch(robot, T)
    Tq = robot.fk(sb.q[sb.valid])
    Tt = np.repeat(T[:, None], 8, axis=1)[sb.valid]
    all_ok = (np.abs(Tq[:, :3, 3] - Tt[:, :3, 3]).max() < SUCCESS_POS_M
              and tf.rotation_angle_between(Tq[:, :3, :3], Tt[:, :3, :3]).max()
              < SUCCESS_ROT_RAD)
    rows.append((f"rpf.ik.solve_batch ({N_BATCH} poses, 8 branches)", t_batch,
                 float(all_ok and sb.valid.any(axis=1).all()), sb.n_valid.mean()))

    # Robotics Toolbox analytic IK, all eight configurations
    Tse = [SE3(Ti, check=False) for Ti in Ts]
    for c in RTB_CONFIGS:
        puma_rtb.ikine_a(Tse[0], config=c)

    def rtb_all():
        return [[puma_rtb.ikine_a(Ti, config=c) for c in RTB_CONFIGS] for Ti in Tse]

    t_rtb = best_time(rtb_all, repeats=REPEATS_SLOW) / N_POSES_SINGLE
    res = rtb_all()
    succ_rtb = np.mean([[r.success and ok(robot, r.q, Ti) for r in rs]
                        for rs, Ti in zip(res, Ts, strict=True)])
    rows.append(("RTB Puma560.ikine_a x 8 configs", t_rtb, succ_rtb,
                 8 * succ_rtb))

    # rpf numerical IK (Pinocchio), one solution per call from a random start
    Tn = T[:N_NUMERIC]
    starts = Q[:N_NUMERIC] + rng.normal(0.0, 0.5, (N_NUMERIC, 6))
    rpf.ik.solve_numeric(robot, Tn[0], starts[0])

    def numeric_all():
        return [rpf.ik.solve_numeric(robot, Ti, q0)
                for Ti, q0 in zip(Tn, starts, strict=True)]

    t_num = best_time(numeric_all, repeats=REPEATS_SLOW) / N_NUMERIC
    nres = numeric_all()
    succ_num = np.mean([r.converged and ok(robot, r.q, Ti)
                        for r, Ti in zip(nres, Tn, strict=True)])
    rows.append(("rpf.ik.solve_numeric (1 solution, start q + N(0, 0.5))", t_num,
                 succ_num, 1.0 * succ_num))

    # ikpy, one solution per call from the same starts
    try:
        import ikpy.chain

        with tempfile.NamedTemporaryFile("w", suffix=".urdf", delete=False) as fh:
            fh.write(rpf.to_urdf(robot))
            path = fh.name
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            # name the whole chain to tool0: at each moving body ikpy would
            # otherwise follow its first child, the fixed D-H frame link{i}
            elements = ["world", "base_joint", "base_link"]
            for i in range(1, robot.n + 1):
                elements += [f"joint{i}", f"body{i}"]
            elements += [f"link{robot.n}_frame", f"link{robot.n}", "flange_joint",
                         "flange", "tool0_joint", "tool0"]
            chain = ikpy.chain.Chain.from_urdf_file(path, base_elements=elements)
        os.unlink(path)
        active = [i for i, link in enumerate(chain.links)
                  if link.joint_type == "revolute"]
        mask = [i in active for i in range(len(chain.links))]
        chain.active_links_mask = np.array(mask)

        def ikpy_solve(Ti, q0):
            init = np.zeros(len(chain.links))
            init[active] = q0
            full = chain.inverse_kinematics(Ti[:3, 3], Ti[:3, :3],
                                            orientation_mode="all",
                                            initial_position=init)
            return full[active]

        def ikpy_all():
            return [ikpy_solve(Ti, q0)
                    for Ti, q0 in zip(Tn[:N_IKPY], starts[:N_IKPY], strict=True)]

        t_ikpy = best_time(ikpy_all, repeats=REPEATS_SLOW) / N_IKPY
        ires = ikpy_all()
        succ_ikpy = np.mean([ok(robot, q, Ti) for q, Ti in zip(ires, Tn, strict=False)])
        rows.append(("ikpy inverse_kinematics (1 solution, same starts)", t_ikpy,
                     succ_ikpy, 1.0 * succ_ikpy))
    except Exception as exc:  # noqa: BLE001 (the benchmark reports what failed)
        print(f"ikpy skipped: {type(exc).__name__}: {exc}")

    load_end = os.getloadavg()
    print("Load average (1, 5, 15 min) at start {:.2f} {:.2f} {:.2f}, at end "
          "{:.2f} {:.2f} {:.2f}".format(*load_start, *load_end)
          + f" on {os.cpu_count()} CPUs; times are best of "
          f"{REPEATS} (rpf closed form) or {REPEATS_SLOW} repeats.")
    print(f"Success: every returned solution reproduces the pose within "
          f"{SUCCESS_POS_M:g} m and {SUCCESS_ROT_RAD:g} rad.\n")
    print(f"{'solver':58s} {'time/pose [us]':>15s} {'success':>8s} {'sols/pose':>9s}"
          f" {'vs rpf.solve':>13s}")
    for name, t, s, nsol in rows:
        print(f"{name:58s} {t * 1e6:15.1f} {s:8.3f} {nsol:9.2f} {t / t_one:12.1f}x")
    print(f"\nikine_a (8 configurations) / rpf.ik.solve = {t_rtb / t_one:.1f}x "
          f"(acceptance >= 10x); rpf.ik.solve = {t_one * 1e6:.1f} us/pose (target "
          f"<= 30 us); solve_batch = {t_batch * 1e6:.2f} us/pose (acceptance <= 5 us)")


if __name__ == "__main__":
    main()
