"""numba kernel of the closed-form IK (loaded by `rpf._jit.kernels`).

One compiled function per analytic step of `rpf.ik._steps`, under the same
name, with the same operation order as its ``MATH`` (Python float) path, so
that the kernel reproduces `_theta_rows` of `rpf.ik._closed` bit for bit:
numba's ``atan2``, ``sin``, ``cos`` and ``sqrt`` are the C library's, as
Python's ``math`` ones are, and `rpf._jit._fp.hypot` is CPython's two-argument
``math.hypot`` (libm's ``hypot``, which numpy and numba call, differs in the
last bit on ~0.1 % of arguments). `solve` and `solve_batch` both run it, so
their rows are bit-identical for every pose. Every number, tolerances
included, comes in the constant array ``C`` (`pack`), none is compiled in, so
a changed tolerance in `rpf.ik._types` never meets a stale compiled cache.
The label check (`_settle`), the polish of near-RPF arms and the pose check
stay in Python.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from rpf import transforms as tf
from rpf._jit._fp import hypot
from rpf.ik._types import LABEL_CHECK_REL, WRIST_SINGULAR_TOL

FIELDS: tuple[str, ...] = (
    "K1", "K2", "K4", "K5", "K6", "a1", "a2", "a6", "d1", "rho", "gamma", "absD",
    "K1D", "a2_sq", "rho_sq", "two_a2_rho", "neg_K2_rho", "k23", "K1_k23", "K6_d6",
    "neg_K4K5", "K4K5", "K5K6", "r2_min", "w_sum", "w_dif", "w_min", "w_max",
    "check_m", "shoulder_free", "shoulder_sing2", "elbow_free", "elbow_sing2",
)
"""The `_Params` fields in ``C``, in this order; then `_EXTRA`, offset, sign."""
_EXTRA = ("wrist_tol", "label_check", "pi", "inv_two_pi", "two_pi", "pose_tol")
(K1, K2, K4, K5, K6, A1, A2, A6, D1, RHO, GAMMA, ABSD, K1D, A2_SQ, RHO_SQ,
 TWO_A2_RHO, NEG_K2_RHO, K23, K1_K23, K6_D6, NEG_K4K5, K4K5, K5K6, R2_MIN, W_SUM,
 W_DIF, W_MIN, W_MAX, CHECK_M, SHOULDER_FREE, SHOULDER_SING2, ELBOW_FREE,
 ELBOW_SING2, WRIST_TOL, LABEL_CHECK, PI, INV_TWO_PI, TWO_PI, POSE_TOL) = range(
    len(FIELDS) + len(_EXTRA))
OFFSET = len(FIELDS) + len(_EXTRA)
SIGN = OFFSET + 6
HAS_BASE, HAS_TOOL = SIGN + 6, SIGN + 7  # 1.0 when base / tool is not identity
BASE_INV = SIGN + 8  # the inverse base (16, row-major), then the inverse tool
TOOL_INV = BASE_INV + 16
REFS = TOOL_INV + 16  # theta1, theta2, theta4 references without a seed
SIZE = REFS + 3

_OPTS = {"cache": True, "nogil": True, "error_model": "numpy"}
# numba-level inlining for the one-line helpers and for `arm` and `branch` (into
# `_pose` only: 8 % faster for 0.1 s more compile); inlining `hypot` and the
# entry points' helpers as well doubles the cold compile time
_INLINE = dict(_OPTS, inline="always")


def pack(P) -> np.ndarray:
    """The constant array ``C`` of the kernel for `_Params` P."""
    extra = (WRIST_SINGULAR_TOL, LABEL_CHECK_REL, np.pi, 1.0 / (2.0 * np.pi),
             2.0 * np.pi, 0.5 * tf.ROTATION_EXACT_TOL)
    C = np.empty(SIZE)
    C[:len(FIELDS)] = [float(getattr(P, f)) for f in FIELDS]
    C[len(FIELDS):OFFSET] = extra
    C[OFFSET:SIGN] = P.offset
    C[SIGN:HAS_BASE] = P.sign
    for flag, at, M in ((HAS_BASE, BASE_INV, P.base_inv),
                        (HAS_TOOL, TOOL_INV, P.tool_inv)):
        C[flag] = 0.0 if M is None else 1.0
        C[at:at + 16] = np.eye(4).ravel() if M is None else np.ravel(M)
    C[REFS:SIZE] = P.offset1, P.offset2, P.offset4
    return C


@nb.njit(**_INLINE)
def _nonneg(x):
    return x if x > 0.0 else 0.0  # max(0.0, x): the first argument on a tie


@nb.njit(**_INLINE)
def _clip_unit(x):
    m = -1.0 if -1.0 > x else x  # min(max(x, -1.0), 1.0), Python's tie rules
    return 1.0 if 1.0 < m else m


@nb.njit(**_INLINE)
def wrist_centre(C, n, a, p):
    """`rpf.ik._steps.wrist_centre`."""
    a6, k = C[A6], C[K6_D6]
    return (p[0] - a6 * n[0] - k * a[0], p[1] - a6 * n[1] - k * a[1],
            p[2] - a6 * n[2] - k * a[2])


@nb.njit(**_INLINE)
def arm(C, px, py, pz, A, theta1_ref):
    """`rpf.ik._steps.arm` without ``edge`` (the kernel defers nothing)."""
    rxy2 = px * px + py * py
    rxy = hypot(px, py)
    r2 = (rxy - C[ABSD]) * (rxy + C[ABSD])
    r = math.sqrt(_nonneg(r2))
    Ar = r * A
    th1 = math.atan2(-Ar * py + C[K1D] * px, -Ar * px - C[K1D] * py)
    if C[SHOULDER_FREE] != 0.0 and rxy2 < C[SHOULDER_SING2]:
        th1 = theta1_ref
    c1, s1 = math.cos(th1), math.sin(th1)
    x = c1 * px + s1 * py - C[A1]
    y = C[K1] * (pz - C[D1])
    cos_e = (x * x + y * y - C[A2_SQ] - C[RHO_SQ]) / C[TWO_A2_RHO]
    w = hypot(x, y)
    one_m = (C[W_SUM] - w) * (C[W_SUM] + w) / C[TWO_A2_RHO]
    one_p = (w - C[W_DIF]) * (w + C[W_DIF]) / C[TWO_A2_RHO]
    sin_sq = one_m * one_p
    reach = (r2 >= C[R2_MIN]) and (w <= C[W_MAX]) and (w >= C[W_MIN])
    sin_c = math.sqrt(_nonneg(sin_sq))
    cos_e = _clip_unit(cos_e)
    return (th1, c1, s1, x, y, math.atan2(sin_c, cos_e), sin_c,
            C[A2] + C[RHO] * cos_e, reach, r)


@nb.njit(**_INLINE)
def in_frame1(C, c1, s1, wx, wy, wz):
    """`rpf.ik._steps.in_frame1`."""
    return c1 * wx + s1 * wy, s1 * wx - c1 * wy, C[K1] * wz


@nb.njit(**_INLINE)
def in_frame3(C, c23, s23, h, cross, K1_wz):
    """`rpf.ik._steps.in_frame3`."""
    return (c23 * h + K1_wz * s23, C[K1_K23] * cross,
            C[K23] * (s23 * h - K1_wz * c23))


@nb.njit(**_INLINE)
def branch(C, x, y, acos_c, sin_c, u, AE, a1, n1, theta2_ref, theta4_ref):
    """`rpf.ik._steps.branch` without ``near`` (the kernel defers nothing)."""
    th3 = C[GAMMA] - AE * acos_c
    v = (C[NEG_K2_RHO] * AE) * sin_c
    th2 = math.atan2(y * u - x * v, x * u + y * v)
    if C[ELBOW_FREE] != 0.0 and x * x + y * y < C[ELBOW_SING2]:
        th2 = theta2_ref
    t23 = th2 + C[K2] * th3
    c23, s23 = math.cos(t23), math.sin(t23)
    mx, my, mz = in_frame3(C, c23, s23, a1[0], a1[1], a1[2])
    if C[K6] < 0:
        mx, my, mz = -mx, -my, -mz
    nx, ny, nz = in_frame3(C, c23, s23, n1[0], n1[1], n1[2])
    hyp = hypot(mx, my)
    sing = hyp < C[WRIST_TOL]
    cos5 = C[NEG_K4K5] * mz
    th4 = math.atan2(C[K5] * my, C[K5] * mx)
    th5 = math.atan2(hyp, cos5)
    if sing:
        th4 = theta4_ref
        th5 = 0.0 if cos5 >= 0.0 else C[PI]
    c4, s4, c5, s5 = math.cos(th4), math.sin(th4), math.cos(th5), math.sin(th5)
    c6 = (nx * c4 + ny * s4) * c5 + (C[K4] * nz) * s5
    s6 = C[K4K5] * (s4 * nx - c4 * ny)
    th6 = math.atan2(s6, c6)
    w_pos = (C[K5K6] * c6 > 0.0) or ((c6 == 0.0) and (C[K5] * s6 > 0.0))
    check = (C[RHO] * sin_c < C[CHECK_M]) or (abs(c6) < C[LABEL_CHECK])
    return th2, th3, th4, th5, th6, sing, w_pos, check


@nb.njit(**_INLINE)
def _q(C, j, theta):
    """Joint j's value in (-pi, pi] of D-H angle theta (``_q_from_theta``)."""
    v = (theta - C[OFFSET + j]) * C[SIGN + j]
    # np.floor stays a float (math.floor would round-trip through int64)
    return v + C[TWO_PI] * np.floor((C[PI] - v) * C[INV_TWO_PI])


