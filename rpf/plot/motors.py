"""Plots of motors, PI loops and simulations.

Plots of motors and control: sizing curves, root loci, responses, simulations.
"""

from __future__ import annotations

import numpy as np

_RPM = 60.0 / (2.0 * np.pi)


def _axes(ax, figsize=(5, 3.5)):
    import matplotlib.pyplot as plt

    if ax is None:
        _, ax = plt.subplots(figsize=figsize)
    return ax


def plot_speed_torque(result, ax=None, **kwargs):
    """Speed-torque lines and the current limit.

    Speed-torque lines of a `SteadyState` (thesis Figures 6.2, 6.3), current line.

    One line per voltage (speed [rpm] against generated motor torque [N m]); the
    dashed vertical line is the torque at the current limit K_t I_max.
    """
    ax = _axes(ax)
    for k, v in enumerate(result.voltage):
        ax.plot(result.torque[k], result.speed_rpm[k], label=f"{v:g} V", **kwargs)
    if np.isfinite(result.max_current):
        kt = result.torque[-1, -1] / result.current[-1, -1]
        ax.axvline(
            kt * result.max_current,
            color="k",
            ls="--",
            lw=1,
            label=f"I_max = {result.max_current:g} A",
        )
    ax.set_xlabel("motor torque [N m]")
    ax.set_ylabel("speed [rpm]")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize="small")
    return ax


def plot_power_efficiency(result, ax=None, **kwargs):
    """Power and efficiency curves of a motor.

    Input/output power [W] and efficiency of a `SteadyState` (Figs. 6.5, 6.6).

    Power lines for every voltage against motor torque; the efficiency at V_max on
    a second axis.
    """
    ax = _axes(ax)
    for k, v in enumerate(result.voltage):
        (line,) = ax.plot(
            result.torque[k], result.power_out[k], label=f"P_out {v:g} V", **kwargs
        )
    ax.plot(
        result.torque[-1],
        result.power_in[-1],
        "--",
        color=line.get_color(),
        label=f"P_in {result.voltage[-1]:g} V",
    )
    ax.set_xlabel("motor torque [N m]")
    ax.set_ylabel("power [W]")
    twin = ax.twinx()
    twin.plot(
        result.torque[-1],
        result.efficiency[-1],
        color="k",
        lw=1.5,
        label="efficiency (V_max)",
    )
    twin.set_ylabel("efficiency [-]")
    twin.set_ylim(0, 1)
    lines = ax.get_lines() + twin.get_lines()
    ax.legend(lines, [ln.get_label() for ln in lines], fontsize="x-small")
    ax.grid(True, alpha=0.3)
    return ax


def plot_motor_characteristics(result, ax=None, title: str = "", **kwargs):
    """Motor characteristics at V_max (Figs. 6.7-6.12).

    Speed, current, output power and efficiency at V_max (Figures 6.4-6.12).

    Uses the last voltage row of a `SteadyState`; current, power and efficiency are
    drawn on a second axis, each normalised to its maximum (the thesis scales them
    to RPM_max).
    """
    ax = _axes(ax)
    T = result.torque[-1]
    ax.plot(T, result.speed_rpm[-1], color="C0", label="speed [rpm]", **kwargs)
    ax.set_xlabel("motor torque [N m]")
    ax.set_ylabel("speed [rpm]", color="C0")
    twin = ax.twinx()
    for arr, name, color in (
        (result.current[-1], "current", "C1"),
        (result.power_out[-1], "output power", "C2"),
        (result.efficiency[-1], "efficiency", "C3"),
    ):
        peak = np.nanmax(arr)
        twin.plot(T, arr / peak, color=color, label=f"{name} / {peak:.3g}")
    twin.set_ylabel("normalised")
    twin.set_ylim(0, 1.05)
    lines = ax.get_lines() + twin.get_lines()
    ax.legend(
        lines, [ln.get_label() for ln in lines], fontsize="x-small", loc="upper right"
    )
    ax.grid(True, alpha=0.3)
    if title:
        ax.set_title(title)
    return ax


def plot_root_locus(result, ax=None, xlim=None, ylim=None, **kwargs):
    """A `RootLocus` (python-control data) drawn with matplotlib.

    Branches are lines, open-loop poles crosses and zeros circles; ``xlim``/``ylim``
    [1/s] zoom in (the magnified Figures 6.20, 6.23, ...).
    """
    ax = _axes(ax)
    loci = np.asarray(result.loci)
    for b in range(loci.shape[1]):
        ax.plot(loci[:, b].real, loci[:, b].imag, lw=1.2, **kwargs)
    ax.plot(result.poles.real, result.poles.imag, "kx", ms=7, label="poles")
    if result.zeros.size:
        ax.plot(
            result.zeros.real, result.zeros.imag, "ko", mfc="none", ms=7, label="zeros"
        )
    ax.axhline(0, color="0.6", lw=0.5)
    ax.axvline(0, color="0.6", lw=0.5)
    if xlim is not None:
        ax.set_xlim(*xlim)
    if ylim is not None:
        ax.set_ylim(*ylim)
    ax.set_xlabel("real [1/s]")
    ax.set_ylabel("imag [1/s]")
    ax.set_title(result.name)
    ax.grid(True, alpha=0.3)
    return ax


