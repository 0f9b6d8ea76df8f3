"""The compiled simulator right-hand side equals the numpy one (correctness only).

Speed is measured in ``bench/bench_sim.py``; here the numba kernel of
`rpf.sim._jit` is compared with `_Plant.rhs_numpy` on random states, and a whole
closed-loop run with the kernel with the same run on the numpy path.
"""

from __future__ import annotations

import numpy as np
import pytest

import rpf
from rpf import _jit
from rpf.sim import closed_loop as cl
from rpf.sim import controllers_for, path_from_poses, simulate, spline_trajectory

pytest.importorskip("numba")

RHS_RTOL = 1e-12
"""Relative gap allowed between kernel and numpy right-hand sides (round-off of a
different summation order and of the 6 x 6 elimination; measured about 1e-15)."""
TRAJ_ATOL_RAD = 1e-6
"""Issue 14: trajectories unchanged to 1e-6 rad; both runs use rtol 1e-6, and
round-off steers the adaptive steps apart a little (measured about 3e-7 rad)."""
ENERGY_RTOL = 1e-12
"""Vectorised stored energies vs the per-sample `stored_energy` (round-off)."""
TIMES_S = (0.0, 0.3, 0.5, 0.77, 1.0, 2.5, 9.5, 9.7, 10.0, 11.0)


@pytest.fixture(scope="module")
def puma():
    robot = rpf.load_robot("puma560")
    traj = spline_trajectory(path_from_poses(robot).q)
    return robot, traj


@pytest.fixture(scope="module")
def loops(puma):
    """The loop designs of each controller, designed once (the PID design is slow)."""
    robot, traj = puma
    return {c: controllers_for(robot, c, traj.points) for c in ("designed", "pid")}


@pytest.fixture
def numpy_only(monkeypatch):
    """Make `rpf._jit.kernels` answer None for the simulator kernel."""
    monkeypatch.setitem(_jit._LOADED, "rpf.sim._jit", None)


@pytest.mark.parametrize("controller", ["designed", "pid"])
@pytest.mark.parametrize("feedforward", cl.FEEDFORWARDS)
@pytest.mark.parametrize("current_limit", [True, False])
def test_rhs_kernel_equals_numpy(puma, loops, rng, controller, feedforward,
                                 current_limit):
    robot, traj = puma
    plant = cl._Plant(robot, loops[controller], traj, feedforward, None,
                      current_limit)
    assert plant._jit is not None, "the numba kernel did not load"
    x0 = plant.initial_state(0.0)
    for t in TIMES_S:  # holds, knots, inside segments, past the end
        x = x0 + rng.normal(0.0, 0.3, x0.shape) * np.maximum(np.abs(x0), 0.1)
        fast, ref = plant.rhs(t, x), plant.rhs_numpy(t, x)
        scale = np.maximum(1.0, np.abs(ref))
        assert np.all(np.abs(fast - ref) <= RHS_RTOL * scale), (t, fast - ref)


def test_rhs_kernel_saturated_states(puma, loops):
    """Voltage saturation and the current limiter act the same in both."""
    robot, traj = puma
    plant = cl._Plant(robot, loops["designed"], traj, "none", None, True)
    x = plant.initial_state(0.0)
    x[:6] += 1.0  # a large error: every loop saturates
    x[12:18] = 10.0 * plant.imax  # far beyond the current limit
    v, v_cmd, _ = plant.voltage(2.0, x)
    assert np.any(np.abs(v_cmd) > plant.vmax)
    np.testing.assert_allclose(plant.rhs(2.0, x), plant.rhs_numpy(2.0, x),
                               rtol=RHS_RTOL, atol=0.0)


def test_stored_energies_equal_per_sample(puma, loops, rng):
    robot, traj = puma
    plant = cl._Plant(robot, loops["designed"], traj, "none", None, True)
    q, qd, i = rng.uniform(-1.0, 1.0, (3, 50, 6))
    loop = np.array([plant.stored_energy(*s) for s in zip(q, qd, i, strict=True)])
    np.testing.assert_allclose(plant.stored_energies(q, qd, i), loop,
                               rtol=ENERGY_RTOL, atol=1e-14)


def test_simulation_unchanged_by_kernel(puma, loops, monkeypatch):
    robot, traj = puma
    designs = loops["designed"]
    fast = simulate(robot, designs=designs, trajectory=traj)
    monkeypatch.setitem(_jit._LOADED, "rpf.sim._jit", None)
    slow = simulate(robot, designs=designs, trajectory=traj)
    assert fast.method == slow.method == "LSODA"
    np.testing.assert_array_equal(fast.t, slow.t)
    assert np.abs(fast.q - slow.q).max() <= TRAJ_ATOL_RAD
    assert np.abs(fast.qd - slow.qd).max() <= 1e3 * TRAJ_ATOL_RAD


def test_numpy_fallback_runs(puma, loops, numpy_only):
    robot, traj = puma
    plant = cl._Plant(robot, loops["designed"], traj, "none", None, True)
    assert plant._jit is None
    x = plant.initial_state(0.0)
    np.testing.assert_array_equal(plant.rhs(1.0, x), plant.rhs_numpy(1.0, x))
