"""Closed-loop simulation of a motor-driven arm.

Closed-loop simulation: six PI/PID voltage loops, DC motors, Pinocchio dynamics.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin
from scipy.integrate import solve_ivp

from rpf import transforms as tf
from rpf import _jit
from rpf.control import PIDesign, design_pi, design_pid, thesis_pi
from rpf.dynamics import motor_coupling
from rpf.model import build_model
from rpf.motor import check_robot, motors_of
from rpf.robot import Robot
from rpf.sim.path import Trajectory, path_from_poses, spline_trajectory

CURRENT_LIMIT_TIME_S: float = 1e-3
"""Time constant with which the current limiter pulls i back to +-I_max [s]."""
FEEDFORWARDS: tuple[str, ...] = (
    "none", "gravity", "computed_torque", "motor", "motor+gravity"
)
"""Voltage feed-forward choices of `simulate`."""
CONTROLLERS: tuple[str, ...] = ("designed", "thesis", "pid")
"""Per-joint loops of `simulate`: `design_pi`, `thesis_pi`, `design_pid`."""
METHODS: tuple[str, ...] = ("auto", "LSODA", "Radau", "BDF", "RK45", "RK23", "DOP853")
"""Integrators `simulate` accepts (``scipy.integrate.solve_ivp`` methods)."""
DT_OUT_S: float = 1e-3
"""Default output sample period [s]."""
MAX_OUTPUT_SAMPLES: int = 2_000_000
"""Most output samples `simulate` stores (duration / dt_out + 1).

