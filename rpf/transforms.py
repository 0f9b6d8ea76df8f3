"""Homogeneous transforms, the D-H matrix and input checks (layer 0, numpy only).

All poses are ``ndarray (4, 4)`` in metres; batches add leading axes.
"""

from __future__ import annotations

import warnings

import numpy as np

ROTATION_ORTHO_TOL: float = 1e-6
"""Largest accepted ``|R^T R - I|`` entry and ``|det R - 1|`` for a rotation matrix.

Beyond it a matrix is rejected (a typo, a reflection, printed decimals). Base,
tool and IK targets between `ROTATION_EXACT_TOL` and this value are replaced by
the nearest rotation with a `NonOrthonormalWarning` (`repair_pose`)."""

ROTATION_EXACT_TOL: float = 1e-12
"""Largest ``|R^T R - I|`` entry, ``|det R - 1|`` and last-row error of a pose used
as is by `repair_pose` (base, tool, IK targets).

Why: a pose error e moves IK results by about e (a base 4e-7 off orthonormal put
IK 3.9e-7 off); 1e-12 keeps that far inside the 1e-9 guarantee, while products of
a few dozen exact rotations (round-off ~1e-15) pass untouched."""


class NonOrthonormalWarning(UserWarning):
    """A pose's rotation was replaced by the nearest rotation matrix (`repair_pose`)."""

GIMBAL_TOL: float = 1e-12
"""Below this ``cos(pitch)`` the roll-pitch-yaw extraction treats pitch as +-90 deg."""


def check_finite(x, name: str, shape: tuple | None = None) -> np.ndarray:
    """Return ``x`` as a float array, raising ValueError on NaN/inf or a wrong shape.

    Complex input raises TypeError (its imaginary part would be dropped silently).

    ``shape`` may contain ``None`` for a free dimension and ``...`` as its first entry
    for any number of leading (batch) axes.
    """
    try:
        arr = np.asarray(x)
        real = arr.dtype.kind != "c"
        arr = arr.astype(float, copy=False) if real else arr
    except (TypeError, ValueError) as exc:
        raise TypeError(
            f"{name} must be a numeric array, got {type(x).__name__}"
        ) from exc
    if not real:  # astype(float) would drop the imaginary part with only a warning
        raise TypeError(f"{name} must be real, got complex values {arr!r}")
    if shape is not None:
        want = tuple(shape)
        if want and want[0] is Ellipsis:
            tail = want[1:]
            ok = arr.ndim >= len(tail) and all(
                w is None or w == s
                for w, s in zip(tail, arr.shape[arr.ndim - len(tail) :], strict=True)
            )
        else:
            ok = arr.ndim == len(want) and all(
                w is None or w == s for w, s in zip(want, arr.shape, strict=True)
            )
        if not ok:
            shown = tuple(
                "N" if w is None else ("..." if w is Ellipsis else w) for w in want
            )
            raise ValueError(f"{name} must have shape {shown}, got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} contains NaN or inf: {arr!r}")
    return arr


def check_rotation(
    R, name: str = "rotation", tol: float = ROTATION_ORTHO_TOL
) -> np.ndarray:
    """Check that ``R`` (..., 3, 3) is a proper rotation; return it as float array."""
    R = check_finite(R, name, (..., 3, 3))
    err = np.abs(np.swapaxes(R, -1, -2) @ R - np.eye(3)).max(initial=0.0)
    det = np.linalg.det(R)
    if err > tol or np.any(np.abs(det - 1.0) > tol):
        raise ValueError(
            f"{name} is not a rotation matrix (max |R^T R - I| = {err:.3g}, "
            f"det = {np.min(det):.6g}); expected orthonormal with det +1 within {tol:g}"
        )
    return R


def check_pose(T, name: str = "pose", tol: float = ROTATION_ORTHO_TOL) -> np.ndarray:
    """Check a homogeneous transform (..., 4, 4): finite, rotation, last row."""
    T = check_finite(T, name, (..., 4, 4))
    check_rotation(T[..., :3, :3], f"{name} rotation block", tol)
    if np.abs(T[..., 3, :] - np.array([0.0, 0.0, 0.0, 1.0])).max(initial=0.0) > tol:
        raise ValueError(f"{name} last row must be [0, 0, 0, 1]")
    return T


