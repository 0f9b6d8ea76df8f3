"""PID loops of one joint placed from the plant poles.

A PID position loop of one joint, placed from the motor's poles.

The plant of one joint is ``q / u = K / (s (s + p_m)(s + p_e))`` (thesis Eq. 161 with
the gear and the reflected link inertia), ``p_m`` the mechanical and ``p_e`` the
electrical pole of Eq. 162. A PI on the position error must keep its crossover well
below ``p_m``; `design_pid` cancels ``p_m`` with the derivative zero instead, so the
crossover is limited only by the electrical pole (and by the voltage and current
limits). The derivative acts on the measured angle (no derivative kick on reference
steps): ``u = (kp + ki / s)(q_ref - q) - kd p_f s / (s + p_f) q``.
"""

from __future__ import annotations

import control as ct
import numpy as np
from scipy.optimize import brentq

from rpf.control.pi import (
    BISECTION_STEPS,
    GM_MIN_DB,
    OVERSHOOT_MAX_PCT,
    PM_GUARD_DEG,
    PM_MIN_DEG,
    TEST_STEP_RAD,
    PIDesign,
    check_positive,
    check_specs,
)
from rpf.motor import DCMotor, check_motor

PID_INTEGRAL_RATIO: float = 20.0
"""Crossover over the PI corner of `design_pid`, omega_c / z_i [-]."""
FILTER_POLE_FRACTION: float = 1.0
"""Derivative filter pole over the electrical pole, p_f / p_e [-]."""
STEP_WINDOW_INTEGRAL_TAUS: float = 6.0
"""Step responses span this many PI-corner time constants 1 / z_i [-]."""
STEP_SAMPLES: int = 2000
"""Samples of the step responses used by `evaluate_pid` [-]."""
BISECTION_RTOL: float = 1e-2
"""Relative width at which the crossover bisection stops [-]."""
LIMIT_MARGIN: float = 0.01
"""Share of the voltage and current limits `design_pid` keeps free [-].

The peaks are sampled on a grid; the margin covers the difference to the
continuous peak (and to a finer grid used by a check)."""


def plant_poles(motor: DCMotor, load_inertia: float = 0.0) -> tuple[float, float]:
    """Mechanical and electrical pole magnitudes (p_m, p_e) [rad/s].

    Raises ValueError when Eq. 162 gives a complex pair (underdamped motor), for
    which the pole-cancelling placement of `design_pid` does not apply.
    """
    s1, s2 = check_motor(motor).poles(load_inertia)
    if abs(s1.imag) > 0.0 or abs(s2.imag) > 0.0:
        raise ValueError(
            f"{motor.name}: design_pid needs real motor poles, got {s1:.4g}, {s2:.4g}"
        )
    return float(-s1.real), float(-s2.real)


def _closed_loop_ss(motor, load_inertia, kp, ki, kd, pf) -> ct.StateSpace:
    # States q, qd, i, z (integral of the error), y_f (filtered qd); input q_ref;
    # outputs q, u (voltage), i. Joint side q, motor side current.
    g = motor.gear_magnitude
    jm = motor.total_inertia(load_inertia)
    kt, kb, r, ell, b = (
        motor.torque_constant,
        motor.back_emf,
        motor.resistance,
        motor.inductance,
        motor.damping,
    )
    u_row = np.array([-kp, 0.0, 0.0, ki, -kd])  # u = u_row x + kp r
    a = np.zeros((5, 5))
    a[0, 1] = 1.0
    a[1, 1], a[1, 2] = -b / jm, kt / (jm * g)
    a[2] = u_row / ell
    a[2, 1] -= kb * g / ell
    a[2, 2] -= r / ell
    a[3, 0] = -1.0
    a[4, 1], a[4, 4] = pf, -pf
    bvec = np.array([[0.0], [0.0], [kp / ell], [1.0], [0.0]])
    c = np.vstack([[1.0, 0.0, 0.0, 0.0, 0.0], u_row, [0.0, 0.0, 1.0, 0.0, 0.0]])
    d = np.array([[0.0], [kp], [0.0]])
    return ct.ss(a, bvec, c, d)