def plot_step_responses(
    t, responses: dict, ax=None, ylabel: str = "q / q_ref", **kwargs
):
    """Several time responses on one axes.

    Several responses on one axes; ``responses`` maps a label to y(t).
    """
    ax = _axes(ax)
    for label, y in responses.items():
        ax.plot(t, np.asarray(y, dtype=float), label=label, **kwargs)
    ax.set_xlabel("time [s]")
    ax.set_ylabel(ylabel)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize="small")
    return ax


def plot_step_curves(curves, ax=None, x_max: float | None = None,
                     ylabel: str = "q / q_ref", **kwargs):
    """Step responses, each on its own time grid.

    ``curves`` is a sequence of ``(label, t, y)`` (t [s]); the arrays are drawn as
    given. ``x_max`` [s] limits the visible time range only.
    """
    ax = _axes(ax)
    for label, t, y in curves:
        ax.plot(np.asarray(t, dtype=float), np.asarray(y, dtype=float), label=label,
                **kwargs)
    if x_max is not None:
        ax.set_xlim(0.0, x_max)
    ax.set_xlabel("time [s]")
    ax.set_ylabel(ylabel)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize="small")
    return ax


def plot_joint_response(result, ax=None, label: str = "", **kwargs):
    """Position and voltage of a `JointResponse`.

    A `JointResponse`: position vs reference [deg] and voltage [V] (Fig. 6.38).

    ``ax`` is a pair of axes (position, voltage); a new figure when omitted.
    """
    import matplotlib.pyplot as plt

    if ax is None:
        _, ax = plt.subplots(2, 1, figsize=(6, 5), sharex=True)
    ax_q, ax_v = ax
    ax_q.plot(result.t, np.rad2deg(result.q), label=f"q {label}".strip(), **kwargs)
    if not any(ln.get_label() == "reference" for ln in ax_q.get_lines()):
        ax_q.plot(
            result.t, np.rad2deg(result.reference), "k--", lw=1, label="reference"
        )
    ax_v.plot(result.t, result.voltage, label=label or "voltage", **kwargs)
    ax_q.set_ylabel("joint angle [deg]")
    ax_v.set_ylabel("voltage [V]")
    ax_v.set_xlabel("time [s]")
    for a in ax:
        a.grid(True, alpha=0.3)
        a.legend(fontsize="small")
    return ax


def _grid(n, ax, height=2.6):
    import matplotlib.pyplot as plt

    if ax is None:
        rows = int(np.ceil(n / 3))
        _, ax = plt.subplots(
            rows, min(n, 3), figsize=(12, height * rows), sharex=True, squeeze=False
        )
    return np.ravel(ax)


def plot_sim_positions(result, ax=None, label: str = "", **kwargs):
    """Joint positions of a `SimResult` (Fig. 6.46).

    Joint positions and references of a `SimResult` [deg] (Figure 6.46).
    """
    n = result.q.shape[1]
    axes = _grid(n, ax)
    for j in range(n):
        axes[j].plot(
            result.t,
            np.rad2deg(result.q[:, j]),
            label=label or result.controller,
            **kwargs,
        )
        if not any(ln.get_label() == "reference" for ln in axes[j].get_lines()):
            axes[j].plot(
                result.t,
                np.rad2deg(result.q_ref[:, j]),
                "k--",
                lw=0.8,
                label="reference",
            )
        axes[j].set_title(f"joint {j + 1}")
        axes[j].set_ylabel("q [deg]")
        axes[j].grid(True, alpha=0.3)
    for a in axes[-min(n, 3) :]:
        a.set_xlabel("time [s]")
    axes[0].legend(fontsize="small")
    return axes


def plot_sim_signals(result, ax=None, **kwargs):
    """Errors, voltages, currents and torques of a run.

    Errors [deg], voltages [V], currents [A] and motor torques [N m] of a run.

    ``ax`` is four axes; each shows all joints.
    """
    import matplotlib.pyplot as plt

    if ax is None:
        _, ax = plt.subplots(2, 2, figsize=(12, 6), sharex=True)
    axes = np.ravel(ax)
    data = (
        (np.rad2deg(result.error), "error [deg]"),
        (result.voltage, "voltage [V]"),
        (result.current, "current [A]"),
        (result.motor_torque, "motor torque [N m]"),
    )
    for a, (arr, name) in zip(axes, data, strict=True):
        for j in range(arr.shape[1]):
            a.plot(result.t, arr[:, j], label=f"{j + 1}", lw=1, **kwargs)
        a.set_ylabel(name)
        a.grid(True, alpha=0.3)
    axes[0].legend(title="joint", fontsize="x-small", ncol=3)
    for a in axes[-2:]:
        a.set_xlabel("time [s]")
    return axes


def plot_energy(result, ax=None, **kwargs):
    """Energy bookkeeping of a `SimResult` over time [J]."""
    ax = _axes(ax, (6, 3.5))
    e = result.energy
    for key, arr in e.items():
        if np.any(arr != arr[0]):
            ax.plot(result.t, arr - arr[0], label=key, **kwargs)
    stored = sum(e[k] - e[k][0] for k in e if k != "input")
    ax.plot(result.t, e["input"] - e["input"][0] - stored, "k:", label="residual")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("energy since t0 [J]")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize="small")
    return ax
