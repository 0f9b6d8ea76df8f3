"""The Path tab of the ``rpf studio`` web app (thesis Figure 6.45), layer 5.

A mixin of `rpf.studio.app.Studio`: record, list, edit and delete points, solve them
with `rpf.ik.follow_path`, play the motion, and for an arm with motors run the
closed-loop simulation and plot tracking error and motor voltage (uPlot charts).
"""

from __future__ import annotations

import functools
import threading
import time

import numpy as np

from rpf.studio.path import PLAY_RATE_HZ


def _fmt_vec(v, digits: int = 1) -> str:
    return ", ".join(f"{x:.{digits}f}" for x in v)


def guarded(method):
    """Show a GUI callback's unexpected exception in the status line.

    Expected user errors are already messages of `StudioState`; this is the net for
    the rest, so that the page says what happened and the server keeps serving.
    """

    @functools.wraps(method)
    def wrapper(self, *args, **kw):
        try:
            return method(self, *args, **kw)
        except Exception as exc:  # noqa: BLE001 - shown to the user, not swallowed
            self.state.message = f"error: {type(exc).__name__}: {exc}"
            self._show_status()
            return None

    return wrapper


class PathTab:
    """Path-tab widgets and callbacks of `Studio`."""

    def _build_path_tab(self) -> None:
        gui = self.server.gui
        with self.tab["Path"]:
            gui.add_button("Record current pose").on_click(
                lambda _e: self._path(self.state.record_point))
            self.path_md = gui.add_markdown("no points")
            self.pt_index = gui.add_number("Point #", 1, min=1, step=1)
            self.pt_xyz = gui.add_vector3("Point xyz [mm]", (0.0, 0.0, 0.0), step=1.0)
            self.pt_rpy = gui.add_vector3("Point rpy [deg]", (0.0, 0.0, 0.0), step=1.0)
            self.pt_index.on_update(lambda _e: self._show_point())
            gui.add_button("Apply to point").on_click(lambda _e: self._path(
                self.state.edit_point, int(self.pt_index.value) - 1,
                self.pt_xyz.value, self.pt_rpy.value))
            gui.add_button("Delete point").on_click(lambda _e: self._path(
                self.state.remove_point, int(self.pt_index.value) - 1))
            gui.add_button("Solve path (IK)").on_click(
                lambda _e: self._path(self.state.solve_path))
            gui.add_button("Play").on_click(lambda _e: self._play())
            self.sim_button = gui.add_button("Simulate closed loop")
            self.sim_button.on_click(lambda _e: self._simulate())
            self.sim_md = gui.add_markdown("")
            self.plots: list = []

    @guarded
    def _path(self, func, *args) -> None:
        self._act(func, *args)
        with self.lock:
            self._show_path()
            n = len(self.state.path_points)
            if func == self.state.record_point and n:
                self.pt_index.value = n  # shows the new point in the edit fields
            self._show_point()

    def _show_point(self) -> None:
        """Fill the edit fields with the selected point (mm, deg)."""
        rows = self.state.path_rows()
        k = int(self.pt_index.value) - 1
        if 0 <= k < len(rows):
            self.pt_xyz.value = tuple(float(x) for x in np.round(rows[k][0], 3))
            self.pt_rpy.value = tuple(float(x) for x in np.round(rows[k][1], 3))

    def _show_path(self) -> None:
        st = self.state
        rows = st.path_rows()
        if not rows:
            self.path_md.content = "no points"
            return
        sol = st.path_solution
        lines = ["| # | xyz [mm] | rpy [deg] | IK |", "|---|---|---|---|"]
        for k, (xyz, rpy) in enumerate(rows):
            ik = "-"
            if sol is not None:
                ik = ("unreachable" if not sol.valid[k] else
                      f"A={sol.config[k][0]:+d} E={sol.config[k][1]:+d} "
                      f"W={sol.config[k][2]:+d}" + (" jump" if sol.jump[k] else ""))
            lines.append(f"| {k + 1} | {_fmt_vec(xyz)} | {_fmt_vec(rpy)} | {ik} |")
        self.path_md.content = "\n".join(lines)

    @guarded
    def _play(self) -> None:
        with self.lock:
            try:
                frames = self.state.play_frames()
            except ValueError as exc:
                self.state.message = f"path: {exc}"
                self._show_status()
                return

        self.stop_play()
        stop = self._play_stop = threading.Event()

        @guarded
        def run(self):
            for q in frames:
                if stop.is_set():
                    return
                with self.lock:
                    self.state.set_q(q)
                    self.scene.show_arm(self.state.q)
                time.sleep(1.0 / PLAY_RATE_HZ)
            with self.lock:
                self._set_sliders()
                self._refresh()

        self.play_thread = threading.Thread(target=run, args=(self,), daemon=True)
        self.play_thread.start()

    def stop_play(self) -> None:
        """Stop a running playback (call without holding the lock)."""
        t = getattr(self, "play_thread", None)
        if t is not None and t.is_alive():
            self._play_stop.set()
            t.join(timeout=10)

    @guarded
    def _simulate(self) -> None:
        from viser import uplot

        with self.lock:
            self.sim_md.content = "simulating ..."
            ok = self.state.simulate_path()
            self._show_status()
            for p in self.plots:
                p.remove()
            self.plots = []
            if not ok:
                self.sim_md.content = ""
                return
            r = self.state.sim_result
            self.sim_md.content = self.state.message
            t = r.t.astype(np.float64)
            n = r.error.shape[1]
            palette = ("#e6194b", "#3cb44b", "#4363d8", "#f58231", "#911eb4", "#46f0f0")
            series = (uplot.Series(label="t [s]"), *[
                uplot.Series(label=f"joint {j + 1}", stroke=palette[j % 6], width=1)
                for j in range(n)])
            with self.tab["Path"]:
                for title, data in (("tracking error [deg]", np.rad2deg(r.error)),
                                    ("motor voltage [V]", r.voltage)):
                    self.plots.append(self.server.gui.add_uplot(
                        (t, *[data[:, j] for j in range(n)]), series, title=title,
                        aspect=1.6))
