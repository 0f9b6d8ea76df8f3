"""Benchmark Jacobians (RPFJM, Pinocchio, Robotics Toolbox) and the 2-3 envelope.

Run: ``python bench/bench_jacobian.py``. Jacobian times are per configuration on the
PUMA 560 (rpf ``puma560`` = the Robotics Toolbox ``Puma560`` D-H model), best of
several repeats (``time.perf_counter``), all in one process. The envelope time is
for the ABB IRB 1400 wrist centre at the stated resolution.
"""

from __future__ import annotations


import numpy as np
from _timing import best_per_call
import pinocchio as pin

import rpf
from rpf import jacobian as jac
from rpf import workspace as ws

N_CALLS = 2000
REPEATS = 5
RATIO_REPEATS = 21
N_BATCH = 1000
ENVELOPE_STEP_DEG = 0.5
ENVELOPE_DELTA_M = 0.005


def best_s(fn, n=N_CALLS, repeats=REPEATS) -> float:
    return best_per_call(fn, n, repeats)


def main() -> None:
    robot = rpf.load_robot("puma560")
    model, data = rpf.build_model(robot)
    fid = model.getFrameId("flange")
    rng = np.random.default_rng(0)
    q = rng.uniform(robot.lower, robot.upper)
    Q = rng.uniform(robot.lower, robot.upper, (N_BATCH, 6))
    rows = []
    t_pin = best_s(lambda: pin.computeFrameJacobian(model, data, q, fid, pin.LOCAL))
    rows.append(("Pinocchio computeFrameJacobian (raw)", t_pin))
    rows.append(("rpf.jacobian.jacobian (Pinocchio, checks)",
                 best_s(lambda: jac.jacobian(robot, q, frame="local", link="flange"))))
    rows.append(("rpf.jacobian.rpfjm (Appendix A, one q)",
                 best_s(lambda: jac.rpfjm(robot, q), n=N_CALLS // 4)))
    rows.append((f"rpf.jacobian.rpfjm (batch of {N_BATCH}, per q)",
                 best_s(lambda: jac.rpfjm(robot, Q), n=5) / N_BATCH))
    check = ""
    try:
        import roboticstoolbox as rtb

        puma = rtb.models.DH.Puma560()
        rows.append(("Robotics Toolbox Puma560.jacob0", best_s(lambda: puma.jacob0(q),
                                                               n=N_CALLS // 4)))
        err = np.abs(puma.jacob0(q) - jac.jacobian_aligned(robot, q, link="flange"))
        check = ("jacob0 vs rpf LOCAL_WORLD_ALIGNED flange Jacobian: max |diff| "
                 f"{err.max():.2e}")
    except ImportError:  # pragma: no cover - optional bench extra
        check = "roboticstoolbox not installed: jacob0 skipped"
    print("Jacobian of the PUMA 560 flange, per configuration")
    print(f"{'method':48s} {'time [us]':>10s} {'/ Pinocchio':>12s}")
    for name, t in rows:
        print(f"{name:48s} {t * 1e6:10.2f} {t / t_pin:12.1f}")
    # the ratio of issue 14 from interleaved repeats (both see the same load)
    a, b = np.inf, np.inf
    for _ in range(RATIO_REPEATS):
        a = min(a, best_s(lambda: jac.jacobian(robot, q, frame="local",
                                               link="flange"), repeats=1))
        b = min(b, best_s(lambda: pin.computeFrameJacobian(model, data, q, fid,
                                                           pin.LOCAL), repeats=1))
    print(f"rpf.jacobian.jacobian / raw Pinocchio = {a / b:.2f} ({a * 1e6:.2f} / "
          f"{b * 1e6:.2f} us, best of {RATIO_REPEATS} interleaved; target <= 2.0: "
          f"{'ok' if a / b <= 2.0 else 'MISSED'})")
    print(check)
    err = np.abs(jac.rpfjm(robot, Q) - jac.jacobian(robot, Q, frame="local",
                                                     link="flange")).max()
    print(f"RPFJM vs Pinocchio over {N_BATCH} configurations: max |diff| {err:.2e}")

    irb = rpf.load_robot("abb_irb1400")
    t_env = best_s(lambda: ws.envelope_23(irb, step_deg=ENVELOPE_STEP_DEG,
                                          delta=ENVELOPE_DELTA_M), n=1, repeats=3)
    env = ws.envelope_23(irb, step_deg=ENVELOPE_STEP_DEG, delta=ENVELOPE_DELTA_M)
    t_rev = best_s(lambda: ws.envelope_123(irb, env), n=1, repeats=3)
    t_mesh = best_s(lambda: ws.envelope_123(irb, env).faces, n=1, repeats=3)
    swept = ws.envelope_123(irb, env)
    t_val = best_s(lambda: ws.validate_envelope(env), n=1, repeats=1)
    print(f"\nABB IRB 1400 wrist-centre envelope: q2/q3 step {ENVELOPE_STEP_DEG} deg "
          f"({len(env.samples)} points), delta {ENVELOPE_DELTA_M * 1e3:g} mm "
          f"(grid {env.occupancy.shape[1]} x {env.occupancy.shape[0]})")
    print(f"  2-3 envelope (FBP + contours): {t_env * 1e3:8.1f} ms")
    print(f"  1-2-3 envelope (integrated volume): {t_rev * 1e3:7.1f} ms")
    print(f"  1-2-3 closed mesh (caps, union; {len(swept.faces)} faces): "
          f"{t_mesh * 1e3:7.1f} ms; volume {swept.volume:.4f} m^3 integrated, "
          f"{swept.mesh_volume:.4f} m^3 mesh")
    print(f"  validation (dense sampling 0.05 deg): {t_val * 1e3:.1f} ms")


if __name__ == "__main__":
    main()