A sample holds about 100 floats (the solver's states and the result arrays), so
the limit bounds the result near 1.6 GB; 2000 s at the default ``dt_out``."""
BYTES_PER_SAMPLE: int = 800
"""Approximate memory of one output sample [B] (for the size in the message)."""


@dataclass(frozen=True, eq=False)
class SimResult:
    """Closed-loop run of a motor-driven arm.

    Closed-loop trajectory of a motor-driven arm (arrays over ``t``).

    Joint quantities have shape (n_t, n); ``motor_torque`` is K_t i [N m] motor
    side. Energies [J] are integrated as extra states from t[0]; the balance is
    ``energy_in = copper + friction + d(kinetic) + d(potential) + d(magnetic) +
    emf_mismatch + work`` and ``energy_residual`` is what is left over.
    """

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    q_ref: np.ndarray
    voltage: np.ndarray
    current: np.ndarray
    motor_torque: np.ndarray
    saturated: np.ndarray  # bool, loop + feed-forward asked more than +-V_max
    current_limited: np.ndarray  # bool, the current limiter clipped the voltage
    energy: dict  # name -> (n_t,) array [J]
    designs: tuple[PIDesign, ...]
    controller: str
    feedforward: str
    method: str
    nfev: int
    wall_time: float  # [s]
    path_source: str = ""
    v_max: np.ndarray = field(default_factory=lambda: np.zeros(0))

    @property
    def error(self) -> np.ndarray:
        """Tracking error q_ref - q [rad]."""
        return self.q_ref - self.q

    @property
    def dt(self) -> float:
        """Output sample period [s]."""
        return float(self.t[1] - self.t[0])

    @property
    def rms_error(self) -> np.ndarray:
        """RMS tracking error per joint [rad]."""
        return np.sqrt(np.mean(self.error**2, axis=0))

    @property
    def peak_error(self) -> np.ndarray:
        """Largest |error| per joint [rad]."""
        return np.max(np.abs(self.error), axis=0)

    @property
    def peak_voltage(self) -> np.ndarray:
        """Largest |V| per motor [V]."""
        return np.max(np.abs(self.voltage), axis=0)

    @property
    def peak_current(self) -> np.ndarray:
        """Largest |i| per motor [A]."""
        return np.max(np.abs(self.current), axis=0)

    @property
    def saturation_time(self) -> np.ndarray:
        """Time each motor spends saturated [s].

        Time each motor spends in voltage saturation or current limit [s].
        """
        return np.sum(self.saturated | self.current_limited, axis=0) * self.dt

    @property
    def energy_residual(self) -> float:
        """Energy balance left-over at the end [J] (integrator error)."""
        e = self.energy
        lost = sum(e[k][-1] - e[k][0] for k in e if k != "input")
        return float(e["input"][-1] - e["input"][0] - lost)

    @property
    def real_time_factor(self) -> float:
        """Simulated seconds per wall-clock second."""
        return float((self.t[-1] - self.t[0]) / self.wall_time)


def link_inertias(robot: Robot, q_samples, which: str = "max") -> np.ndarray:
    """Largest mass-matrix diagonal over samples.

    Largest (``which="max"``) or smallest (``"min"``) diagonal of the rigid-body
    mass matrix over ``q_samples``, shape (n,) [kg m^2].
    """
    check_robot(robot)
    if which not in ("max", "min"):
        raise ValueError(f"which must be 'max' or 'min', got {which!r}")
    model, _ = build_model(robot)
    data = model.createData()
    qs = np.atleast_2d(tf.check_finite(q_samples, "q_samples"))
    if qs.ndim != 2 or qs.shape[1] != model.nq or qs.shape[0] == 0:
        raise ValueError(f"q_samples must have shape ({model.nq},) or (N >= 1, "
                         f"{model.nq}) [rad], got {np.shape(q_samples)}")
    diag = [np.diag(pin.crba(model, data, q)).copy() for q in qs]
    return np.max(diag, axis=0) if which == "max" else np.min(diag, axis=0)


def controllers_for(robot: Robot, controller: str = "designed", q_samples=None,
                    v_max: float | None = None) -> tuple[PIDesign, ...]:
    """One loop per joint at its largest inertia.

    One PI/PID loop per joint, designed/evaluated at the largest link inertia.

    ``controller`` is ``"designed"`` (`design_pi`), ``"thesis"`` (`thesis_pi`) or
    ``"pid"`` (`design_pid`). The link inertia of joint i is the largest
    ``M_ii(q)`` over ``q_samples`` (default: the robot's zero pose).
    """
    if controller not in CONTROLLERS:
        raise ValueError(f"controller must be one of {CONTROLLERS}, got {controller!r}")
    loads = link_inertias(robot, np.zeros(robot.n) if q_samples is None else q_samples)
    motors = motors_of(robot, v_max)
    if controller == "thesis":
        return tuple(thesis_pi(m, load_inertia=j) for m, j in zip(motors, loads,
                                                                    strict=True))
    rule = design_pid if controller == "pid" else design_pi
    return tuple(rule(m, j) for m, j in zip(motors, loads, strict=True))


class _Plant:
    """Right-hand side and voltage law of the loop.

    The right-hand side and the voltage law, shared by integration and output.
    """

    def __init__(self, robot, designs, trajectory, feedforward, v_max, current_limit):
        self.model, _ = build_model(robot)
        self.data = self.model.createData()
        self.n = robot.n
        ms = motors_of(robot, v_max)
        self.gam = motor_coupling(robot)
        self.gam_inv_t = np.linalg.inv(self.gam).T
        arr = lambda k: np.array([getattr(m, k) for m in ms])  # noqa: E731
        self.R, self.L, self.kt, self.kb = (arr(k) for k in (
            "resistance", "inductance", "torque_constant", "back_emf"))
        self.Jm, self.Bm = arr("inertia"), arr("damping")
        self.vmax = arr("max_voltage")
        self.imax = arr("max_current") if current_limit else np.full(self.n, np.inf)
        self.A_hat = self.gam.T @ (self.Jm[:, None] * self.gam)
        self.B_hat = self.gam.T @ (self.Bm[:, None] * self.gam)
        self.kp = np.array([d.kp for d in designs])
        self.ki = np.array([d.ki for d in designs])
        self.kd = np.array([d.kd for d in designs])
        self.pf = np.array([d.derivative_pole if d.kd > 0 else 0.0 for d in designs])
        # Motor-side inertia of each joint's linear model: rotor + J_link / G^2.
        g_diag = np.diag(self.gam)
        self.J_ff = self.Jm + np.array([d.load_inertia for d in designs]) / g_diag**2
        self.sgn = np.sign(np.diag(self.gam))
        self.traj, self.ff = trajectory, feedforward
        self._lim_gain = self.L / CURRENT_LIMIT_TIME_S
        self._kp_safe = np.where(self.kp > 0, self.kp, 1.0)
        self._jit = self._jit_args()

    def _jit_args(self):
        """The compiled right-hand side and its constant arguments, or None.

        None also for a Trajectory subclass: the kernel evaluates the cubic
        spline of `Trajectory` itself, not an overridden ``evaluate``.
        """
        if type(self.traj) is not Trajectory:
            return None
        k = _jit.kernels("rpf.sim._jit")
        if k is None:
            return None
        own = {"lim_gain": self._lim_gain, "kp_safe": self._kp_safe}
        S = np.array([own[r] if r in own else getattr(self, r) for r in k.ROWS],
                     dtype=float)
        G = np.ascontiguousarray(np.stack([self.gam, self.A_hat, self.B_hat]),
                                 dtype=float)
        traj = self.traj
        mode = {"none": k.FF_NONE, "motor": k.FF_MOTOR}.get(self.ff, k.FF_GIVEN)
        consts = (S, G, np.ascontiguousarray(traj._coef, dtype=float),
                  np.array(traj._knots, dtype=float),
                  np.ascontiguousarray(traj.points, dtype=float))
        return k.rhs, mode, mode == k.FF_GIVEN, np.zeros(self.n), consts

    def motor_voltage(self, qd_ref, qdd_ref, jerk_ref) -> np.ndarray:
        """Inverse of each joint's own linear motor model.

        ``K_b w + R/K_t (J w' + B w) + L/K_t (J w'' + B w')`` with ``w = Gamma
        qd_ref`` and ``J = J_m + J_link / G^2`` of the design (works on batches).
        """
        w, wd, wdd = (x @ self.gam.T for x in (qd_ref, qdd_ref, jerk_ref))
        i_ff = (self.J_ff * wd + self.Bm * w) / self.kt
        di_ff = (self.J_ff * wdd + self.Bm * wd) / self.kt
        return self.kb * w + self.R * i_ff + self.L * di_ff

    def gravity_voltage(self, q_ref) -> np.ndarray:
        """R Gamma^-T g(q_ref) / K_t, the gravity current's voltage."""
        tau = pin.computeGeneralizedGravity(self.model, self.data, q_ref)
        return self.R * (self.gam_inv_t @ tau) / self.kt

    def feedforward_voltage(self, q_ref, qd_ref, qdd_ref, jerk_ref=None) -> np.ndarray:
        """Feed-forward voltage of one reference sample (n,)."""
        if self.ff == "none":
            return np.zeros(self.n)
        if self.ff == "gravity":
            return self.gravity_voltage(q_ref)
        if self.ff in ("motor", "motor+gravity"):
            jerk = np.zeros(self.n) if jerk_ref is None else jerk_ref
            v = self.motor_voltage(qd_ref, qdd_ref, jerk)
            return v + self.gravity_voltage(q_ref) if self.ff == "motor+gravity" else v
        tau = pin.rnea(self.model, self.data, q_ref, qd_ref, qdd_ref)
        w = self.gam @ qd_ref
        tau_m = self.gam_inv_t @ tau + self.Jm * (self.gam @ qdd_ref) + self.Bm * w
        return self.R * tau_m / self.kt + self.kb * w

    def voltage(self, t, x, ref=None):
        """Applied and commanded voltage, joint error.

        (applied V, commanded V, error e) for a state x (or a batch (N, dim));
        ``ref`` is ``traj.evaluate(t)`` when the caller has it already.
        """
        n = self.n
        q, qd = x[..., :n], x[..., n:2 * n]
        i, z = x[..., 2 * n:3 * n], x[..., 3 * n:4 * n]
        y = x[..., 4 * n:5 * n]  # filtered velocity error of the derivative term
        q_ref, qd_ref, qdd_ref = self.traj.evaluate(t) if ref is None else ref
        e = q_ref - q
        v_cmd = self.sgn * (self.kp * e + self.ki * z + self.kd * y)
        if self.ff != "none":
            jerk = self.traj.jerk(t)
            if np.ndim(t) == 0:
                v_cmd = v_cmd + self.feedforward_voltage(q_ref, qd_ref, qdd_ref, jerk)
            else:
                v_cmd = v_cmd + np.array([self.feedforward_voltage(*r) for r in zip(
                    q_ref, qd_ref, qdd_ref, jerk, strict=True)])
        v = np.minimum(np.maximum(v_cmd, -self.vmax), self.vmax)
        emf = self.kb * (qd @ self.gam.T)
        with np.errstate(invalid="ignore"):
            hi = self.R * self.imax + emf + self._lim_gain * (self.imax - i)
            lo = -self.R * self.imax + emf - self._lim_gain * (self.imax + i)
        v = np.minimum(np.maximum(np.minimum(np.maximum(v, lo), hi), -self.vmax),
                       self.vmax)
        return v, v_cmd, e

    def rhs(self, t, x):
        """dx/dt: Pinocchio's M and h, the rest in one numba call (`rpf.sim._jit`)."""
        if self._jit is None:
            return self.rhs_numpy(t, x)
        rhs, mode, given, ffv, consts = self._jit
        n = self.n
        q, qd = x[:n], x[n:2 * n]
        # Pinocchio >= 3 fills both triangles of the CRBA mass matrix.
        M = pin.crba(self.model, self.data, q)
        h = pin.nonLinearEffects(self.model, self.data, q, qd)
        if given:  # this feed-forward needs Pinocchio as well
            ref = self.traj.evaluate(t)
            ffv = self.feedforward_voltage(*ref, self.traj.jerk(t))
        return rhs(t, x, M, h, ffv, mode, *consts)

    def rhs_numpy(self, t, x):
        """`rhs` in numpy (the reference of the compiled kernel)."""
        n = self.n
        q, qd, i, y = x[:n], x[n:2 * n], x[2 * n:3 * n], x[4 * n:5 * n]
        ref = self.traj.evaluate(t)
        v, v_cmd, e = self.voltage(t, x, ref)
        qd_ref = ref[1]
        w = self.gam @ qd
        # Pinocchio >= 3 fills both triangles of the CRBA mass matrix.
        M = pin.crba(self.model, self.data, q) + self.A_hat
        h = pin.nonLinearEffects(self.model, self.data, q, qd)
        tau = self.gam.T @ (self.kt * i) - self.B_hat @ qd - h
        qdd = np.linalg.solve(M, tau)
        di = (v - self.R * i - self.kb * w) / self.L
        dz = e + self.sgn * (v - v_cmd) / self._kp_safe  # back-calculation anti-windup
        dy = self.pf * (qd_ref - qd - y)  # derivative filter (zero for PI loops)
        p_in = v @ i
        p_cu = self.R @ (i * i)
        p_fr = w @ (self.Bm * w)
        p_mis = ((self.kb - self.kt) * i) @ w
        return np.concatenate([qd, qdd, di, dz, dy, [p_in, p_cu, p_fr, p_mis]])

    def initial_state(self, t0):
        """Initial state at rest on the reference.

        At rest on the reference, current holding gravity, integrators loaded.
        """
        q0, _, _ = self.traj.evaluate(t0)
        g = pin.computeGeneralizedGravity(self.model, self.data, q0)
        i0 = self.gam_inv_t @ g / self.kt
        v_ff = self.feedforward_voltage(q0, np.zeros(self.n), np.zeros(self.n))
        with np.errstate(divide="ignore", invalid="ignore"):
            z0 = np.where(self.ki > 0, self.sgn * (self.R * i0 - v_ff) / self.ki, 0.0)
        return np.concatenate([q0, np.zeros(self.n), i0, z0, np.zeros(self.n),
                               np.zeros(4)])

    def stored_energy(self, q, qd, i):
        """Kinetic (links + rotors), potential and magnetic energy [J]."""
        M = pin.crba(self.model, self.data, q) + self.A_hat
        pe = pin.computePotentialEnergy(self.model, self.data, q)
        return 0.5 * qd @ M @ qd, float(pe), 0.5 * self.L @ (i * i)

    def stored_energies(self, q, qd, i) -> np.ndarray:
        """`stored_energy` of N samples (rows of q, qd, i), shape (N, 3) [J].

        Pinocchio is called once per sample for the mass matrix and the potential
        energy; the quadratic forms are one vectorised step.
        """
        model, data = self.model, self.data
        N = q.shape[0]
        M = np.empty((N, self.n, self.n))
        out = np.empty((N, 3))
        for k in range(N):
            M[k] = pin.crba(model, data, q[k])
            out[k, 1] = pin.computePotentialEnergy(model, data, q[k])
        M += self.A_hat
        out[:, 0] = 0.5 * np.einsum("ni,nij,nj->n", qd, M, qd)
        out[:, 2] = 0.5 * (i * i) @ self.L
        return out


def simulate(robot: Robot, *, controller: str = "designed", designs=None,
             trajectory: Trajectory | None = None, duration: float | None = None,
             feedforward: str = "none", method: str = "auto", rtol: float = 1e-6,
             atol: float = 1e-8, v_max: float | None = None, current_limit: bool = True,
             dt_out: float = DT_OUT_S, use_ik: bool = True,
             progress=None) -> SimResult:
    """Simulate the arm under six voltage loops.

    Simulate the arm following a trajectory under six PI or PID voltage loops.

    Parameters
    ----------
    robot : Robot
        A 6-joint arm with inertials and motors (``puma560``, ``puma560_thesis``).
    controller : {"designed", "thesis", "pid"}
        `design_pi`, `thesis_pi` or `design_pid` loops, built at the largest link
        inertia on the path (ignored when ``designs`` is given).
    trajectory : Trajectory, optional
        Default: `spline_trajectory` through Table 6.2, rebuilt from its poses by
        the IK (`path_from_poses`), 10 s.
    duration : float, optional
        Simulated time [s]; default the trajectory's duration.
    feedforward : {"none", "gravity", "computed_torque", "motor", "motor+gravity"}
        Voltage feed-forward added to the loop output: the gravity current of the
        reference; the full inverse dynamics (Pinocchio ``rnea``, rotor inertia,
        friction and back-EMF) of the reference; or ``"motor"``, the inverse of
        each joint's own linear motor model (back-EMF, ``R/K_t (J w' + B w)`` and
        ``L/K_t (J w'' + B w')`` with the design's reflected link inertia, no robot
        model), optionally plus the gravity term.
    method : str
        ``solve_ivp`` method; LSODA, Radau or BDF (the armature L/R is stiff).
        ``"auto"`` (default) is LSODA for PI loops and Radau when a loop has a
        derivative term: with the PID's filter pole LSODA's stiffness switching
        is erratic (22k right-hand sides for the 10 s path against 4.3k).
    dt_out : float
        Output sample period [s], > 0; at most `MAX_OUTPUT_SAMPLES` samples.
    progress : callable, optional
        Called as ``progress(t, t_end)`` [s] with the simulated time each time the
        integrator evaluates the dynamics (``rpf simulate`` draws a bar with it).

    Notes
    -----
    States: q, qd (joint), i (armature), integral of the error, the filtered
    velocity error of the derivative term (constant for PI loops), and the energies
    (input V i, copper R i^2, friction B w^2, EMF mismatch (K_b - K_t) i w).
    Dynamics: ``(M(q) + Gamma^T J_m Gamma) qdd + h(q, qd) + Gamma^T B_m Gamma qd =
    Gamma^T K_t i`` and ``L di/dt = V - R i - K_b Gamma qd`` (Eqs. 157, 158, 179).
    Voltage law ``sign(G) (kp e + ki z + kd y) + V_ff`` with ``y' = p_f (qd_ref -
    qd - y)``: the derivative acts on the velocity error with the planned reference
    velocity (a reference step, which has none, reaches the loop only through kp
    and ki, as `design_pid` assumes). Saturated at +-V_max, then a limiter keeps
    |i| <= I_max.
    """
    check_robot(robot)
    if feedforward not in FEEDFORWARDS:
        raise ValueError(f"feedforward must be one of {FEEDFORWARDS}, "
                         f"got {feedforward!r}")
    if robot.motors is None or robot.inertials is None:
        raise ValueError(f"{robot.name}: simulation needs motors and inertials")
    if method not in METHODS:
        raise ValueError(f"method must be one of {METHODS}, got {method!r}")
    if duration is not None:  # before the path and the loops are built
        check_output_times(duration, dt_out)
    source = "custom"
    if trajectory is None:
        pts = path_from_poses(robot, use_ik=use_ik)
        trajectory, source = spline_trajectory(pts.q), pts.source
    if not isinstance(trajectory, Trajectory):
        raise TypeError(f"trajectory must be an rpf.sim.Trajectory (spline_trajectory),"
                        f" got {type(trajectory).__name__}")
    if trajectory.n != robot.n:
        raise ValueError(f"trajectory has {trajectory.n} joints, robot {robot.n}")
    t_end = trajectory.duration if duration is None else duration
    t_end, dt_out = check_output_times(t_end, dt_out)
    for value, name in ((rtol, "rtol"), (atol, "atol")):
        if not (np.isfinite(value) and value > 0):
            raise ValueError(f"{name} must be a finite number > 0, got {value!r}")
    if designs is None:
        designs = controllers_for(robot, controller, trajectory.points, v_max)
        name = controller
    else:
        designs, name = tuple(designs), "custom"
        if len(designs) != robot.n or not all(isinstance(d, PIDesign)
                                              for d in designs):
            raise TypeError(f"designs must be {robot.n} PIDesign objects (one per "
                            f"joint), got {[type(d).__name__ for d in designs]}")
    if method == "auto":
        method = "Radau" if any(d.kd > 0 for d in designs) else "LSODA"
    plant = _Plant(robot, designs, trajectory, feedforward, v_max, current_limit)
    t_out = np.arange(0.0, t_end + 0.5 * dt_out, dt_out)
    fun = plant.rhs
    if progress is not None:
        t_stop = float(t_out[-1])

        def fun(t, x):
            progress(t, t_stop)
            return plant.rhs(t, x)

    t0 = time.perf_counter()
    sol = solve_ivp(fun, (0.0, t_out[-1]), plant.initial_state(0.0),
                    method=method, t_eval=t_out, rtol=rtol, atol=atol)
    wall = time.perf_counter() - t0
    if not sol.success:
        raise RuntimeError(f"simulation failed at t = {sol.t[-1]:.4g} s: {sol.message}")
    return _result(plant, sol, designs, name, feedforward, method, wall, source)


def check_output_times(duration, dt_out) -> tuple[float, float]:
    """``(duration, dt_out)`` [s] as floats, checked before anything is allocated.

    Both must be finite numbers > 0 with ``duration > dt_out``, and the output
    ``duration / dt_out + 1`` samples at most `MAX_OUTPUT_SAMPLES`; the message
    says how large the request would be.
    """
    for value, name in ((duration, "duration"), (dt_out, "dt_out")):
        if isinstance(value, bool) or not isinstance(value, int | float | np.number):
            raise TypeError(f"{name} must be a number [s], got {value!r}")
        if not (np.isfinite(value) and value > 0):
            raise ValueError(f"{name} must be a finite number > 0 [s], got {value!r}")
    t_end, dt = float(duration), float(dt_out)
    if not t_end > dt:
        raise ValueError(f"duration must exceed dt_out = {dt} s, got {t_end} s")
    samples = t_end / dt + 1.0
    if samples > MAX_OUTPUT_SAMPLES:
        gb = samples * BYTES_PER_SAMPLE / 1e9
        raise ValueError(
            f"duration {t_end:g} s at dt_out {dt:g} s gives {samples:.4g} output "
            f"samples (about {gb:.3g} GB), more than MAX_OUTPUT_SAMPLES = "
            f"{MAX_OUTPUT_SAMPLES}; use a larger dt_out or a shorter duration"
        )
    return t_end, dt


def _result(plant, sol, designs, name, feedforward, method, wall, source) -> SimResult:
    n, X = plant.n, sol.y.T
    q, qd, i = X[:, :n], X[:, n:2 * n], X[:, 2 * n:3 * n]
    v, v_cmd, _ = plant.voltage(sol.t, X)
    stored = plant.stored_energies(q, qd, i)
    q_ref = plant.traj.evaluate(sol.t)[0]
    sat = np.abs(v_cmd) > plant.vmax
    clipped = np.clip(v_cmd, -plant.vmax, plant.vmax)
    limited = ~np.isclose(v, clipped, rtol=0.0, atol=1e-9)
    k = 5 * n  # energies follow q, qd, i, z, y
    energy = {"input": X[:, k], "copper": X[:, k + 1],
              "friction": X[:, k + 2], "emf_mismatch": X[:, k + 3],
              "kinetic": stored[:, 0], "potential": stored[:, 1],
              "magnetic": stored[:, 2],
              "work": np.zeros(len(sol.t))}  # no external load: no work done outside
    return SimResult(sol.t, q, qd, q_ref, v, i, plant.kt * i, sat, limited, energy,
                     tuple(designs), name, feedforward, method, int(sol.nfev), wall,
                     source, plant.vmax)
