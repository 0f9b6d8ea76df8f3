"""Tests of rpf.sim: Table 6.2 path, trajectories, closed-loop PUMA 560 runs."""

from __future__ import annotations

import dataclasses

import control as ct
import numpy as np
import pinocchio as pin
import pytest

import rpf
from rpf.control import joint_plant
from rpf.model import build_model
from rpf.motor import motors_of
from rpf.sim import (
    TABLE_6_2_DEG,
    controllers_for,
    path_from_poses,
    simulate,
    spline_trajectory,
    table_6_2,
)

SIM_S = 2.0  # simulated seconds of the default-run tests (about 0.3 s wall each)
ATOL_POSE_M = 1e-9
ATOL_IK_RAD = 1e-9
# Energy balance: LSODA with rtol 1e-6 keeps the left-over below 1e-5 of the input.
ENERGY_RTOL = 1e-5
# Tracking tolerance: the per-joint linear loop (design_pi plant, S = 1 / (1 + C P))
# driven by the same reference predicts each joint's RMS error; the full arm may
# exceed it by 10 % plus 0.01 deg for the joint coupling and gravity the per-joint
# design neglects.
RMS_REL_MARGIN = 1.10
RMS_ABS_MARGIN_RAD = np.deg2rad(0.01)
RMS_ABS_MAX_RAD = np.deg2rad(2.0)  # and never 2 deg RMS (joint 5 to HOME: 1.7 deg)
# design_pid: the same linear prediction (S = 1 / (1 + C P), the derivative acting on
# the velocity error) gives at most 0.14 deg RMS on the full path (puma560 joint 3),
# hence the cap of 0.2 deg.
RMS_ABS_MAX_PID_RAD = np.deg2rad(0.2)
# Stated improvements (2 s runs, moving joints 1, 2, 3, 5, 6; measured ratios in
# brackets): design_pid over design_pi at least 2x (2.2x on the puma560 joints 2-3,
# whose light links already give design_pi 22-30 rad/s and whose PID is current
# limited; 5-200x elsewhere); the per-joint motor
# feed-forward at least 10x for both loops (14-1700x); adding gravity to it lowers
# the gravity-loaded joints 2-3 further.
MOVING = [0, 1, 2, 4, 5]
PID_GAIN_MIN = 2.0
MOTOR_FF_GAIN_MIN = 10.0
MOTOR_FF_GAIN_MIN_FULL = 8.0  # full 10 s path with design_pid (measured 10.8-170x)
ROBOTS = ("puma560_thesis", "puma560")


def _energy_scale(res) -> float:
    # Sum of the magnitudes of the balance terms (the input may be negative when the
    # arm gives back potential energy).
    return float(sum(abs(v[-1] - v[0]) for v in res.energy.values()))


@pytest.fixture(scope="module")
def runs():
    """One short designed-controller run per PUMA model (shared by the tests)."""
    return {name: simulate(rpf.load_robot(name), duration=SIM_S) for name in ROBOTS}


@pytest.fixture(scope="module")
def pid_runs():
    """One short design_pid run per PUMA model (shared by the tests)."""
    return {
        name: simulate(rpf.load_robot(name), controller="pid", duration=SIM_S)
        for name in ROBOTS
    }


def test_table_6_2_theta6_typos_corrected():
    printed = table_6_2(correct_theta6=False)
    np.testing.assert_allclose(np.rad2deg(printed), TABLE_6_2_DEG)
    fixed = table_6_2()
    np.testing.assert_allclose(fixed[:, 5], fixed[:, 0])
    changed = np.flatnonzero(~np.isclose(fixed[:, 5], printed[:, 5]))
    assert changed.tolist() == [2, 3, 6]  # points 3, 4 and 7


def test_path_from_poses_ik_reproduces_joints():
    robot = rpf.load_robot("puma560_thesis")
    pts = path_from_poses(robot)
    assert pts.source == "ik" and pts.q.shape == (10, 6)  # points 1..9, HOME
    np.testing.assert_allclose(pts.q[:9], table_6_2(), atol=ATOL_IK_RAD)
    np.testing.assert_allclose(pts.q[9], robot.q_home, atol=ATOL_IK_RAD)
    np.testing.assert_allclose(robot.fk(pts.q), pts.poses, atol=ATOL_POSE_M)
    assert path_from_poses(robot, use_ik=False).source == "joints"
    with pytest.raises(ValueError, match="shape"):
        path_from_poses(robot, np.zeros((3, 5)))