@nb.njit(**_OPTS)
def _put(C, q, j, k, q1, th2, th3, th4, th5, th6):
    """Rows j and k of q <- a solution and its flip twin (theta4 + pi, -theta5,
    theta6 + pi, `_steps.twin`), which shares q1 (given), q2 and q3."""
    q2, q3 = _q(C, 1, th2), _q(C, 2, th3)
    q[j, 0] = q[k, 0] = q1
    q[j, 1] = q[k, 1] = q2
    q[j, 2] = q[k, 2] = q3
    q[j, 3], q[k, 3] = _q(C, 3, th4), _q(C, 3, th4 + C[PI])
    q[j, 4], q[k, 4] = _q(C, 4, th5), _q(C, 4, -th5)
    q[j, 5], q[k, 5] = _q(C, 5, th6), _q(C, 5, th6 + C[PI])


@nb.njit(**_OPTS)
def _pose(C, T, refs, q, valid, sing):
    """`_theta_rows` and the q conversion of one pose T (4, 4) in frame 0.

    Returns True when a label of a valid row is near its tie (`_settle`).
    """
    n = (T[0, 0], T[1, 0], T[2, 0])
    a = (T[0, 2], T[1, 2], T[2, 2])
    px, py, pz = wrist_centre(C, n, a, (T[0, 3], T[1, 3], T[2, 3]))
    for i in range(8):
        valid[i] = sing[i] = False
    check = False
    for row in (0, 2):
        A = 1.0 if row == 0 else -1.0
        th1, c1, s1, x, y, acos_c, sin_c, u, reach, r = arm(
            C, px, py, pz, A, refs[0])
        if not reach:
            for i in (row, row + 1, row + 4, row + 5):
                for j in range(6):
                    q[i, j] = np.nan
            continue
        q1 = _q(C, 0, th1)
        check = check or r < C[CHECK_M]
        a_1 = in_frame1(C, c1, s1, a[0], a[1], a[2])
        n_1 = in_frame1(C, c1, s1, n[0], n[1], n[2])
        for i in (row, row + 1):
            AE = A if i == row else -A
            th2, th3, th4, th5, th6, sg, w_pos, chk = branch(
                C, x, y, acos_c, sin_c, u, AE, a_1, n_1, refs[1], refs[2])
            check = check or chk
            j, k = (i, i + 4) if w_pos else (i + 4, i)
            _put(C, q, j, k, q1, th2, th3, th4, th5, th6)
            valid[i] = valid[i + 4] = True
            sing[i] = sing[i + 4] = sg
    return check