def pose_error(T) -> np.ndarray:
    """Largest of ``|R^T R - I|``, ``|det R - 1|`` and the last-row error, per pose."""
    T = np.asarray(T, dtype=float)
    R = T[..., :3, :3]
    ortho = np.abs(np.swapaxes(R, -1, -2) @ R - np.eye(3)).max(axis=(-2, -1))
    c0, c1, c2 = R[..., :, 0], R[..., :, 1], R[..., :, 2]
    det = np.abs(np.sum(c0 * np.cross(c1, c2), axis=-1) - 1.0)
    last = np.abs(T[..., 3, :] - np.array([0.0, 0.0, 0.0, 1.0])).max(axis=-1)
    return np.maximum(np.maximum(ortho, det), last)


def repair_pose(T, name: str = "pose") -> np.ndarray:
    """Check poses (..., 4, 4); make nearly orthonormal ones exact, with a warning.

    The one policy of rpf for base, tool and IK targets: a pose within
    `ROTATION_EXACT_TOL` is returned as is; one within `ROTATION_ORTHO_TOL` gets the
    nearest rotation (SVD, `orthonormalize`) and last row [0, 0, 0, 1], and a
    `NonOrthonormalWarning` naming ``name`` and the error; anything else raises
    ValueError (`check_pose`).

    Examples
    --------
    >>> import warnings
    >>> T = np.eye(4)
    >>> T[0, 0] = 1.0 + 4e-7
    >>> with warnings.catch_warnings(record=True) as caught:
    ...     warnings.simplefilter("always")
    ...     fixed = repair_pose(T, "base")
    >>> float(pose_error(fixed)) < 1e-15, caught[0].category.__name__
    (True, 'NonOrthonormalWarning')
    """
    T = check_finite(T, name, (..., 4, 4))
    err = pose_error(T)
    if np.any(err > ROTATION_ORTHO_TOL):
        check_pose(T, name)  # raises with the message of check_pose
    bad = err > ROTATION_EXACT_TOL
    if not np.any(bad):
        return T
    T = np.array(T, dtype=float)
    T[bad, :3, :3] = orthonormalize(T[bad, :3, :3])
    T[bad, 3, :] = [0.0, 0.0, 0.0, 1.0]
    warnings.warn(
        f"{name}: rotation is {float(np.max(err)):.3g} off orthonormal (more than "
        f"{ROTATION_EXACT_TOL:g}); using the nearest rotation matrix instead",
        NonOrthonormalWarning, stacklevel=3)
    return T


def rot_x(angle) -> np.ndarray:
    """Rotation matrix about x by ``angle`` [rad] (broadcasts over arrays)."""
    c, s = np.cos(angle), np.sin(angle)
    R = np.zeros(np.shape(angle) + (3, 3))
    R[..., 0, 0] = 1.0
    R[..., 1, 1], R[..., 1, 2] = c, -s
    R[..., 2, 1], R[..., 2, 2] = s, c
    return R


def rot_y(angle) -> np.ndarray:
    """Rotation matrix about y by ``angle`` [rad]."""
    c, s = np.cos(angle), np.sin(angle)
    R = np.zeros(np.shape(angle) + (3, 3))
    R[..., 1, 1] = 1.0
    R[..., 0, 0], R[..., 0, 2] = c, s
    R[..., 2, 0], R[..., 2, 2] = -s, c
    return R


def rot_z(angle) -> np.ndarray:
    """Rotation matrix about z by ``angle`` [rad]."""
    c, s = np.cos(angle), np.sin(angle)
    R = np.zeros(np.shape(angle) + (3, 3))
    R[..., 2, 2] = 1.0
    R[..., 0, 0], R[..., 0, 1] = c, -s
    R[..., 1, 0], R[..., 1, 1] = s, c
    return R


def pose_from_rotation_translation(R, p) -> np.ndarray:
    """Poses from rotations (..., 3, 3) and positions (..., 3)."""
    R = np.asarray(R, dtype=float)
    p = np.asarray(p, dtype=float)
    shape = np.broadcast_shapes(R.shape[:-2], p.shape[:-1])
    T = np.zeros(shape + (4, 4))
    T[..., :3, :3] = R
    T[..., :3, 3] = p
    T[..., 3, 3] = 1.0
    return T


def matrix_from_rpy(rpy) -> np.ndarray:
    """URDF rotation ``Rz(yaw) Ry(pitch) Rx(roll)`` from (..., 3) rpy [rad]."""
    rpy = np.asarray(rpy, dtype=float)
    return rot_z(rpy[..., 2]) @ rot_y(rpy[..., 1]) @ rot_x(rpy[..., 0])