def evaluate_pid(
    motor: DCMotor,
    kp: float,
    ki: float,
    kd: float,
    derivative_pole: float,
    load_inertia: float = 0.0,
    *,
    method: str = "pid",
    step_rad: float = TEST_STEP_RAD,
    specs: dict | None = None,
) -> PIDesign:
    """Margins, poles and step figures of a PID loop.

    Margins of ``C P`` (``control.stability_margins``), closed-loop poles, and the
    step of ``step_rad`` through the closed loop of the voltage law above
    (``control.step_info`` of q; peak |u| and |i|).
    """
    check_motor(motor)
    kp, ki, kd, pf = (float(x) for x in (kp, ki, kd, derivative_pole))
    if not (np.isfinite([kp, ki, kd, pf]).all() and kp > 0 and ki >= 0 and kd >= 0
            and pf > 0):
        raise ValueError(
            f"PID gains must be finite, kp > 0, ki >= 0, kd >= 0, p_f > 0; got "
            f"{kp}, {ki}, {kd}, {pf}"
        )
    step_rad = check_positive(step_rad, "step_rad", "rad")
    motor.total_inertia(load_inertia)  # checks load_inertia
    draft = PIDesign(method, kp, ki, float(load_inertia), np.nan, np.nan, np.nan,
                     np.zeros(0), False, np.nan, np.nan, np.nan, float(step_rad),
                     np.nan, kd=kd, derivative_pole=pf)
    loop = draft.controller() * motor.position_tf(load_inertia) / motor.gear_magnitude
    gm, pm, _, _, wgc, _ = ct.stability_margins(loop)
    closed = _closed_loop_ss(motor, load_inertia, kp, ki, kd, pf)
    poles = np.asarray(ct.poles(closed))
    stable = bool(np.all(poles.real < 0.0))
    wc = float(wgc) if np.isfinite(wgc) and wgc > 0 else 1.0
    zi = ki / kp if ki > 0 else wc / PID_INTEGRAL_RATIO
    t = np.linspace(0.0, STEP_WINDOW_INTEGRAL_TAUS / zi, STEP_SAMPLES)
    if stable:
        out = np.asarray(ct.step_response(closed, timepts=t).outputs).reshape(3, -1)
        info = ct.step_info(out[0], t)
        overshoot, settle, rise = (
            float(info[k]) for k in ("Overshoot", "SettlingTime", "RiseTime")
        )
        peak_v = float(np.max(np.abs(out[1]))) * step_rad
        peak_i = float(np.max(np.abs(out[2]))) * step_rad
    else:
        overshoot = settle = rise = peak_v = peak_i = np.inf
    gm_db = 20.0 * np.log10(float(gm)) if np.isfinite(gm) and gm > 0 else np.inf
    return PIDesign(method, kp, ki, float(load_inertia), gm_db, float(pm), float(wgc),
                    poles, stable, overshoot, settle, rise, float(step_rad), peak_v,
                    dict(specs or {}), {}, kd, pf, peak_i)


def pid_gains(motor: DCMotor, load_inertia: float, crossover: float,
              ratio: float = PID_INTEGRAL_RATIO,
              filter_fraction: float = FILTER_POLE_FRACTION):
    """Parallel PID gains of the pole-placed loop at a crossover.

    ``C(s) = k (s + z_i)(s + p_m) / (s (s + p_f))`` with ``z_i = omega_c / ratio``,
    the derivative zero on the mechanical pole ``p_m`` and ``p_f = filter_fraction
    p_e``; ``k`` makes ``|C P| = 1`` at ``omega_c``. Returns ``(kp, ki, kd, p_f)``
    of ``kp + ki / s + kd p_f s / (s + p_f)``.
    """
    p_m, p_e = plant_poles(motor, load_inertia)
    wc = check_positive(crossover, "crossover", "rad/s")
    zi, pf = wc / ratio, filter_fraction * p_e
    jw = 1j * wc
    shape = (jw + zi) * (jw + p_m) / (jw * (jw + pf))
    plant = complex(motor.position_tf(load_inertia)(jw)) / motor.gear_magnitude
    k = 1.0 / abs(shape * plant)
    ki = k * zi * p_m / pf
    kp = (k * (zi + p_m) - ki) / pf
    kd = (k - kp) / pf
    return kp, ki, kd, pf


def pid_crossover_limit(motor: DCMotor, load_inertia: float, phase_margin_deg: float,
                        ratio: float = PID_INTEGRAL_RATIO,
                        filter_fraction: float = FILTER_POLE_FRACTION) -> float:
    """Highest crossover with the given phase margin [rad/s].

    With the mechanical pole cancelled the margin is ``atan(ratio) - atan(w / p_e)
    - atan(w / p_f)``, decreasing in ``w``; for ``p_f = p_e`` the root is
    ``p_e tan((atan(ratio) - PM) / 2)`` (0.195 p_e for ratio 20 and PM 65 deg).
    """
    _, p_e = plant_poles(motor, load_inertia)
    pf = filter_fraction * p_e
    lead = np.degrees(np.arctan(ratio))

    def excess(w):
        return lead - np.degrees(np.arctan(w / p_e) + np.arctan(w / pf)) - (
            phase_margin_deg)

    if excess(0.0) <= 0.0:
        raise ValueError(f"ratio {ratio} leaves no phase for {phase_margin_deg} deg")
    return float(brentq(excess, 0.0, 1e3 * p_e, xtol=1e-12, rtol=1e-13))


