"""Batch dynamics through Pinocchio's ``*InParallel`` calls equal per-state calls.

Correctness only (speed: ``bench/bench_dynamics.py``). Each batch function on
(N, n) arrays must give row k equal to the same function on state k, which runs
Pinocchio's single-state algorithm.
"""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("pinocchio")

import rpf  # noqa: E402
from rpf import dynamics as D  # noqa: E402
from rpf.model import build_model  # noqa: E402

BATCH_ATOL = 1e-12
"""Batch vs per-state gap [N m, kg m^2, rad/s^2]: the same algorithm on the same
numbers (measured 0: bit-identical)."""
N_STATES = 40
ROBOTS = ("puma560", "puma560_thesis", "kuka_kr16_2_urdf", "planar_redundant_proposed")


def _states(robot, rng, n=N_STATES):
    m = robot.n_actuated
    return rng.uniform(-1.5, 1.5, (3, n, m))


def _rows(fn, *arrays):
    return np.array([fn(*rows) for rows in zip(*arrays, strict=True)])


@pytest.mark.parametrize("name", ROBOTS)
def test_inverse_dynamics_batch_equals_rows(name, rng):
    robot = rpf.load_robot(name)
    q, qd, qdd = _states(robot, rng)
    def fn(a, b, c):
        return D.inverse_dynamics(robot, a, b, c)
    np.testing.assert_allclose(fn(q, qd, qdd), _rows(fn, q, qd, qdd), rtol=0,
                               atol=BATCH_ATOL)
    # one (n,) vector broadcasts against the batch
    np.testing.assert_allclose(fn(q, qd[0], qdd), _rows(
        fn, q, np.broadcast_to(qd[0], q.shape), qdd), rtol=0, atol=BATCH_ATOL)


@pytest.mark.parametrize("name", ROBOTS)
def test_gravity_and_mass_batch_equal_rows(name, rng):
    robot = rpf.load_robot(name)
    q = _states(robot, rng)[0]
    np.testing.assert_allclose(D.gravity_torque(robot, q),
                               _rows(lambda a: D.gravity_torque(robot, a), q),
                               rtol=0, atol=BATCH_ATOL)
    M = D.mass_matrix(robot, q)
    np.testing.assert_allclose(M, _rows(lambda a: D.mass_matrix(robot, a), q),
                               rtol=0, atol=BATCH_ATOL)
    np.testing.assert_array_equal(M, np.swapaxes(M, 1, 2))


# only the PUMA files have motors; the mimic model of the planar arm has no aba
FD_CASES = [(name, arm, damp) for name in ROBOTS[:3]
            for arm, damp in ((True, False), (False, False), (True, True))
            if name.startswith("puma") or not (arm or damp)]


@pytest.mark.parametrize(("name", "armature", "damping"), FD_CASES)
def test_forward_dynamics_batch_equals_rows(name, armature, damping, rng):
    robot = rpf.load_robot(name)
    q, qd, tau = _states(robot, rng)
    def fn(a, b, c):
        return D.forward_dynamics(robot, a, b, c, armature=armature, damping=damping)
    np.testing.assert_allclose(fn(q, qd, tau), _rows(fn, q, qd, tau), rtol=0,
                               atol=BATCH_ATOL)


def test_batch_with_gravity_and_payload_equal_rows(rng):
    robot = rpf.load_robot("puma560")
    q, qd, qdd = _states(robot, rng)
    g = np.array([0.0, 3.0, -9.0])
    load = D.Payload(mass=2.0, com=np.array([0.0, 0.0, 0.05]),
                     inertia=np.diag([0.01, 0.01, 0.02]))
    for kw in ({"gravity": g}, {"payload": load}, {"gravity": g, "payload": load}):
        def fn(a, b, c, kw=kw):
            return D.inverse_dynamics(robot, a, b, c, **kw)
        np.testing.assert_allclose(fn(q, qd, qdd), _rows(fn, q, qd, qdd), rtol=0,
                                   atol=BATCH_ATOL)
    np.testing.assert_allclose(
        D.gravity_torque(robot, q, gravity=g),
        _rows(lambda a: D.gravity_torque(robot, a, gravity=g), q), rtol=0,
        atol=BATCH_ATOL)
    np.testing.assert_allclose(
        D.forward_dynamics(robot, q, qd, qdd, gravity=g),
        _rows(lambda a, b, c: D.forward_dynamics(robot, a, b, c, gravity=g),
              q, qd, qdd), rtol=0, atol=BATCH_ATOL)
    # the temporary gravity did not leak into the cached model pool
    np.testing.assert_allclose(
        D.gravity_torque(robot, q),
        _rows(lambda a: D.gravity_torque(robot, a), q), rtol=0, atol=BATCH_ATOL)


def test_raw_model_batch_sees_model_changes(rng):
    """A raw Pinocchio model gets a fresh pool: a change of the model shows."""
    model, _ = build_model(rpf.load_robot("puma560"))
    model = model.copy()
    q, qd, qdd = _states(rpf.load_robot("puma560"), rng, 5)
    before = D.inverse_dynamics(model, q, qd, qdd)
    model.inertias[3].mass = model.inertias[3].mass + 1.0
    after = D.inverse_dynamics(model, q, qd, qdd)
    assert np.abs(after - before).max() > 1e-3
    np.testing.assert_allclose(
        after, _rows(lambda a, b, c: D.inverse_dynamics(model, a, b, c), q, qd, qdd),
        rtol=0, atol=BATCH_ATOL)


def test_single_row_and_empty_batches(rng):
    robot = rpf.load_robot("puma560")
    q, qd, qdd = _states(robot, rng, 1)
    tau = D.inverse_dynamics(robot, q, qd, qdd)
    assert tau.shape == (1, 6)
    np.testing.assert_allclose(tau[0], D.inverse_dynamics(robot, q[0], qd[0],
                                                          qdd[0]), atol=BATCH_ATOL)
    empty = np.zeros((0, 6))
    assert D.inverse_dynamics(robot, empty, empty, empty).shape == (0, 6)
    assert D.gravity_torque(robot, empty).shape == (0, 6)
    assert D.mass_matrix(robot, empty).shape == (0, 6, 6)
    assert D.forward_dynamics(robot, empty, empty, empty).shape == (0, 6)