@nb.njit(**_OPTS)
def _frame0(C, T, out):
    """out <- base^-1 @ T @ tool^-1 of the inverses in C (each a 4 x 4 product
    with its sums in index order; an identity base or tool is skipped)."""
    for r in range(4):
        for c in range(4):
            out[r, c] = T[r, c]
    if C[HAS_BASE] != 0.0:
        for c in range(4):
            t0, t1, t2, t3 = out[0, c], out[1, c], out[2, c], out[3, c]
            for r in range(4):
                m = BASE_INV + 4 * r
                out[r, c] = C[m] * t0 + C[m + 1] * t1 + C[m + 2] * t2 + C[m + 3] * t3
    if C[HAS_TOOL] != 0.0:
        for r in range(4):
            t0, t1, t2, t3 = out[r, 0], out[r, 1], out[r, 2], out[r, 3]
            for c in range(4):
                m = TOOL_INV + c
                out[r, c] = (t0 * C[m] + t1 * C[m + 4] + t2 * C[m + 8]
                             + t3 * C[m + 12])


@nb.njit(**_OPTS)
def _pose_ok(C, T) -> bool:
    """`_pose_rows` of `rpf.ik._closed`: T is clearly a pose that
    `rpf.transforms.repair_pose` keeps as it is (errors below half its
    ``ROTATION_EXACT_TOL``, translation finite)."""
    r0, r1, r2, p0 = T[0, 0], T[0, 1], T[0, 2], T[0, 3]
    r3, r4, r5, p1 = T[1, 0], T[1, 1], T[1, 2], T[1, 3]
    r6, r7, r8, p2 = T[2, 0], T[2, 1], T[2, 2], T[2, 3]
    det = (r0 * (r4 * r8 - r5 * r7) - r1 * (r3 * r8 - r5 * r6)
           + r2 * (r3 * r7 - r4 * r6))
    err = (abs(det - 1.0) + abs(r0 * r0 + r3 * r3 + r6 * r6 - 1.0)
           + abs(r1 * r1 + r4 * r4 + r7 * r7 - 1.0)
           + abs(r2 * r2 + r5 * r5 + r8 * r8 - 1.0) + abs(r0 * r1 + r3 * r4 + r6 * r7)
           + abs(r0 * r2 + r3 * r5 + r6 * r8) + abs(r1 * r2 + r4 * r5 + r7 * r8)
           + abs(T[3, 0]) + abs(T[3, 1]) + abs(T[3, 2]) + abs(T[3, 3] - 1.0))
    return err <= C[POSE_TOL] and abs(p0) + abs(p1) + abs(p2) < np.inf


