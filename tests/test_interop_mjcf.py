"""rpf.to_mjcf: loads for every robot, FK of the frame sites, motor dynamics, mimic
constraints, contact exclusions, and the ``rpf mjcf`` command."""

from __future__ import annotations

import dataclasses
import xml.etree.ElementTree as ET

import numpy as np
import pytest

import rpf
from rpf.report.sections import _interop_checks as checks

mujoco = pytest.importorskip("mujoco", reason="MuJoCo is in the interop extra")

NAMES = rpf.list_robots()
MOTOR_DYNAMIC = [n for n in NAMES if rpf.load_robot(n).motors is not None
                 and checks.has_dynamics(rpf.load_robot(n))]
DRIFT_TOL_RAD: float = 1e-6
"""Largest drift between coupled joints in 1 s of free motion (the issue's bound)."""


@pytest.mark.parametrize("name", NAMES)
def test_mjcf_loads_fk_no_contact(name):
    robot = rpf.load_robot(name)
    res = checks.mujoco_mjcf(robot)
    assert res.fk < checks.FK_TOL
    assert res.contacts == 0


def test_motor_robots_with_consistent_inertials():
    assert MOTOR_DYNAMIC == ["puma560_thesis"]


MOTORS = [n for n in NAMES if rpf.load_robot(n).motors is not None]


@pytest.mark.parametrize("name", MOTORS)
def test_mjcf_inverse_equals_motor_inverse_dynamics(name):
    """armature G^2 J_m, damping G^2 B_m: mj_inverse = motor_inverse_dynamics, as
    written for consistent inertials; for the Armstrong PUMA 560 (link 3 breaks the
    triangle inequality, MuJoCo balances it) after exact_inertias puts it back."""
    robot = rpf.load_robot(name)
    consistent = checks.has_dynamics(robot)
    res = checks.mujoco_mjcf(robot, exact=not consistent)
    assert res.mass_matrix < checks.DYN_REL_TOL
    assert res.motor_torque < checks.DYN_REL_TOL
    if not consistent:
        balanced = checks.mujoco_mjcf(robot)
        assert balanced.mass_matrix > 1e-3  # what balancing costs


def test_exact_inertias_only_touches_inconsistent_bodies():
    from rpf.formats.mjcf import exact_inertias

    for name, expected in (("puma560", ["body3"]), ("puma560_thesis", [])):
        robot = rpf.load_robot(name)
        model = mujoco.MjModel.from_xml_string(rpf.to_mjcf(robot))
        assert exact_inertias(model, robot) == expected


@pytest.mark.parametrize("name", ["planar_redundant_conventional",
                                  "planar_redundant_proposed"])
def test_mjcf_rigid_dynamics_without_motors(name):
    res = checks.mujoco_mjcf(rpf.load_robot(name))
    assert res.mass_matrix < checks.DYN_REL_TOL
    assert res.torque < checks.DYN_REL_TOL


def test_mjcf_coupled_wrist_uses_tendons_with_exact_rotor_inertia():
    """A motor coupling Gamma (thesis Eq. 179) becomes fixed tendons whose armature
    gives Gamma^T diag(J_m) Gamma: M and mj_inverse still match rpf."""
    robot = rpf.load_robot("puma560_thesis")
    gear = [m.gear_ratio for m in robot.motors]
    gamma = rpf.dynamics.coupling_from_eq179(gear, g45=0.3, g46=0.2, g56=0.1)
    coupled = dataclasses.replace(robot, motor_coupling=gamma)
    text = rpf.to_mjcf(coupled)
    assert text.count("<fixed ") == 6 and 'tendon="motor5"' in text
    res = checks.mujoco_mjcf(coupled)
    assert res.mass_matrix < checks.DYN_REL_TOL
    assert res.motor_torque < checks.DYN_REL_TOL


