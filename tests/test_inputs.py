"""Bad input to the library raises a clear error, never NaN or a silent wrong answer.

Regressions of issue 10 classes 6 and 8 (gh10): NaN/inf, complex values, wrong
shapes and empty batches in kinematics, dynamics, motors, control and simulation.
"""

from __future__ import annotations

import numpy as np
import pytest

import rpf


@pytest.fixture(scope="module")
def puma():
    return rpf.load_robot("puma560")


def test_fk_complex_q_rejected_gh10(puma):
    with pytest.raises(TypeError, match="q must be real"):
        puma.fk(np.array([0, 0, 0, 0, 0, 1j]))
    with pytest.raises(TypeError, match="q must be real"):
        puma.fk([0, 0, 0, 0, 0, 0.5 + 0j])
    with pytest.raises(TypeError, match="Q must be real"):
        rpf.kinematics.fk_batch(puma, np.zeros((2, 6)) + 1j)


def test_ik_and_jacobian_complex_input_rejected_gh10(puma):
    import warnings

    from rpf.jacobian import jacobian

    T = puma.fk(np.zeros(6))
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no ComplexWarning on the way
        with pytest.raises(TypeError, match="T must be real"):
            rpf.ik.solve(puma, T + 0j)
        with pytest.raises(TypeError, match="q_seed must be real"):
            rpf.ik.solve(puma, T, q_seed=np.zeros(6) + 0j)
        with pytest.raises(TypeError, match="q must be real"):
            jacobian(puma, np.zeros(6) + 1j)
        np.testing.assert_allclose(jacobian(puma, [0, 0, 0, 0, 0, 0]),
                                   jacobian(puma, np.zeros(6)), atol=0)


# --- class 6: NaN out of dynamics, shapes, empty batches --------------------------

pytest.importorskip("pinocchio")
from rpf import dynamics as D  # noqa: E402

N = 6
ZERO = np.zeros(N)


def _with(value, k=2):
    x = np.zeros(N)
    x[k] = value
    return x


CALLS: dict = {
    "inverse_dynamics": (D.inverse_dynamics, ("q", "qd", "qdd")),
    "mass_matrix": (D.mass_matrix, ("q",)),
    "gravity_torque": (D.gravity_torque, ("q",)),
    "bias_torque": (D.bias_torque, ("q", "qd")),
    "coriolis_torque": (D.coriolis_torque, ("q", "qd")),
    "coriolis_matrix": (D.coriolis_matrix, ("q", "qd")),
    "forward_dynamics": (D.forward_dynamics, ("q", "qd", "tau")),
    "separate": (D.separate, ("q",)),
    "motor_voltage": (D.motor_voltage, ("q", "qd", "qdd")),
    "motor_inverse_dynamics": (D.motor_inverse_dynamics, ("q", "qd", "qdd")),
    "voltage_forward_dynamics": (D.voltage_forward_dynamics, ("q", "qd", "voltage")),
    "electromechanical_derivatives": (D.electromechanical_derivatives,
                                      ("q", "qd", "current", "voltage")),
    "motor_from_joint": (D.motor_from_joint, ("q",)),
    "joint_from_motor": (D.joint_from_motor, ("theta_m",)),
}
"""Every public dynamics function taking joint data: (function, argument names)."""


@pytest.mark.parametrize("fn_name", CALLS)
@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_dynamics_nonfinite_input_names_argument_gh10(puma, fn_name, bad):
    fn, names = CALLS[fn_name]
    for k, name in enumerate(names):
        args = [ZERO] * len(names)
        args[k] = _with(bad)
        with pytest.raises(ValueError, match=rf"^{name} contains NaN or inf"):
            fn(puma, *args)


@pytest.mark.parametrize("fn_name", CALLS)
def test_dynamics_wrong_shape_names_argument_and_shape_gh10(puma, fn_name):
    fn, names = CALLS[fn_name]
    for k, name in enumerate(names):
        for shape in [(5,), (2, 5), (2, 3, 6), ()]:
            args = [ZERO] * len(names)
            args[k] = np.zeros(shape)
            with pytest.raises(
                ValueError, match=rf"^{name} must have shape \(6,\) or \(N, 6\)"
            ):
                fn(puma, *args)


