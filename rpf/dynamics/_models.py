"""Resolution and caching of the Pinocchio models used by ``rpf.dynamics``.

A dynamics function accepts a ``Robot`` (its model comes from
``rpf.model.build_model``), a raw ``pinocchio.Model`` (e.g. from
``rpf.model.load_example_robot``) or a ``(model, data)`` pair. Variants of a model
(with armature, with a payload) are built once and cached beside it.
"""

from __future__ import annotations

import math
import weakref
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from rpf.errors import RobotDefinitionError
from rpf.model import END_FRAME, build_model
from rpf.robot import Robot


JOINT_UNITS: dict[str, str] = {
    "q": "rad", "qd": "rad/s", "qdd": "rad/s^2", "qddd": "rad/s^3", "tau": "N m",
    "voltage": "V", "current": "A", "theta_m": "rad",
}
"""Units of the joint-array arguments, for the error messages."""


def joint_array(x, n: int, name: str) -> np.ndarray:
    """``x`` as a float array of shape (n,) or (N, n), checked.

    Raises TypeError for complex or non-numeric input and ValueError, naming
    ``name``, for a wrong shape or a NaN/inf element (rather than returning NaN).
    """
    arr = np.asarray(x)
    if arr.dtype != np.float64:
        if arr.dtype.kind == "c":
            raise TypeError(f"{name} must be real, got complex values {arr!r}")
        try:
            arr = arr.astype(np.float64)
        except (TypeError, ValueError) as exc:
            raise TypeError(f"{name} must be a numeric array, got {x!r}") from exc
    if arr.ndim not in (1, 2) or arr.shape[-1] != n:
        unit = JOINT_UNITS.get(name, "")
        raise ValueError(
            f"{name} must have shape ({n},) or (N, {n})"
            f"{f' [{unit}]' if unit else ''}, got shape {arr.shape}"
        )
    # a non-finite element makes the sum non-finite (a cheap test on the hot path);
    # a finite sum is conclusive, an overflowing one is checked element by element
    total = sum(arr.tolist()) if arr.ndim == 1 else float(arr.sum())
    if not math.isfinite(total) and not np.isfinite(arr).all():
        idx = tuple(int(i) for i in np.argwhere(~np.isfinite(arr))[0])
        where = idx[0] if len(idx) == 1 else idx
        raise ValueError(f"{name} contains NaN or inf: {name}[{where}] = {arr[idx]}")
    return arr


def batch_size(arrays, names) -> int | None:
    """The common batch length N of checked joint arrays (None: all are (n,)).

    (n,) arrays broadcast against (N, n) ones; two different N raise ValueError.
    """
    sizes = {nm: a.shape[0] for a, nm in zip(arrays, names, strict=False)
             if a.ndim == 2}
    if not sizes:
        return None
    if len(set(sizes.values())) > 1:
        shown = ", ".join(f"{k} has {v}" for k, v in sizes.items())
        raise ValueError(f"batch lengths differ: {shown} rows")
    return next(iter(sizes.values()))


@dataclass(frozen=True, eq=False)
class Payload:
    """A rigid load fixed to the end frame (``tool0``) of the robot.

    Attributes
    ----------
    mass : float
        Mass of the load [kg].
    com : ndarray, shape (3,)
        Centre of mass in the end frame [m].
    inertia : ndarray, shape (3, 3)
        Inertia tensor about the centre of mass, end-frame axes [kg m^2].
    """

    mass: float
    com: np.ndarray = (0.0, 0.0, 0.0)
    inertia: np.ndarray = ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0))

    def __post_init__(self):
        mass = float(self.mass)
        com = np.array(self.com, dtype=float)
        inertia = np.array(self.inertia, dtype=float)
        if not np.isfinite(mass) or mass < 0.0:
            raise ValueError(f"payload mass must be finite and >= 0 kg, got {mass}")
        if com.shape != (3,) or not np.isfinite(com).all():
            raise ValueError(
                f"payload com must be 3 finite numbers [m], got {self.com}"
            )
        if inertia.shape != (3, 3) or not np.isfinite(inertia).all():
            raise ValueError("payload inertia must be a finite 3x3 matrix [kg m^2]")
        if not np.allclose(inertia, inertia.T, atol=1e-12, rtol=0.0):
            raise ValueError("payload inertia must be symmetric")
        object.__setattr__(self, "mass", mass)
        object.__setattr__(self, "com", com)
        object.__setattr__(self, "inertia", inertia)

    def key(self) -> tuple:
        """Hashable identity of the payload (for the model cache)."""
        return (self.mass, *self.com.tolist(), *self.inertia.ravel().tolist())