def test_spline_trajectory_through_points_c2():
    pts = table_6_2()
    traj = spline_trajectory(pts, segment_time=0.8, hold_start=0.2, hold_end=0.5)
    np.testing.assert_allclose(traj.duration, 0.2 + 8 * 0.8 + 0.5)
    q, qd, qdd = traj.evaluate(traj.times)
    np.testing.assert_allclose(q, pts, atol=1e-12)
    np.testing.assert_allclose(qd[[0, -1]], 0.0, atol=1e-12)  # clamped ends
    # Rest outside the knots.
    q0, qd0, qdd0 = traj.evaluate(np.array([0.0, traj.duration]))
    np.testing.assert_allclose(q0, pts[[0, -1]], atol=1e-12)
    assert not qd0.any() and not qdd0.any()
    # Derivatives agree with central differences; qdd continuous at interior knots.
    t = np.linspace(0.3, 6.5, 50)
    h = 1e-6
    np.testing.assert_allclose(qd, qd, atol=0)
    fd = (traj.evaluate(t + h)[0] - traj.evaluate(t - h)[0]) / (2 * h)
    np.testing.assert_allclose(traj.evaluate(t)[1], fd, atol=1e-6)
    knots = traj.times[1:-1]
    left, right = traj.evaluate(knots - 1e-9)[2], traj.evaluate(knots + 1e-9)[2]
    np.testing.assert_allclose(left, right, atol=1e-6)
    with pytest.raises(ValueError, match="segment_time"):
        spline_trajectory(pts, segment_time=0.0)


def test_trajectory_scalar_fast_path_equals_batch():
    traj = spline_trajectory(table_6_2(), segment_time=0.8, hold_start=0.2)
    t = np.concatenate([traj.times, [0.0, 0.1, traj.duration, 20.0],
                        np.linspace(0.0, traj.duration + 1.0, 97)])
    batch, jerk = traj.evaluate(t), traj.jerk(t)
    for k, tk in enumerate(t):
        for one, many in zip(traj.evaluate(tk), batch, strict=True):
            np.testing.assert_allclose(one, many[k], rtol=0, atol=1e-13)
        np.testing.assert_allclose(traj.jerk(tk), jerk[k], rtol=0, atol=1e-12)


def test_pinocchio_crba_symmetric_and_potential_energy_gradient(rng):
    # The simulation relies on both triangles of crba and on dPE/dq = g(q).
    model, data = build_model(rpf.load_robot("puma560_thesis"))
    q = rng.uniform(-1, 1, 6)
    M = pin.crba(model, data, q)
    np.testing.assert_allclose(M, M.T, atol=1e-14)
    g = pin.computeGeneralizedGravity(model, data, q).copy()
    h = 1e-6
    grad = [
        (
            pin.computePotentialEnergy(model, data, q + h * e)
            - pin.computePotentialEnergy(model, data, q - h * e)
        )
        / (2 * h)
        for e in np.eye(6)
    ]
    np.testing.assert_allclose(grad, g, atol=1e-6)


@pytest.mark.parametrize("name", ROBOTS)
def test_simulate_designed_no_saturation_and_energy_balance(runs, name):
    res = runs[name]
    assert res.controller == "designed" and res.path_source == "ik"
    assert res.method == "LSODA"  # method="auto" for PI loops
    assert res.q.shape == res.voltage.shape == (res.t.size, 6)
    np.testing.assert_allclose(res.t[-1], SIM_S)
    assert np.all(res.peak_voltage <= 40.0)
    assert not res.saturated.any() and not res.current_limited.any()
    assert np.all(res.saturation_time == 0.0)
    e = res.energy
    for key in ("input", "copper", "friction"):
        assert np.all(np.diff(e[key]) >= -1e-9) or key == "input"
    assert abs(res.energy_residual) <= ENERGY_RTOL * _energy_scale(res)
    np.testing.assert_allclose(
        res.motor_torque,
        res.current
        * np.array([m.torque_constant for m in motors_of(rpf.load_robot(name))]),
    )


def _assert_rms_matches_linear_design(res, robot, rms_max=RMS_ABS_MAX_RAD):
    for j, (m, d) in enumerate(zip(motors_of(robot), res.designs, strict=True)):
        loop = d.controller() * joint_plant(m, d.load_inertia)
        sens = ct.feedback(ct.tf(1, 1), loop)
        ref = res.q_ref[:, j] - res.q_ref[0, j]
        pred = np.sqrt(np.mean(ct.forced_response(sens, res.t, ref).outputs ** 2))
        assert res.rms_error[j] <= RMS_REL_MARGIN * pred + RMS_ABS_MARGIN_RAD
    assert np.all(res.rms_error < rms_max)
    assert np.all(res.peak_error >= res.rms_error)