@pytest.mark.parametrize("fn_name", CALLS)
def test_dynamics_complex_input_rejected_gh10(puma, fn_name):
    fn, names = CALLS[fn_name]
    args = [ZERO + 0j] + [ZERO] * (len(names) - 1)
    with pytest.raises(TypeError, match=f"^{names[0]} must be real"):
        fn(puma, *args)


@pytest.mark.parametrize("fn_name", CALLS)
def test_dynamics_empty_batch_gives_empty_result_gh10(puma, fn_name, rng):
    fn, names = CALLS[fn_name]
    empty = fn(puma, *[np.zeros((0, N))] * len(names))
    batch = [rng.uniform(-1, 1, (3, N)) for _ in names]
    full = fn(puma, *batch)
    outs = (empty, full) if isinstance(full, tuple) else ((empty,), (full,))
    for e, f in zip(*outs, strict=True):
        assert e.shape == (0, *f.shape[1:])
        assert e.dtype == np.float64


@pytest.mark.parametrize("fn_name", CALLS)
def test_dynamics_batch_equals_rows_gh10(puma, fn_name, rng):
    fn, names = CALLS[fn_name]
    batch = [rng.uniform(-1, 1, (3, N)) for _ in names]
    full = fn(puma, *batch)
    for i in range(3):
        row = fn(puma, *[b[i] for b in batch])
        pairs = zip(full, row, strict=True) if isinstance(row, tuple) else [
            (full, row)]
        for f, r in pairs:
            np.testing.assert_allclose(f[i], r, rtol=1e-13, atol=1e-12)


def test_dynamics_batch_lengths_differ_gh10(puma):
    with pytest.raises(ValueError, match="batch lengths differ: q has 3, qd has 4"):
        D.inverse_dynamics(puma, np.zeros((3, N)), np.zeros((4, N)), ZERO)
    with pytest.raises(ValueError, match="batch lengths differ"):
        D.forward_dynamics(puma, ZERO, np.zeros((2, N)), np.zeros((3, N)),
                           damping=True)


def test_dynamics_non_numeric_input_gh10(puma):
    with pytest.raises(TypeError, match="q must be a numeric array"):
        D.mass_matrix(puma, ["a"] * N)


def test_motor_voltage_jerk_needs_one_state_gh10(puma):
    with pytest.raises(ValueError, match="with qddd"):
        D.motor_voltage(puma, np.zeros((2, N)), ZERO, ZERO, qddd=ZERO)
    with pytest.raises(ValueError, match="qddd contains NaN"):
        D.motor_voltage(puma, ZERO, ZERO, ZERO, qddd=_with(np.nan))


def test_torque_from_separation_checks_shapes_gh10(puma):
    A, B, C, G = D.separate(puma, ZERO)
    with pytest.raises(ValueError, match="B must have shape"):
        D.torque_from_separation(A, B[:, :3], C, G, ZERO, ZERO)
    with pytest.raises(ValueError, match="qdd contains NaN"):
        D.torque_from_separation(A, B, C, G, ZERO, _with(np.nan))


# --- class 8: silently accepted values (motors, control, simulation) --------------


def test_dcmotor_from_robot_rejects_non_integer_joint_gh10(puma):
    from rpf.motor import DCMotor

    for bad in (1.7, 2.0, True, "2", None):
        with pytest.raises(TypeError, match="joint index must be an integer"):
            DCMotor.from_robot(puma, bad)
    with pytest.raises(ValueError, match="joint index must be in 0..5"):
        DCMotor.from_robot(puma, 6)
    assert DCMotor.from_robot(puma, np.int64(2)).name.endswith("motor 3")


def test_steady_state_point_count_bounded_gh10():
    from rpf.motor import MAX_STEADY_STATE_POINTS, steady_state, thesis_motors

    m = thesis_motors()[0]
    with pytest.raises(ValueError, match="n_points must be an integer"):
        steady_state(m, n_points=2.5)
    with pytest.raises(ValueError, match="MAX_STEADY_STATE_POINTS"):
        steady_state(m, n_points=MAX_STEADY_STATE_POINTS + 1)