class Ctx:
    """A model, its data, and the robot it came from (None for a raw model)."""

    __slots__ = ("model", "data", "robot", "n", "zero", "variants", "__weakref__")

    def __init__(self, model, data, robot: Robot | None):
        self.model, self.data, self.robot = model, data, robot
        self.n = int(model.nv)
        self.zero = np.zeros(self.n)
        self.variants: dict = {}


_ROBOT_CTX: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()
_RAW_CTX: dict[int, Ctx] = {}


def ctx_of(robot) -> Ctx:
    """The cached context of a Robot, a ``pinocchio.Model`` or a (model, data) pair."""
    if isinstance(robot, Robot):
        ctx = _ROBOT_CTX.get(robot)
        if ctx is None:
            if robot.inertials is None:
                raise RobotDefinitionError(
                    f"{robot.name}: the robot has no inertials ([joint.inertial] "
                    "tables); dynamics needs link masses and inertias"
                )
            model, data = build_model(robot)
            ctx = _ROBOT_CTX[robot] = Ctx(model, data, robot)
        return ctx
    if isinstance(robot, pin.Model):
        ctx = _RAW_CTX.get(id(robot))
        if ctx is None or ctx.model is not robot:
            ctx = _RAW_CTX[id(robot)] = Ctx(robot, robot.createData(), None)
        return ctx
    if (
        isinstance(robot, tuple)
        and len(robot) == 2
        and isinstance(robot[0], pin.Model)
        and isinstance(robot[1], pin.Data)
    ):
        ctx = _RAW_CTX.get(id(robot[0]))
        if ctx is None or ctx.model is not robot[0] or ctx.data is not robot[1]:
            ctx = _RAW_CTX[id(robot[0])] = Ctx(robot[0], robot[1], None)
        return ctx
    raise TypeError(
        "expected an rpf.Robot, a pinocchio.Model or a (pinocchio.Model, "
        f"pinocchio.Data) pair, got {type(robot).__name__}"
    )


def end_frame(model) -> int:
    """Frame id of the end frame: ``tool0`` when present, else the last frame."""
    if model.existFrame(END_FRAME):
        return int(model.getFrameId(END_FRAME))
    return len(model.frames) - 1


def payload_ctx(ctx: Ctx, payload: Payload) -> Ctx:
    """A cached copy of the model with ``payload`` attached to the end frame."""
    if not isinstance(payload, Payload):
        raise TypeError(
            f"payload must be rpf.dynamics.Payload, got {type(payload).__name__}"
        )
    key = ("payload", payload.key())
    out = ctx.variants.get(key)
    if out is None:
        model = pin.Model(ctx.model)
        frame = model.frames[end_frame(model)]
        body = pin.Inertia(payload.mass, payload.com, payload.inertia)
        joint = frame.parentJoint if hasattr(frame, "parentJoint") else frame.parent
        model.appendBodyToJoint(joint, body, frame.placement)
        out = Ctx(model, model.createData(), ctx.robot)
        if len(ctx.variants) > 64:  # bound the cache of payload variants
            ctx.variants.clear()
        ctx.variants[key] = out
    return out


def armature_ctx(ctx: Ctx, armature: np.ndarray) -> Ctx:
    """A cached copy of the model with ``model.armature`` set [kg m^2]."""
    key = ("armature", tuple(np.asarray(armature, float).tolist()))
    out = ctx.variants.get(key)
    if out is None:
        model = pin.Model(ctx.model)
        model.armature = np.asarray(armature, dtype=float).copy()
        out = Ctx(model, model.createData(), ctx.robot)
        ctx.variants[key] = out
    return out
