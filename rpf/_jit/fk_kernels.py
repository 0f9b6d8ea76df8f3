"""numba kernels of the D-H forward kinematics (loaded by `rpf._jit.kernels`).

Each joint multiplies the running pose by the standard D-H matrix ``A_i =
Rz(theta) Tz(d) Tx(a) Rx(alpha)`` written out entry by entry; the sums keep the
order of the matrix product ``T @ A_i``. The pose's last row stays (0, 0, 0, 1):
the front end uses these kernels only for a base whose last row is exactly that.
The constants ``C`` are packed in one flat array: the base (16, row-major), the
tool (16), then per joint ``a, d, cos alpha, sin alpha, joint_sign,
theta_offset``.
"""

from __future__ import annotations

import numba as nb
import numpy as np

_OPTS = {"cache": True, "nogil": True, "error_model": "numpy"}
_J0 = 32  # offset of the joint constants in C
_C1 = nb.float64[::1]
_A1 = nb.float64[:]
_A2 = nb.float64[:, :]
_C2 = nb.float64[:, ::1]
_C3 = nb.float64[:, :, ::1]
_C4 = nb.float64[:, :, :, ::1]


@nb.njit(**_OPTS)
def _chain(C, q, out, frames):
    """Pose of the end frame of one q into out (4, 4); frames (n + 1, 4, 4)
    receives every D-H frame when it has n + 1 entries (else it is ignored)."""
    n = (C.shape[0] - _J0) // 6
    keep = frames.shape[0] == n + 1
    r00, r01, r02, r03 = C[0], C[1], C[2], C[3]
    r10, r11, r12, r13 = C[4], C[5], C[6], C[7]
    r20, r21, r22, r23 = C[8], C[9], C[10], C[11]
    for i in range(n + 1):
        if keep:
            F = frames[i]
            F[0, 0], F[0, 1], F[0, 2], F[0, 3] = r00, r01, r02, r03
            F[1, 0], F[1, 1], F[1, 2], F[1, 3] = r10, r11, r12, r13
            F[2, 0], F[2, 1], F[2, 2], F[2, 3] = r20, r21, r22, r23
            F[3, 0], F[3, 1], F[3, 2], F[3, 3] = 0.0, 0.0, 0.0, 1.0
        if i == n:
            break
        j = _J0 + 6 * i
        a, d, ca, sa = C[j], C[j + 1], C[j + 2], C[j + 3]
        theta = C[j + 4] * q[i] + C[j + 5]
        ct, st = np.cos(theta), np.sin(theta)
        m01, m02, m11, m12 = -st * ca, st * sa, ct * ca, -ct * sa
        m03, m13 = a * ct, a * st
        r00, r01, r02, r03 = (r00 * ct + r01 * st, r00 * m01 + r01 * m11 + r02 * sa,
                              r00 * m02 + r01 * m12 + r02 * ca,
                              r00 * m03 + r01 * m13 + r02 * d + r03)
        r10, r11, r12, r13 = (r10 * ct + r11 * st, r10 * m01 + r11 * m11 + r12 * sa,
                              r10 * m02 + r11 * m12 + r12 * ca,
                              r10 * m03 + r11 * m13 + r12 * d + r13)
        r20, r21, r22, r23 = (r20 * ct + r21 * st, r20 * m01 + r21 * m11 + r22 * sa,
                              r20 * m02 + r21 * m12 + r22 * ca,
                              r20 * m03 + r21 * m13 + r22 * d + r23)
    rows = ((r00, r01, r02, r03), (r10, r11, r12, r13), (r20, r21, r22, r23))
    for r in range(3):
        t0, t1, t2, t3 = rows[r]
        for c in range(4):
            out[r, c] = (t0 * C[16 + c] + t1 * C[20 + c] + t2 * C[24 + c]
                         + t3 * C[28 + c])
    for c in range(4):
        out[3, c] = C[28 + c]


@nb.njit(nb.boolean(_C1, _A1, _C2), **_OPTS)
def fk_one(C, q, out):
    """End-frame pose of one q (n,) into out (4, 4); False if q is not finite."""
    for i in range(q.shape[0]):
        if not np.isfinite(q[i]):
            return False
    _chain(C, q, out, np.empty((0, 4, 4)))
    return True


@nb.njit(nb.boolean(_C1, _A2, _C3, _C4), **_OPTS)
def fk_many(C, Q, out, frames):
    """End-frame poses of Q (N, n) into out (N, 4, 4), and the D-H frames into
    frames (N, n + 1, 4, 4) unless it is empty; False if Q is not finite."""
    for k in range(Q.shape[0]):
        for i in range(Q.shape[1]):
            if not np.isfinite(Q[k, i]):
                return False
    keep = frames.shape[0] > 0
    none = np.empty((0, 4, 4))
    for k in range(Q.shape[0]):
        _chain(C, Q[k], out[k], frames[k] if keep else none)
    return True