def design_pid(
    motor: DCMotor,
    load_inertia: float = 0.0,
    *,
    phase_margin_deg: float = PM_MIN_DEG,
    gain_margin_db: float = GM_MIN_DB,
    overshoot_pct: float = OVERSHOOT_MAX_PCT,
    v_max: float | None = None,
    i_max: float | None = None,
    step_rad: float = TEST_STEP_RAD,
    ratio: float = PID_INTEGRAL_RATIO,
    filter_fraction: float = FILTER_POLE_FRACTION,
) -> PIDesign:
    """A PID loop placed from the plant poles.

    A PID loop placed from the plant poles, at the highest admissible bandwidth.

    The derivative zero cancels the mechanical pole ``p_m`` (at ``load_inertia``),
    the derivative filter pole sits at ``filter_fraction`` times the electrical pole
    ``p_e = R / L``-ish, and the PI corner at ``omega_c / ratio``. The crossover
    starts at `pid_crossover_limit` (``phase_margin_deg + PM_GUARD_DEG``), i.e. a
    fixed fraction of ``p_e`` (0.195 with the defaults), and is lowered by bisection
    until a step of ``step_rad`` needs at most ``v_max`` and ``i_max`` (default the
    motor's limits) and the overshoot and gain-margin specs hold.

    Returns
    -------
    PIDesign
        ``method = "pid"``, ``kd`` and ``derivative_pole`` set; ``meets()`` holds.

    Raises
    ------
    ValueError
        If the specs are out of range or no crossover meets them.

    Examples
    --------
    >>> from rpf.motor import thesis_motors
    >>> d = design_pid(thesis_motors()[0], load_inertia=3.0)
    >>> d.meets(), round(d.phase_margin_deg, 1) >= 60.0, round(d.crossover)
    (True, True, 69)
    """
    check_motor(motor)
    if not 0.0 < phase_margin_deg < 90.0:
        raise ValueError(f"phase margin must be in (0, 90) deg, got {phase_margin_deg}")
    if not ratio > 1.0:
        raise ValueError(f"ratio (omega_c / PI corner) must be > 1, got {ratio}")
    if not filter_fraction > 0.0:
        raise ValueError(f"filter_fraction must be > 0, got {filter_fraction}")
    check_specs(gain_margin_db, overshoot_pct, step_rad, load_inertia, motor)
    specs = {
        "phase_margin_deg": phase_margin_deg,
        "gain_margin_db": gain_margin_db,
        "overshoot_pct": overshoot_pct,
        "v_max": (motor.max_voltage if v_max is None
                  else check_positive(v_max, "v_max", "V", allow_inf=True)),
        "i_max": (motor.max_current if i_max is None
                  else check_positive(i_max, "i_max", "A", allow_inf=True)),
        "ratio": ratio,
        "filter_fraction": filter_fraction,
    }
    w_top = pid_crossover_limit(motor, load_inertia, phase_margin_deg + PM_GUARD_DEG,
                                ratio, filter_fraction)

    def build(w):
        gains = pid_gains(motor, load_inertia, w, ratio, filter_fraction)
        return evaluate_pid(motor, *gains, load_inertia, step_rad=step_rad,
                            specs=specs)

    keep = 1.0 - LIMIT_MARGIN

    def ok(d):
        return d.meets() and d.peak_step_voltage <= keep * specs["v_max"] and (
            d.peak_step_current <= keep * specs["i_max"])

    design = build(w_top)
    if ok(design):
        return design
    # The step peaks grow about linearly with omega_c: start the bisection there.
    scale = min(1.0, keep * specs["v_max"] / design.peak_step_voltage,
                keep * specs["i_max"] / design.peak_step_current)
    best, lo, hi = None, 0.0, w_top
    w = scale * w_top if np.isfinite(scale) and scale > 0 else 0.5 * w_top
    floor = w_top * 2.0**-BISECTION_STEPS  # as design_pi: 2^-steps of the PM limit
    for _ in range(BISECTION_STEPS):
        if w < floor:
            break
        trial = build(w)
        if ok(trial):
            best, lo = trial, w
        else:
            hi = w
        if best is not None and hi - lo < BISECTION_RTOL * hi:
            break
        w = 0.5 * (lo + hi) if best is not None or lo > 0 else 0.5 * w
    if best is None:
        raise ValueError(f"{motor.name}: no PID design meets {specs}")
    return best


__all__ = ["FILTER_POLE_FRACTION", "PID_INTEGRAL_RATIO", "design_pid", "evaluate_pid",
           "pid_crossover_limit", "pid_gains", "plant_poles"]