@pytest.mark.parametrize("step", [0.0, -1e-3, np.nan, np.inf])
def test_design_pi_rejects_bad_step_gh10(step):
    from rpf.control import design_pi, design_pid, evaluate_pi
    from rpf.motor import thesis_motors

    m = thesis_motors()[0]
    with pytest.raises(ValueError,
                       match=r"step_rad must be a finite number > 0 \[rad\]"):
        design_pi(m, 1.0, step_rad=step)
    with pytest.raises(ValueError, match="step_rad"):
        design_pid(m, 1.0, step_rad=step)
    with pytest.raises(ValueError, match="step_rad"):
        evaluate_pi(m, 1.0, 0.1, step_rad=step)


def test_design_pi_rejects_bad_specs_gh10():
    from rpf.control import design_pi, design_pid, thesis_pi
    from rpf.motor import thesis_motors

    m = thesis_motors()[0]
    with pytest.raises(ValueError, match="ratio"):
        design_pi(m, 1.0, ratio=np.nan)
    with pytest.raises(ValueError, match="v_max"):
        design_pi(m, 1.0, v_max=0.0)
    with pytest.raises(ValueError, match="v_max"):
        thesis_pi(m, v_max=-40.0)
    with pytest.raises(ValueError, match="i_max"):
        design_pid(m, 1.0, i_max=np.nan)
    with pytest.raises(ValueError, match="overshoot_pct"):
        design_pi(m, 1.0, overshoot_pct=-1.0)
    with pytest.raises(ValueError, match="gain_margin_db"):
        design_pi(m, 1.0, gain_margin_db=np.nan)
    with pytest.raises(ValueError, match="load inertia"):
        design_pi(m, np.nan)
    with pytest.raises(ValueError, match="max_crossover"):
        design_pi(m, 1.0, max_crossover=0.0)


@pytest.fixture(scope="module")
def sim_robot():
    return rpf.load_robot("puma560_thesis")


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"dt_out": 0.0}, r"dt_out must be a finite number > 0 \[s\], got 0.0"),
        ({"dt_out": -1e-3}, "dt_out must be a finite number > 0"),
        ({"dt_out": np.nan}, "dt_out must be a finite number > 0"),
        ({"duration": np.inf}, "duration must be a finite number > 0"),
        ({"duration": -1.0}, "duration must be a finite number > 0"),
        ({"duration": 1e7}, r"1e\+10 output samples \(about 8e\+03 GB\), more than "
                            "MAX_OUTPUT_SAMPLES"),
        ({"duration": 1.0, "dt_out": 1e-9}, "MAX_OUTPUT_SAMPLES"),
        ({"duration": 1e-3, "dt_out": 1e-2}, "duration must exceed dt_out"),
        ({"duration": "5"}, "duration must be a number"),
        ({"method": "Euler"}, "method must be one of"),
        ({"duration": 0.1, "rtol": 0.0}, "rtol must be a finite number > 0"),
    ],
)
def test_simulate_rejects_bad_times_before_allocating_gh10(sim_robot, kwargs, match):
    from rpf.sim import simulate

    with pytest.raises((ValueError, TypeError), match=match):
        simulate(sim_robot, **kwargs)


def test_simulate_progress_reports_simulated_time(sim_robot):
    from rpf.sim import simulate

    seen = []
    res = simulate(sim_robot, duration=0.05, dt_out=1e-2,
                   progress=lambda t, end: seen.append((t, end)))
    assert seen and all(end == pytest.approx(res.t[-1]) for _, end in seen)
    assert max(t for t, _ in seen) == pytest.approx(res.t[-1])


def test_link_inertias_rejects_bad_samples_gh10(sim_robot):
    from rpf.sim import link_inertias

    with pytest.raises(ValueError, match="q_samples contains NaN"):
        link_inertias(sim_robot, _with(np.nan))
    with pytest.raises(ValueError, match="q_samples must have shape"):
        link_inertias(sim_robot, np.zeros((0, 6)))