@pytest.mark.parametrize("name", ROBOTS)
def test_simulate_designed_rms_error_matches_linear_design(runs, name):
    _assert_rms_matches_linear_design(runs[name], rpf.load_robot(name))


def test_simulate_computed_torque_improves_tracking(runs):
    robot = rpf.load_robot("puma560_thesis")
    ff = simulate(robot, duration=SIM_S, feedforward="computed_torque")
    base = runs["puma560_thesis"]
    assert np.all(ff.rms_error[[0, 1, 2, 4]] < 0.05 * base.rms_error[[0, 1, 2, 4]])
    assert abs(ff.energy_residual) <= 10 * ENERGY_RTOL * _energy_scale(ff)


def _assert_valid_run(res, robot, rtol=ENERGY_RTOL):
    assert np.all(res.peak_voltage <= 40.0)
    assert not res.saturated.any() and not res.current_limited.any()
    imax = np.array([m.max_current for m in motors_of(robot)])
    assert np.all(res.peak_current <= imax)
    assert abs(res.energy_residual) <= rtol * _energy_scale(res)


@pytest.mark.parametrize("name", ROBOTS)
def test_simulate_pid_tracks_no_saturation_energy_balance(runs, pid_runs, name):
    robot = rpf.load_robot(name)
    res = pid_runs[name]
    assert res.controller == "pid" and all(d.kd > 0 for d in res.designs)
    assert res.method == "Radau"  # method="auto" with derivative terms
    _assert_valid_run(res, robot)
    _assert_rms_matches_linear_design(res, robot, RMS_ABS_MAX_PID_RAD)
    base = runs[name].rms_error[MOVING]
    assert np.all(res.rms_error[MOVING] * PID_GAIN_MIN < base)


@pytest.mark.parametrize("controller", ["designed", "pid"])
def test_simulate_motor_feedforward_reduces_error(runs, pid_runs, controller):
    robot = rpf.load_robot("puma560_thesis")
    plain = (runs if controller == "designed" else pid_runs)["puma560_thesis"]
    ff = simulate(robot, controller=controller, feedforward="motor", duration=SIM_S)
    assert ff.feedforward == "motor"
    _assert_valid_run(ff, robot)
    assert np.all(ff.rms_error[MOVING] * MOTOR_FF_GAIN_MIN < plain.rms_error[MOVING])
    both = simulate(
        robot, designs=ff.designs, feedforward="motor+gravity", duration=SIM_S
    )
    _assert_valid_run(both, robot)
    assert np.all(both.rms_error[[1, 2]] < ff.rms_error[[1, 2]])


def test_motor_feedforward_inverts_linear_motor_model():
    # Along the reference the voltage is K_b w + R i + L di/dt of the motor
    # equation with the design's inertia J_m + J_link / G^2 (w = G qd_ref).
    from rpf.sim.closed_loop import _Plant

    robot = rpf.load_robot("puma560")
    traj = spline_trajectory(table_6_2())
    designs = tuple(
        dataclasses.replace(d, load_inertia=0.5 * (j + 1))
        for j, d in enumerate(controllers_for(robot, "designed", traj.points))
    )
    plant = _Plant(robot, designs, traj, "motor", None, True)
    t = np.array([0.7, 3.3, 8.9])
    _, qd, qdd = traj.evaluate(t)
    jerk = traj.jerk(t)
    for j, m in enumerate(motors_of(robot)):
        jt = m.inertia + designs[j].load_inertia / m.gear_ratio**2
        g = m.gear_ratio
        i = (jt * g * qdd[:, j] + m.damping * g * qd[:, j]) / m.torque_constant
        di = (jt * g * jerk[:, j] + m.damping * g * qdd[:, j]) / m.torque_constant
        expect = m.back_emf * g * qd[:, j] + m.resistance * i + m.inductance * di
        got = [plant.feedforward_voltage(*traj.evaluate(tt), traj.jerk(tt))[j]
               for tt in t]
        np.testing.assert_allclose(got, expect, rtol=1e-12)
    # The jerk is the derivative of qdd (central differences inside a segment).
    h = 1e-6
    fd = (traj.evaluate(t + h)[2] - traj.evaluate(t - h)[2]) / (2 * h)
    np.testing.assert_allclose(jerk, fd, atol=1e-5)