def test_mjcf_motor_attributes_puma560():
    robot = rpf.load_robot("puma560")
    root = ET.fromstring(rpf.to_mjcf(robot))
    joints = {j.get("name"): j for j in root.iter("joint") if j.get("type")}
    motors = {m.get("name"): m for m in root.iter("motor")}
    assert len(motors) == robot.n
    for i, m in enumerate(robot.motors):
        j = joints[f"joint{i + 1}"]
        g = m.gear_ratio
        assert float(j.get("armature")) == pytest.approx(g * g * m.inertia, rel=1e-15)
        assert float(j.get("damping")) == pytest.approx(g * g * m.damping, rel=1e-15)
        act = motors[f"motor{i + 1}"]
        assert act.get("joint") == f"joint{i + 1}"
        assert float(act.get("gear")) == g
        lo, hi = map(float, act.get("ctrlrange").split())
        assert hi == pytest.approx(m.torque_constant * m.max_current) and lo == -hi
    # the Armstrong link 3 tensor is inconsistent: MuJoCo must balance it
    assert 'balanceinertia="true"' in rpf.to_mjcf(robot)


def test_mjcf_contact_exclusions_are_adjacent_bodies():
    root = ET.fromstring(rpf.to_mjcf(rpf.load_robot("abb_irb1400")))
    pairs = [(e.get("body1"), e.get("body2")) for e in root.iter("exclude")]
    assert pairs
    for a, b in pairs:
        assert int(b[4:]) > int(a[4:])


def test_mjcf_mimic_drift_below_bound_in_free_motion(rng):
    robot = rpf.load_robot("planar_redundant_proposed")
    model = mujoco.MjModel.from_xml_string(rpf.to_mjcf(robot))
    data = mujoco.MjData(model)
    assert model.neq == robot.n - robot.n_actuated
    assert model.nu == robot.n_actuated
    data.qpos[:] = robot.coupling @ rng.uniform(-1.0, 1.0, robot.n_actuated)
    data.qvel[:] = robot.coupling @ rng.normal(0.0, 2.0, robot.n_actuated)
    drift = 0.0
    while data.time < 1.0:
        mujoco.mj_step(model, data)
        drift = max(drift, float(np.abs(data.qpos[3:] - data.qpos[2]).max()))
    assert np.abs(data.qvel).max() > 0.1  # it did move
    assert drift < DRIFT_TOL_RAD


def test_mjcf_escapes_names():
    robot = dataclasses.replace(rpf.load_robot("abb_irb1400"),
                                name='A & B <"x"> -- y-', source="s -- & <t>-")
    text = rpf.to_mjcf(robot)
    root = ET.fromstring(text)
    assert root.get("model") == 'A & B <"x"> -- y-'
    mujoco.MjModel.from_xml_string(text)


def test_cli_mjcf_writes_file(tmp_path, capsys):
    from rpf.cli import main

    out = tmp_path / "puma.xml"
    assert main(["mjcf", "puma560", "-o", str(out)]) == 0
    model = mujoco.MjModel.from_xml_path(str(out))
    assert model.nu == 6
    assert main(["mjcf", "abb_irb1400"]) == 0
    assert "<mujoco" in capsys.readouterr().out


@pytest.mark.parametrize("name", MOTOR_DYNAMIC)
def test_mjcf_forward_dynamics_matches_rpf_with_armature_and_damping(name, rng):
    """A MuJoCo simulation of the MJCF steps with rpf's motor-coupled dynamics:
    mj_forward's qacc for motor torques u equals rpf.dynamics.forward_dynamics with
    joint torques G u, armature and motor friction."""
    robot = rpf.load_robot(name)
    model = mujoco.MjModel.from_xml_string(rpf.to_mjcf(robot))
    model.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_CONTACT
                                  | mujoco.mjtDisableBit.mjDSBL_LIMIT)
    data = mujoco.MjData(model)
    gear = model.actuator_gear[:, 0]
    for _ in range(3):
        q = rng.uniform(robot.lower, robot.upper)
        qd = rng.normal(size=robot.n)
        u = rng.uniform(-0.2, 0.2, robot.n)  # motor torques [N m]
        data.qpos[:], data.qvel[:], data.ctrl[:] = q, qd, u
        mujoco.mj_forward(model, data)
        expected = rpf.dynamics.forward_dynamics(robot, q, qd, gear * u,
                                                 armature=True, damping=True)
        assert checks.rel(data.qacc, expected) < checks.DYN_REL_TOL
