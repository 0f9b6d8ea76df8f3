"""PI loops of one joint: thesis rule and design.

PI loops of one joint: thesis rule, loop-shaping design, evaluation.

The loop of one joint is ``u = C(s) (q_ref - q)`` with ``C(s) = kp + ki / s`` [V/rad]
acting on the joint-angle error, and the plant ``q / u = P_m(s) / |G|`` where ``P_m`` is
the motor position transfer function of thesis Eq. 161 (`DCMotor.position_tf`) with
the link inertia reflected to the motor. `thesis_pi` is the thesis rule (Eqs. 175-177)
evaluated as printed; `design_pi` is a loop-shaping design that meets stated margins.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import control as ct
import numpy as np
from scipy.optimize import brentq

from rpf.motor import DCMotor, check_motor
from rpf.units import RPM_PER_RAD_S

PM_MIN_DEG: float = 60.0
"""Phase margin that `design_pi` guarantees by default [deg]."""
GM_MIN_DB: float = 10.0
"""Gain margin that `design_pi` guarantees by default [dB]."""
OVERSHOOT_MAX_PCT: float = 15.0
"""Largest step overshoot `design_pi` accepts by default [%]."""
PM_GUARD_DEG: float = 5.0
"""Extra phase margin designed in for the link-inertia variation [deg]."""
INTEGRAL_RATIO: float = 10.0
"""Crossover over PI corner frequency, omega_c / (ki / kp) [-]."""
TEST_STEP_RAD: float = np.deg2rad(1.0)
"""Step input for which `design_pi` forbids voltage saturation [rad]."""
STEP_WINDOW_CYCLES: float = 60.0
"""Step responses span this many 1 / omega_c [-]."""
BISECTION_STEPS: int = 30
"""Halvings of omega_c `design_pi` tries before it gives up [-]."""
_W_MIN_RAD_S, _W_MAX_RAD_S = 1e-3, 1e6  # crossover search bracket [rad/s]


def check_positive(value, name: str, unit: str, *, allow_inf: bool = False) -> float:
    """``value`` as a float > 0 (finite unless ``allow_inf``); ValueError otherwise.

    ``unit`` is printed in the message, e.g. ``check_positive(0, "step_rad",
    "rad")`` raises "step_rad must be a finite number > 0 [rad], got 0".
    """
    if isinstance(value, bool) or not isinstance(value, int | float | np.number):
        raise TypeError(f"{name} must be a number [{unit}], got {value!r}")
    v = float(value)
    if not (v > 0.0 and (allow_inf or np.isfinite(v))):
        kind = "a number > 0 (inf allowed)" if allow_inf else "a finite number > 0"
        raise ValueError(f"{name} must be {kind} [{unit}], got {value!r}")
    return v


@dataclass(frozen=True, eq=False)
class PIDesign:
    """A PI position loop of one joint, evaluated.

    A PI position loop of one joint and its evaluation (python-control).

    ``kp`` [V/rad] and ``ki`` [V/(rad s)] are the gains applied to the joint-angle
    error (for `thesis_pi`: ``kp = gain K_P``, ``ki = gain K_I``). Margins come from
    ``control.stability_margins`` and the step figures from ``control.step_info`` of
    the linear closed loop at ``load_inertia``; ``peak_step_voltage`` is the largest
    voltage of that linear loop for a step of ``step_rad``.
    """

    method: str  # "thesis" or "designed"
    kp: float
    ki: float
    load_inertia: float  # joint side [kg m^2]
    gain_margin_db: float  # inf when the phase never crosses -180 deg
    phase_margin_deg: float
    crossover: float  # gain crossover [rad/s]
    closed_loop_poles: np.ndarray
    stable: bool
    overshoot_pct: float
    settling_time: float  # [s], 2 % band
    rise_time: float  # [s]
    step_rad: float
    peak_step_voltage: float  # [V]
    specs: dict = field(default_factory=dict)  # what design_pi was asked for
    thesis_terms: dict = field(default_factory=dict)  # K_P, K_I, Gain as printed
    kd: float = 0.0  # derivative gain on the measured joint angle [V s/rad]
    derivative_pole: float = np.inf  # first-order filter of the derivative [rad/s]
    peak_step_current: float = np.nan  # [A], linear loop, step of step_rad

    def controller(self) -> ct.TransferFunction:
        """The loop controller C(s) [V/rad].

        ``kp + ki / s`` for a PI; with ``kd > 0`` the filtered derivative
        ``kd p_f s / (s + p_f)`` is added (``p_f = derivative_pole``).
        """
        if self.kd == 0.0:
            return ct.tf([self.kp, self.ki], [1.0, 0.0])
        pf = self.derivative_pole
        num = [self.kp + self.kd * pf, self.kp * pf + self.ki, self.ki * pf]
        return ct.tf(num, [1.0, pf, 0.0])

    def reference_controller(self) -> ct.TransferFunction:
        """The part of C(s) that acts on the reference, kp + ki / s.

        The derivative acts on the measured angle only, so the voltage law is
        ``u = C_r(s) q_ref - C(s) q``; for a PI the two are the same.
        """
        return ct.tf([self.kp, self.ki], [1.0, 0.0])

    def meets(self) -> bool:
        """True when every entry of ``specs`` is satisfied."""
        s = self.specs
        return bool(
            self.stable
            and self.phase_margin_deg >= s.get("phase_margin_deg", -np.inf)
            and self.gain_margin_db >= s.get("gain_margin_db", -np.inf)
            and self.overshoot_pct <= s.get("overshoot_pct", np.inf)
            and self.peak_step_voltage <= s.get("v_max", np.inf)
            and ("i_max" not in s or self.peak_step_current <= s["i_max"])
        )


def check_specs(gain_margin_db, overshoot_pct, step_rad, load_inertia,
                motor: DCMotor) -> None:
    """The specs shared by `design_pi` and `design_pid`; ValueError naming one."""
    if np.isnan(gain_margin_db) or gain_margin_db == np.inf:
        raise ValueError(f"gain_margin_db must be a number < inf [dB], got "
                         f"{gain_margin_db!r}")
    if not overshoot_pct >= 0.0:
        raise ValueError(f"overshoot_pct must be >= 0 [%], got {overshoot_pct!r}")
    check_positive(step_rad, "step_rad", "rad")
    motor.total_inertia(load_inertia)  # checks load_inertia


def joint_plant(motor: DCMotor, load_inertia: float = 0.0) -> ct.TransferFunction:
    """Joint angle over voltage, P_m(s) / |G| [rad/V].

    Joint angle over voltage, P_m(s) / |G| [rad/V] (thesis Eq. 161 with gear).
    """
    return check_motor(motor).position_tf(load_inertia) / motor.gear_magnitude


def evaluate_pi(
    motor: DCMotor,
    kp: float,
    ki: float,
    load_inertia: float = 0.0,
    *,
    method: str = "custom",
    step_rad: float = TEST_STEP_RAD,
    specs: dict | None = None,
    thesis_terms: dict | None = None,
) -> PIDesign:
    """Margins, poles and step figures of a PI loop.

    Margins, closed-loop poles and step figures of a PI loop (python-control).
    """
    check_motor(motor)
    kp, ki = float(kp), float(ki)
    if not (np.isfinite(kp) and np.isfinite(ki) and kp > 0 and ki >= 0):
        raise ValueError(f"PI gains must be finite, kp > 0, ki >= 0; got {kp}, {ki}")
    step_rad = check_positive(step_rad, "step_rad", "rad")
    motor.total_inertia(load_inertia)  # checks load_inertia
    plant = joint_plant(motor, load_inertia)
    ctrl = ct.tf([kp, ki], [1.0, 0.0])
    loop = ctrl * plant
    gm, pm, _, _, wgc, _ = ct.stability_margins(loop)
    closed = ct.feedback(loop, 1)
    poles = np.asarray(ct.poles(closed))
    stable = bool(np.all(poles.real < 0.0))
    wc = float(wgc) if np.isfinite(wgc) and wgc > 0 else 1.0
    t = np.linspace(0.0, STEP_WINDOW_CYCLES / wc, 2000)
    if stable:
        info = ct.step_info(ct.step_response(closed, timepts=t).outputs, t)
        u = ct.step_response(ct.feedback(ctrl, plant), timepts=t).outputs
        peak_v = float(np.max(np.abs(u))) * step_rad
        overshoot, settle, rise = (
            float(info[k]) for k in ("Overshoot", "SettlingTime", "RiseTime")
        )
    else:
        peak_v, overshoot, settle, rise = np.inf, np.inf, np.inf, np.inf
    gm_db = 20.0 * np.log10(float(gm)) if np.isfinite(gm) and gm > 0 else np.inf
    return PIDesign(
        method,
        kp,
        ki,
        float(load_inertia),
        gm_db,
        float(pm),
        float(wgc),
        poles,
        stable,
        overshoot,
        settle,
        rise,
        float(step_rad),
        peak_v,
        dict(specs or {}),
        dict(thesis_terms or {}),
    )


def thesis_gain(motor: DCMotor, v_max: float) -> float:
    """The Gain of thesis Eq. 177, as printed.

    Gain of thesis Eq. 177, V_max / (60 / 2 pi) (K_t / (B_m R_m) + K_t K_b).

    Evaluated exactly as printed with SI values (the printed expression mixes
    units; ``B_m = 0`` makes it infinite and is rejected).
    """
    if check_motor(motor).damping <= 0.0:
        raise ValueError("thesis Eq. 177 divides by B_m: the motor has zero damping")
    kt, kb, r, b = (
        motor.torque_constant,
        motor.back_emf,
        motor.resistance,
        motor.damping,
    )
    return float(v_max) / RPM_PER_RAD_S * (kt / (b * r) + kt * kb)


def thesis_pi(
    motor: DCMotor, v_max: float | None = None, load_inertia: float = 0.0
) -> PIDesign:
    """The thesis PI rule, Eqs. 175-177, evaluated honestly.

    ``K_P = R_m`` (Eq. 175), ``K_I = L_m`` (Eq. 176) and ``Gain`` (Eq. 177); the
    applied controller is ``Gain (K_P + K_I / s)`` on the joint-angle error, which is
    the reading of thesis Figures 6.37 and 6.42 (gain block in front of the PI).

    Parameters
    ----------
    motor : DCMotor
    v_max : float, optional
        Amplifier limit [V] of Eq. 177; default ``motor.max_voltage`` (40 V).
    load_inertia : float
        Joint-side link inertia [kg m^2] at which the loop is evaluated.

    Notes
    -----
    Nothing is assumed about stability: the returned `PIDesign` holds the closed-loop
    poles and margins computed with python-control. The ratio ``K_I / K_P = L / R``
    puts the PI zero at ``-L/R`` (about -0.002 rad/s), so the integral action is
    negligible and the rule is in effect a proportional controller.

    Examples
    --------
    >>> from rpf.motor import thesis_motors
    >>> d = thesis_pi(thesis_motors()[0])
    >>> round(d.thesis_terms["Gain"], 1), round(d.phase_margin_deg, 1), d.stable
    (300.8, 64.0, True)
    """
    v = (check_motor(motor).max_voltage if v_max is None
         else check_positive(v_max, "v_max", "V"))
    gain = thesis_gain(motor, v)
    terms = {"K_P": motor.resistance, "K_I": motor.inductance, "Gain": gain, "v_max": v}
    return evaluate_pi(
        motor,
        gain * motor.resistance,
        gain * motor.inductance,
        load_inertia,
        method="thesis",
        thesis_terms=terms,
        specs={"v_max": v},
    )


def _phase_deg(motor: DCMotor, load_inertia: float, w: float) -> float:
    # Unwrapped phase of P(jw): -90 deg (integrator) minus the quadratic's angle.
    a, b, c = motor._characteristic(load_inertia)
    return -90.0 - np.degrees(np.arctan2(b * w, c - a * w * w))


def _gains_at(motor: DCMotor, load_inertia: float, wc: float, ratio: float):
    plant = joint_plant(motor, load_inertia)
    kp = 1.0 / abs(complex(plant(1j * wc)) * (1.0 - 1j / ratio))
    return kp, kp * wc / ratio


def design_pi(
    motor: DCMotor,
    load_inertia: float = 0.0,
    *,
    phase_margin_deg: float = PM_MIN_DEG,
    gain_margin_db: float = GM_MIN_DB,
    overshoot_pct: float = OVERSHOOT_MAX_PCT,
    v_max: float | None = None,
    step_rad: float = TEST_STEP_RAD,
    ratio: float = INTEGRAL_RATIO,
    max_crossover: float = np.inf,
) -> PIDesign:
    """A PI loop shaped for margins and bandwidth.

    A PI loop shaped for margins, bandwidth and no voltage saturation.

    The crossover ``omega_c`` is the highest frequency at which the loop with the
    PI corner at ``omega_c / ratio`` still has ``phase_margin_deg + PM_GUARD_DEG``
    of phase margin; because the plant's mechanical pole is ``(B R + K_t K_b) /
    (R (J + J_load / G^2))``, the bandwidth follows the reflected link inertia.
    ``kp`` makes ``|C P| = 1`` at ``omega_c``. If a step of ``step_rad`` would need
    more than ``v_max`` (or ``omega_c > max_crossover``), ``omega_c`` is lowered by
    bisection until it does not.

    Returns
    -------
    PIDesign
        With ``specs`` = the requested margins, overshoot and ``v_max``;
        ``design.meets()`` is checked before returning.

    Raises
    ------
    ValueError
        If no crossover meets the specifications.

    Examples
    --------
    >>> from rpf.motor import thesis_motors
    >>> d = design_pi(thesis_motors()[0], load_inertia=3.0)
    >>> d.meets(), round(d.phase_margin_deg, 1), round(d.crossover, 1)
    (True, 65.0, 8.3)
    """
    v = (check_motor(motor).max_voltage if v_max is None
         else check_positive(v_max, "v_max", "V", allow_inf=True))
    if not 0.0 < phase_margin_deg < 90.0:
        raise ValueError(f"phase margin must be in (0, 90) deg, got {phase_margin_deg}")
    if not ratio > 1.0:
        raise ValueError(f"ratio (omega_c / PI corner) must be > 1, got {ratio}")
    check_specs(gain_margin_db, overshoot_pct, step_rad, load_inertia, motor)
    max_crossover = check_positive(max_crossover, "max_crossover", "rad/s",
                                   allow_inf=True)
    target = phase_margin_deg + PM_GUARD_DEG + np.degrees(np.arctan(1.0 / ratio))

    def excess(w):
        return 180.0 + _phase_deg(motor, load_inertia, w) - target

    if excess(_W_MIN_RAD_S) <= 0.0:
        raise ValueError(f"{motor.name}: no crossover reaches {phase_margin_deg} deg")
    wc = brentq(excess, _W_MIN_RAD_S, _W_MAX_RAD_S, xtol=1e-10, rtol=1e-12)
    wc = min(wc, float(max_crossover))
    specs = {
        "phase_margin_deg": phase_margin_deg,
        "gain_margin_db": gain_margin_db,
        "overshoot_pct": overshoot_pct,
        "v_max": v,
        "ratio": ratio,
        "max_crossover": max_crossover,
    }

    def build(w):
        kp, ki = _gains_at(motor, load_inertia, w, ratio)
        return evaluate_pi(
            motor,
            kp,
            ki,
            load_inertia,
            method="designed",
            step_rad=step_rad,
            specs=specs,
        )

    design = build(wc)
    if not design.meets():
        best, lo, hi = None, 0.0, wc
        for _ in range(BISECTION_STEPS):  # omega_c down to 2^-steps of the PM limit
            if best is not None and hi - lo < 1e-3 * hi:
                break
            trial = build(0.5 * (lo + hi))
            if trial.meets():
                best, lo = trial, 0.5 * (lo + hi)
            else:
                hi = 0.5 * (lo + hi)
        if best is None:
            raise ValueError(f"{motor.name}: no PI design meets {specs}")
        design = best
    return design


__all__ = ["PIDesign", "check_positive", "design_pi", "evaluate_pi", "joint_plant",
           "thesis_gain", "thesis_pi"]
