"""The Path panel's state: recorded poses, IK along them, playback, simulation.

Thesis Figure 6.45 (create a robot path and solve it): poses are recorded from the
current arm pose, listed and edited in mm and degrees, solved with branch continuity
by `rpf.ik.follow_path`, timed by `rpf.sim.spline_trajectory` and, for an arm with
motors and inertials, run through `rpf.sim.simulate` (closed loop, tracking error and
motor voltages).
"""

from __future__ import annotations

import numpy as np

from rpf import transforms as tf

PLAY_RATE_HZ: float = 20.0
"""Frames per second of the path playback (smooth enough over a local websocket)."""

SEGMENT_TIME_S: float = 1.0
"""Time between two recorded points in playback and simulation [s]."""


class PathMixin:
    """Path methods of `rpf.studio.state.StudioState`."""

    def reset_path(self) -> None:
        """Forget the recorded points and every result derived from them."""
        self.path_points: list[np.ndarray] = []
        self._path_changed()

    def _path_changed(self) -> None:
        self.path_solution = None
        self.sim_result = None

    def record_point(self) -> int:
        """Append the current end-frame pose; return the point count."""
        self.path_points.append(self.flange_pose())
        self._path_changed()
        self.message = f"recorded point {len(self.path_points)}"
        return len(self.path_points)

    def path_rows(self) -> list[tuple[np.ndarray, np.ndarray]]:
        """(xyz [mm], rpy [deg]) of every recorded point."""
        return [(1000 * T[:3, 3], np.rad2deg(tf.rpy_from_matrix(T[:3, :3])))
                for T in self.path_points]

    def edit_point(self, index: int, xyz_mm, rpy_deg) -> bool:
        """Replace point ``index`` (0-based) by a pose in mm and deg."""
        try:
            if not 0 <= index < len(self.path_points):
                raise ValueError(f"point must be 1..{len(self.path_points)}, "
                                 f"got {index + 1}")
            xyz = tf.check_finite(xyz_mm, "point position [mm]", (3,)) / 1000
            rpy = np.deg2rad(tf.check_finite(rpy_deg, "point rpy [deg]", (3,)))
        except (ValueError, TypeError) as exc:
            self.message = f"error: {exc}"
            return False
        self.path_points[index] = tf.pose_from_xyz_rpy(xyz, rpy)
        self._path_changed()
        self.message = f"point {index + 1} changed"
        return True

    def remove_point(self, index: int) -> bool:
        """Delete point ``index`` (0-based)."""
        if not 0 <= index < len(self.path_points):
            self.message = f"error: no point {index + 1}"
            return False
        del self.path_points[index]
        self._path_changed()
        self.message = f"point {index + 1} removed"
        return True

    def solve_path(self) -> bool:
        """Solve the points with `rpf.ik.follow_path` from the joints."""
        from rpf import ik

        try:
            if len(self.path_points) < 2:
                raise ValueError("record at least two points first")
            self.robot.check_rpf()
            sol = ik.follow_path(self.robot, np.stack(self.path_points), self.q_full)
        except ValueError as exc:
            self.message = f"path: {exc}"
            return False
        self.path_solution = sol
        self.sim_result = None
        bad = np.flatnonzero(~sol.valid)
        jumps = np.flatnonzero(sol.jump)
        note = ""
        if bad.size:
            note += f"; unreachable points {', '.join(str(i + 1) for i in bad)}"
        if jumps.size:
            note += ("; branch jumps before points "
                     f"{', '.join(str(i + 1) for i in jumps)}")
        self.message = (f"path solved: {int(sol.valid.sum())} of {sol.valid.size} "
                        f"points{note}")
        return True

    def trajectory(self):
        """`rpf.sim.spline_trajectory` through the solved joint path."""
        from rpf.sim import spline_trajectory

        sol = self.path_solution
        if sol is None or not sol.valid.all():
            raise ValueError("solve the path first (every point must be reachable)")
        return spline_trajectory(sol.q, segment_time=SEGMENT_TIME_S)

    def play_frames(self) -> np.ndarray:
        """Joint values [rad] of the playback, shape (n_frames, n).

        Sampled at `PLAY_RATE_HZ` along `trajectory`.
        """
        traj = self.trajectory()
        t = np.arange(0.0, traj.duration + 0.5 / PLAY_RATE_HZ, 1.0 / PLAY_RATE_HZ)
        return traj.evaluate(t)[0]

    @property
    def can_simulate(self) -> bool:
        """True when the robot has motors and inertials to simulate."""
        return self.robot.motors is not None and self.robot.inertials is not None

    def simulate_path(self) -> bool:
        """Run `rpf.sim.simulate` along the solved path."""
        from rpf import sim

        try:
            if not self.can_simulate:
                raise ValueError(f"{self.robot.name} has no motor/inertial data")
            self.sim_result = sim.simulate(self.robot, trajectory=self.trajectory())
        except (ValueError, RuntimeError) as exc:
            self.message = f"simulation: {exc}"
            return False
        r = self.sim_result
        self.message = (f"simulated {r.t[-1]:.1f} s: peak tracking error "
                        f"{np.rad2deg(r.peak_error.max()):.3g} deg, peak voltage "
                        f"{r.peak_voltage.max():.3g} V")
        return True