def test_simulate_current_limit_holds():
    # A fast pass over the path (0.25 s per segment) with joint 1 limited to 0.3 A.
    robot = rpf.load_robot("puma560_thesis")
    tight = tuple(
        dataclasses.replace(m, max_current=0.3) if j == 0 else m
        for j, m in enumerate(robot.motors)
    )
    fast = spline_trajectory(table_6_2(), segment_time=0.25, hold_start=0.1)
    res = simulate(robot.replace(motors=tight), trajectory=fast, duration=1.2)
    assert res.current_limited[:, 0].any() and not res.current_limited[:, 1:].any()
    assert np.max(np.abs(res.current[:, 0])) <= 0.3 * (1 + 1e-4)
    assert np.all(res.peak_voltage <= 40.0)
    assert res.saturation_time[0] > 0.0
    assert abs(res.energy_residual) <= ENERGY_RTOL * _energy_scale(res)


def test_simulate_bad_options_raise():
    robot = rpf.load_robot("puma560_thesis")
    with pytest.raises(ValueError, match="feedforward"):
        simulate(robot, feedforward="magic")
    with pytest.raises(ValueError, match="controller"):
        simulate(robot, controller="magic")
    with pytest.raises(ValueError, match="duration"):
        simulate(robot, duration=0.0)
    with pytest.raises(ValueError, match="motors"):
        simulate(rpf.load_robot("abb_irb1400"))


@pytest.mark.slow
@pytest.mark.parametrize("name", ROBOTS)
def test_simulate_full_path_pid(name):
    robot = rpf.load_robot(name)
    res = simulate(robot, controller="pid")
    np.testing.assert_allclose(res.t[-1], 10.0)
    _assert_valid_run(res, robot, 10 * ENERGY_RTOL)
    _assert_rms_matches_linear_design(res, robot, RMS_ABS_MAX_PID_RAD)
    ff = simulate(robot, designs=res.designs, feedforward="motor")
    _assert_valid_run(ff, robot, 10 * ENERGY_RTOL)
    assert np.all(
        ff.rms_error[MOVING] * MOTOR_FF_GAIN_MIN_FULL < res.rms_error[MOVING]
    )


@pytest.mark.slow
@pytest.mark.parametrize("method", ["LSODA", "BDF", "Radau"])
def test_simulate_full_path_all_integrators(method):
    robot = rpf.load_robot("puma560")
    res = simulate(robot, method=method)
    np.testing.assert_allclose(res.t[-1], 10.0)
    assert not res.saturated.any()
    assert abs(res.energy_residual) <= 10 * ENERGY_RTOL * _energy_scale(res)
    _assert_rms_matches_linear_design(res, robot)


def test_cli_simulate_prints_metrics(capsys, tmp_path):
    import json

    from rpf.cli import main

    png = tmp_path / "fig646.png"
    argv = ["simulate", "puma560", "--duration-s", "0.5", "--json", "--plot", str(png),
            "-q"]
    assert main(argv) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["controller"] == "designed" and len(data["rms_error_deg"]) == 6
    assert max(data["peak_voltage_v"]) <= 40.0
    assert png.stat().st_size > 0
    assert (
        main(
            [
                "simulate",
                "puma560_thesis",
                "--duration",  # the old spelling, kept as a hidden alias
                "0.3",
                "--controller",
                "thesis",
            ]
        )
        == 0
    )
    assert "RMS err [deg]" in capsys.readouterr().out
    argv = ["simulate", "puma560", "--duration-s", "0.3", "--controller", "pid",
            "--feedforward", "motor", "--json"]
    assert main(argv) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["controller"] == "pid" and data["feedforward"] == "motor"
    from rpf.cli._motors import SIM_CONTROLLERS, SIM_FEEDFORWARDS, SIM_METHODS
    from rpf.sim import CONTROLLERS, FEEDFORWARDS, METHODS

    assert SIM_CONTROLLERS == CONTROLLERS and SIM_FEEDFORWARDS == FEEDFORWARDS
    assert SIM_METHODS == METHODS
    assert max(data["peak_voltage_v"]) <= 40.0


def test_plot_sim_traces_run(runs):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from rpf.plot import motors as pm

    res = runs["puma560"]
    assert len(pm.plot_sim_positions(res)) == 6
    assert len(pm.plot_sim_signals(res)) == 4
    pm.plot_energy(res)
    plt.close("all")


def test_report_section_motors_control_quick(tmp_path):
    import matplotlib

    matplotlib.use("Agg")
    from rpf.report import ReportContext
    from rpf.report.sections import motors_control

    ctx = ReportContext(tmp_path, quick=True)
    sec = motors_control.build(ctx)
    assert sec.title == "Motors and control" and motors_control.ORDER == 50
    assert len(sec.figures) >= 9
    assert all((tmp_path / f).is_file() for f in sec.figures)
    assert "Fig. 6.46" in sec.markdown or "Figure 6.46" in sec.markdown
    assert any("1162" in e.correct for e in sec.errata)