# The two entry points compile on their first call (the front ends below always
# pass C-contiguous float64 arrays, so each compiles once, then comes from the
# cache): a first solve_batch compiles only solve_many, a first solve only adds
# solve_one, each well under the 2 s of a whole module compiled at import.


@nb.njit(**_OPTS)
def solve_many(C, T, refs, q, valid, sing, flags):
    """All eight branches of N poses T (N, 4, 4) of the robot's end frame.

    ``refs`` (N, 3) or (1, 3): theta1, theta2, theta4 references; outputs
    q (N, 8, 6), valid, sing (N, 8) and flags (N,) are filled in place: bit 0
    of a flag when a label is near its tie (`_settle`), bit 1 when the pose is
    not clearly exact (`rpf.transforms.repair_pose` decides).
    """
    T06 = np.empty((4, 4))
    one = refs.shape[0] == 1
    for k in range(T.shape[0]):
        _frame0(C, T[k], T06)
        ref = refs[0] if one else refs[k]
        check = _pose(C, T06, ref, q[k], valid[k], sing[k])
        flags[k] = (0 if _pose_ok(C, T[k]) else 2) + (1 if check else 0)


@nb.njit(**_OPTS)
def solve_one(C, T, q):
    """One pose T (4, 4) into q (8, 6), references from C; returns -1 when T is
    not clearly a pose (nothing computed), else ``check + 2 valid_mask + 512
    sing_mask`` (bit i of a mask is row i)."""
    if not _pose_ok(C, T):
        return -1
    T06 = np.empty((4, 4))
    _frame0(C, T, T06)
    valid = np.empty(8, dtype=np.bool_)
    sing = np.empty(8, dtype=np.bool_)
    out = 1 if _pose(C, T06, C[REFS:SIZE], q, valid, sing) else 0
    for i in range(8):
        if valid[i]:
            out += 2 << i
        if sing[i]:
            out += 512 << i
    return out


# --- Python front ends (called by rpf.ik._closed.solve / solve_batch) ---------------
_FLOAT = np.dtype(np.float64)
_CONSTS: dict[int, tuple] = {}  # id(P) -> (P, C, default refs (1, 3))
_MAX_CACHED = 512
_MASKS = [[bool(m >> i & 1) for i in range(8)] for m in range(256)]


_COMPILE_ERRORS = (nb.core.errors.NumbaError, TypeError)


