"""Root loci and saturated one-joint responses.

Root loci (Figures 6.13-6.36) and saturated one-joint responses (Figure 6.38).
"""

from __future__ import annotations

from dataclasses import dataclass

import control as ct
import numpy as np
from scipy.integrate import solve_ivp

from rpf.control.pi import PIDesign, check_positive
from rpf.motor import DCMotor, check_motor


@dataclass(frozen=True, eq=False)
class RootLocus:
    """Root-locus data of one open loop (``control.root_locus_map``)."""

    name: str
    gains: np.ndarray  # (n_k,)
    loci: np.ndarray  # (n_k, n_poles) complex [rad/s]
    poles: np.ndarray  # open-loop poles
    zeros: np.ndarray  # open-loop zeros


def root_loci(
    motor: DCMotor, load_inertia: float = 0.0, zero: float | None = None, gains=None
) -> tuple[RootLocus, RootLocus, RootLocus]:
    """Velocity, position and position-with-zero loci.

    Velocity, position and position-with-zero root loci (Figures 6.13-6.36).

    ``zero`` [rad/s] is the added open-loop zero ``(s + zero) / zero`` of Figure 6.21;
    the thesis gives no value, the default is half the slow (mechanical) pole.
    """
    check_motor(motor)
    if zero is None:
        zero = 0.5 * abs(float(np.real(motor.poles(load_inertia)[0])))
    if not zero > 0.0:
        raise ValueError(f"the added zero must be > 0 rad/s, got {zero}")
    s = ct.tf("s")
    loops = (
        ("velocity", motor.velocity_tf(load_inertia)),
        ("position", motor.position_tf(load_inertia)),
        ("position + zero", motor.position_tf(load_inertia) * (s + zero) / zero),
    )
    out = []
    for name, sys in loops:
        data = ct.root_locus_map(sys, gains=gains)
        out.append(
            RootLocus(
                name,
                np.asarray(data.gains),
                np.asarray(data.loci),
                np.asarray(data.poles),
                np.asarray(data.zeros),
            )
        )
    return tuple(out)


@dataclass(frozen=True, eq=False)
class JointResponse:
    """Time response of one joint under saturated PI.

    Time response of one motor-driven joint with a saturated PI loop.
    """

    t: np.ndarray  # [s]
    reference: np.ndarray  # [rad], joint side
    q: np.ndarray  # [rad]
    voltage: np.ndarray  # [V], applied (after saturation)
    current: np.ndarray  # [A]
    saturated: np.ndarray  # bool, |PI output| > v_max

    @property
    def error(self) -> np.ndarray:
        """reference - q [rad]."""
        return self.reference - self.q


def joint_response(
    motor: DCMotor,
    design: PIDesign,
    reference,
    t,
    load_inertia: float = 0.0,
    v_max: float | None = None,
    rtol: float = 1e-8,
) -> JointResponse:
    """Simulate one motor-driven joint under PI control.

    Simulate one joint (Eqs. 157-158 with gear and link inertia) under PI control.

    ``reference`` is a callable ``t -> q_ref`` [rad] (vectorised). The voltage is
    clipped to ``+-v_max`` with back-calculation anti-windup; the armature
    inductance is kept (Eq. 178). Integrated with LSODA; starts at rest at
    ``reference(t[0])``.
    """
    check_motor(motor)
    if not isinstance(design, PIDesign):
        raise TypeError(f"design must be a PIDesign, got {type(design).__name__}")
    t = np.asarray(t, dtype=float)
    if (t.ndim != 1 or t.size < 2 or not np.isfinite(t).all()
            or np.any(np.diff(t) <= 0)):
        raise ValueError("t must be an increasing 1-D array of >= 2 finite times [s]")
    v = (motor.max_voltage if v_max is None
         else check_positive(v_max, "v_max", "V", allow_inf=True))
    g, kt, kb = motor.gear_ratio, motor.torque_constant, motor.back_emf
    sign = np.sign(g)
    j_joint = g * g * motor.inertia + float(load_inertia)

    def volts(tt, x):
        u = design.kp * (reference(tt) - x[0]) + design.ki * x[3]
        return u, np.clip(u, -v, v)

    def rhs(tt, x):
        q, qd, i, _ = x
        u, va = volts(tt, x)
        di = (sign * va - motor.resistance * i - kb * g * qd) / motor.inductance
        qdd = (g * kt * i - g * g * motor.damping * qd) / j_joint
        return [qd, qdd, di, reference(tt) - q + (va - u) / design.kp]

    x0 = [float(reference(t[0])), 0.0, 0.0, 0.0]
    sol = solve_ivp(
        rhs,
        (t[0], t[-1]),
        x0,
        method="LSODA",
        t_eval=t,
        rtol=rtol,
        atol=1e-10,
        max_step=(t[-1] - t[0]) / 200,
    )
    if not sol.success:
        raise RuntimeError(f"joint_response integration failed: {sol.message}")
    u, va = volts(t, sol.y)
    return JointResponse(
        t,
        np.broadcast_to(reference(t), t.shape).astype(float),
        sol.y[0],
        sign * va,
        sol.y[2],
        np.abs(u) > v,
    )


__all__ = ["JointResponse", "RootLocus", "joint_response", "root_loci"]