def rpy_from_matrix(R) -> np.ndarray:
    """Roll, pitch, yaw [rad] with ``R = Rz(yaw) Ry(pitch) Rx(roll)``.

    At pitch = +-90 deg (gimbal lock) roll is set to 0 and yaw carries the rest, so
    ``matrix_from_rpy(rpy_from_matrix(R)) == R`` still holds.
    """
    R = np.asarray(R, dtype=float)
    pitch = np.arctan2(-R[2, 0], np.hypot(R[0, 0], R[1, 0]))
    if np.hypot(R[0, 0], R[1, 0]) < GIMBAL_TOL:
        roll = 0.0
        yaw = np.arctan2(-R[0, 1], R[1, 1])
    else:
        roll = np.arctan2(R[2, 1], R[2, 2])
        yaw = np.arctan2(R[1, 0], R[0, 0])
    return np.array([roll, pitch, yaw])


def pose_from_xyz_rpy(xyz, rpy) -> np.ndarray:
    """Pose from a position [m] and URDF roll-pitch-yaw angles [rad]."""
    return pose_from_rotation_translation(matrix_from_rpy(rpy), xyz)


def pose_from_nsa(p, n, s, a) -> np.ndarray:
    """Pose from a position and the n, s, a columns (thesis notation), as given."""
    R = np.column_stack([n, s, a]).astype(float)
    return pose_from_rotation_translation(R, p)


def orthonormalize(R) -> np.ndarray:
    """Nearest rotation matrix (Frobenius norm) via SVD, for rounded printed poses.

    ``R`` (..., 3, 3); a batch gives one rotation per matrix.
    """
    U, _, Vt = np.linalg.svd(np.asarray(R, dtype=float))
    U = U.copy()
    U[..., :, 2] *= np.sign(np.linalg.det(U @ Vt))[..., None]
    return U @ Vt


def invert_pose(T) -> np.ndarray:
    """Inverse of homogeneous transforms (..., 4, 4)."""
    T = np.asarray(T, dtype=float)
    Rt = np.swapaxes(T[..., :3, :3], -1, -2)
    return pose_from_rotation_translation(Rt, -(Rt @ T[..., :3, 3:4])[..., 0])


def matrix_from_dh(a, d, alpha, theta) -> np.ndarray:
    """Standard D-H transform ``Rz(theta) Tz(d) Tx(a) Rx(alpha)`` (broadcasts)."""
    a, d, alpha, theta = np.broadcast_arrays(
        *(np.asarray(v, dtype=float) for v in (a, d, alpha, theta))
    )
    ct, st = np.cos(theta), np.sin(theta)
    ca, sa = np.cos(alpha), np.sin(alpha)
    A = np.zeros(theta.shape + (4, 4))
    A[..., 0, 0], A[..., 0, 1], A[..., 0, 2], A[..., 0, 3] = (
        ct,
        -st * ca,
        st * sa,
        a * ct,
    )
    A[..., 1, 0], A[..., 1, 1], A[..., 1, 2], A[..., 1, 3] = (
        st,
        ct * ca,
        -ct * sa,
        a * st,
    )
    A[..., 2, 1], A[..., 2, 2], A[..., 2, 3] = sa, ca, d
    A[..., 3, 3] = 1.0
    return A


def rotation_angle_between(R1, R2) -> np.ndarray:
    """Angle [rad] of the relative rotation ``R1^T R2`` (..., 3, 3)."""
    Rrel = np.swapaxes(np.asarray(R1), -1, -2) @ np.asarray(R2)
    tr = np.trace(Rrel, axis1=-2, axis2=-1)
    # acos loses precision near 0; use the norm of the skew part as well
    skew = np.stack(
        [
            Rrel[..., 2, 1] - Rrel[..., 1, 2],
            Rrel[..., 0, 2] - Rrel[..., 2, 0],
            Rrel[..., 1, 0] - Rrel[..., 0, 1],
        ],
        axis=-1,
    )
    return np.arctan2(0.5 * np.linalg.norm(skew, axis=-1), 0.5 * (tr - 1.0))


def wrap_to_pi(angle) -> np.ndarray:
    """Wrap angles to (-pi, pi]."""
    w = np.mod(np.asarray(angle, dtype=float) + np.pi, 2.0 * np.pi) - np.pi
    return np.where(w == -np.pi, np.pi, w)