def _give_up(exc) -> None:
    """Warn once and turn this kernel off for the process (numpy kernels run)."""
    import warnings

    from rpf import _jit

    _jit._LOADED[__name__] = None
    warnings.warn(f"compiling {__name__} with numba failed ({type(exc).__name__}: "
                  f"{exc}); rpf uses its numpy kernels", _jit.JITFallbackWarning,
                  stacklevel=4)
    return None


def _consts(P) -> tuple:
    entry = _CONSTS.get(id(P))
    if entry is None or entry[0] is not P:
        if len(_CONSTS) >= _MAX_CACHED:  # robots come and go: stay bounded
            _CONSTS.clear()
        C = pack(P)
        entry = _CONSTS[id(P)] = (P, C, C[None, REFS:SIZE].copy())
    return entry


def one(P, T, refs):
    """``(q, valid, sing)`` of `solve` for one pose, or None.

    None when T is not a float64 (4, 4) array that is clearly a pose: the caller
    then checks it and runs the float kernel, which gives the same rows.
    ``refs``: the (theta1, theta2, theta4) references of `_refs`.
    """
    # dtype equality, not only identity: arrays that travelled by pickle (Dask
    # workers, multiprocessing) carry an equal but distinct float64 dtype object
    if (type(T) is not np.ndarray or (T.dtype is not _FLOAT and T.dtype != _FLOAT)
            or T.shape != (4, 4)):
        return None
    if not T.flags.carray:  # C-ordered, aligned and writeable
        T = np.array(T)  # one compiled signature: C-ordered, writeable
    C = _consts(P)[1]
    if not (refs[0] is P.offset1 and refs[1] is P.offset2 and refs[2] is P.offset4):
        C = C.copy()
        C[REFS:SIZE] = refs
    q = np.empty((8, 6))
    try:
        code = solve_one(C, T, q)
    except _COMPILE_ERRORS as exc:  # compiled on the first call: fall back
        return _give_up(exc)
    if code < 0:
        return None
    valid, sing = _MASKS[code >> 1 & 255], _MASKS[code >> 9 & 255]
    if code & 1:
        from rpf.ik._closed import _settle

        return _settle(P, q, valid, sing)
    return q, valid, sing


def batch(P, T, refs):
    """``(T, q, valid, sing)`` of `solve_batch` for poses T (N, 4, 4), or None.

    None when T is not a float64 (N, 4, 4) array (the caller's checks and numpy
    kernel take over). ``refs``: `_refs` for (N,). Poses that are not clearly
    exact go to `rpf.transforms.repair_pose`, which raises, repairs them (with
    a warning; they are solved again) or accepts them; the returned T holds
    the repaired poses.
    """
    if (type(T) is not np.ndarray or (T.dtype is not _FLOAT and T.dtype != _FLOAT)
            or T.ndim != 3 or T.shape[1:] != (4, 4)):
        return None
    _, C, default = _consts(P)
    if not T.flags.carray:  # C-ordered, aligned and writeable
        T = np.array(T)  # one compiled signature: C-ordered, writeable
    N = T.shape[0]
    if refs[0] is P.offset1 and refs[1] is P.offset2 and refs[2] is P.offset4:
        r = default
    else:
        r = np.empty((N, 3))
        for j in range(3):
            r[:, j] = refs[j]
    q = np.empty((N, 8, 6))
    valid = np.empty((N, 8), dtype=bool)
    sing = np.empty((N, 8), dtype=bool)
    flags = np.empty(N, dtype=np.int8)
    try:
        solve_many(C, T, r, q, valid, sing, flags)
    except _COMPILE_ERRORS as exc:  # compiled on the first call: fall back
        return _give_up(exc)
    if N and flags.max() > 0:
        if flags.max() > 1:
            bad = np.flatnonzero(flags > 1)
            fixed = np.ascontiguousarray(tf.repair_pose(T[bad], "T"))
            sub = [np.empty((len(bad),) + a.shape[1:], a.dtype)
                   for a in (q, valid, sing, flags)]
            solve_many(C, fixed, r if r is default else r[bad], *sub)
            q[bad], valid[bad], sing[bad], flags[bad] = sub
            flags[bad] &= 1
            T = T.copy()
            T[bad] = fixed
        from rpf.ik._closed import _settle

        for i in np.flatnonzero(flags & 1).tolist():
            q[i], valid[i], sing[i] = _settle(P, q[i], valid[i], sing[i])
    return T, q, valid, sing