# --- class 8: workspace and planar-arm sample counts ------------------------------


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"step_deg": 1e-4}, r"step_deg = 0.0001 deg gives .* joint samples \(about "
                             r"[0-9.e+]+ GB of memory\), more than the maximum"),
        ({"delta": 1e-6}, "occupancy grid of .* cells .*MAX_GRID_CELLS"),
        ({"step_deg": 0.0}, r"step_deg must be a finite number > 0 \[deg\]"),
        ({"step_deg": np.nan}, "step_deg must be a finite number > 0"),
        ({"delta": -1.0}, r"delta must be a finite number > 0 \[m\]"),
    ],
)
def test_envelope_sizes_checked_before_allocating_gh10(kwargs, match):
    from rpf import workspace as ws

    with pytest.raises(ValueError, match=match):
        ws.envelope_23(rpf.load_robot("abb_irb1400"), **kwargs)


def test_envelope_step_type_checked_gh10():
    from rpf import workspace as ws

    with pytest.raises(TypeError, match="step_deg must be a number"):
        ws.envelope_23(rpf.load_robot("abb_irb1400"), step_deg="0.5")


def test_validate_and_revolve_sizes_checked_gh10():
    from rpf import workspace as ws

    robot = rpf.load_robot("abb_irb1400")
    env = ws.envelope_23(robot, step_deg=5.0, delta=0.05)
    with pytest.raises(ValueError, match="step_fine_deg = 0.001 deg .*MAX_JOINT"):
        ws.validate_envelope(env, 1e-3)
    with pytest.raises(ValueError, match="MAX_THETA_STEPS"):
        ws.envelope_123(robot, env, theta_step_deg=1e-4)


@pytest.mark.parametrize("bad", [1e9, 2.5, 1, True, np.nan])
def test_planar_trajectory_sample_count_checked_gh10(bad):
    from rpf.redundant.trajectory import case1

    with pytest.raises(ValueError, match="n_samples must be an integer in 2.."):
        case1(bad)


def test_planar_ik_absurd_target_is_out_of_reach_gh10():
    import warnings

    from rpf.redundant import paper_design, solve_position

    robot = paper_design("proposed").robot()
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no overflow warning, no solver error
        for target in ([1e305, 0, 0], [0, 0, 1e200], [1e3, 1e3, 1e3]):
            assert not solve_position(robot, target).reachable


def test_paths_reject_infinite_times_and_huge_sample_counts_gh10():
    from rpf.dynamics.trajectory import MAX_PATH_SAMPLES, spline_path
    from rpf.sim import spline_trajectory

    pts = np.zeros((3, N))
    with pytest.raises(ValueError, match="segment_time must be a finite number"):
        spline_path(pts, np.inf)
    with pytest.raises(ValueError, match="MAX_PATH_SAMPLES"):
        spline_path(pts, 1.0, MAX_PATH_SAMPLES)
    with pytest.raises(ValueError, match="samples_per_segment must be an integer"):
        spline_path(pts, 1.0, 2.5)
    with pytest.raises(ValueError, match="segment_time must be a finite number"):
        spline_trajectory(pts, segment_time=np.inf)
    with pytest.raises(ValueError, match="points contains NaN"):
        spline_trajectory(np.full((3, N), np.nan))


def test_wrong_object_types_are_type_errors_gh10():
    """A robot name or a wrong object gives TypeError, not an AttributeError."""
    from rpf import control, motor, sim
    from rpf import workspace as ws
    from rpf.redundant import solve_position

    for call in (lambda: control.design_pi("m", 1.0),
                 lambda: control.thesis_pi(None),
                 lambda: control.design_pid(3, 1.0),
                 lambda: control.root_loci("m", zero=1.0),
                 lambda: motor.steady_state("m")):
        with pytest.raises(TypeError, match="motor must be an rpf.motor.DCMotor"):
            call()
    for call in (lambda: motor.motors_of("puma560"),
                 lambda: sim.simulate("puma560"),
                 lambda: ws.envelope_23("puma560"),
                 lambda: ws.envelope_123("puma560"),
                 lambda: solve_position("puma560", [0, 0, 0])):
        with pytest.raises(TypeError, match="robot must be an rpf.Robot"):
            call()


def test_simulate_rejects_wrong_designs_and_trajectory_gh10(sim_robot):
    from rpf.sim import simulate

    with pytest.raises(TypeError, match="designs must be 6 PIDesign objects"):
        simulate(sim_robot, designs=[1, 2, 3], duration=0.1)
    with pytest.raises(TypeError, match="trajectory must be an rpf.sim.Trajectory"):
        simulate(sim_robot, trajectory=np.zeros((3, 6)), duration=0.1)
