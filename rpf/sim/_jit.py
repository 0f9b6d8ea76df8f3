"""numba kernels of the closed-loop right-hand side (loaded by `rpf._jit.kernels`).

The same equations as `rpf.sim.closed_loop._Plant` (its docstrings cite them),
with the per-step work, spline evaluation, voltage law, current limiter and the
n x n solve, in one compiled call; Pinocchio's ``crba`` and ``nonLinearEffects``
stay outside (the caller passes M and h). ``S`` holds the per-joint constants in
the rows of `ROWS`; ``G`` the matrices Gamma, Gamma^T J_m Gamma, Gamma^T B_m Gamma.
"""

from __future__ import annotations

import numba as nb
import numpy as np

ROWS: tuple[str, ...] = (
    "R", "L", "kt", "kb", "Jm", "Bm", "vmax", "imax", "kp", "ki", "kd", "pf",
    "J_ff", "sgn", "lim_gain", "kp_safe",
)
"""Rows of the constant array ``S`` (n columns each), names of `_Plant` fields."""
(_R, _L, _KT, _KB, _JM, _BM, _VMAX, _IMAX, _KP, _KI, _KD, _PF, _JFF, _SGN, _LIM,
 _KPS) = range(len(ROWS))
FF_NONE, FF_MOTOR, FF_GIVEN = 0, 1, 2
"""Feed-forward modes: none, the motor-model voltage, a voltage the caller gives."""

_OPTS = {"cache": True, "nogil": True, "error_model": "numpy"}
_INLINE = dict(_OPTS, inline="always")  # measured: compiles 10 % faster here
_C1 = nb.float64[::1]
_A1 = nb.float64[:]
_A2 = nb.float64[:, :]
_C2 = nb.float64[:, ::1]
_C3 = nb.float64[:, :, ::1]


@nb.njit(**_INLINE)
def _reference(t, coef, knots, points, out):
    """q_ref, qd_ref, qdd_ref, jerk_ref at t into the rows of out (4, n)."""
    n = points.shape[1]
    last = knots.shape[0] - 1
    if t < knots[0] or t > knots[last]:
        row = 0 if t < knots[0] else last
        for j in range(n):
            out[0, j] = points[row, j]
            out[1, j] = out[2, j] = out[3, j] = 0.0
        return
    k = 0  # the cubic of bisect_right(knots, t) - 1, at most the last one
    while k < last - 1 and knots[k + 1] <= t:
        k += 1
    h = t - knots[k]
    for j in range(n):
        c3, c2, c1, c0 = coef[0, k, j], coef[1, k, j], coef[2, k, j], coef[3, k, j]
        out[0, j] = ((c3 * h + c2) * h + c1) * h + c0
        out[1, j] = (3.0 * c3 * h + 2.0 * c2) * h + c1
        out[2, j] = 6.0 * c3 * h + 2.0 * c2
        out[3, j] = 6.0 * c3


@nb.njit(**_OPTS)
def _matvec(A, x, out):
    """out = A @ x."""
    n = x.shape[0]
    for r in range(n):
        s = 0.0
        for c in range(n):
            s += A[r, c] * x[c]
        out[r] = s


@nb.njit(**_INLINE)
def _clip(v, lo, hi):
    # np.minimum(np.maximum(v, lo), hi) for numbers that are not NaN
    v = v if v >= lo else lo
    return v if v <= hi else hi


@nb.njit(**_INLINE)
def _voltage(x, ref, ffv, mode, S, G, out):
    """Applied V, commanded V and error e into the rows of out (3, n)."""
    n = ffv.shape[0]
    # `_Plant.motor_voltage` of the reference (used in mode FF_MOTOR)
    w, wd, wdd, emf = np.empty(n), np.empty(n), np.empty(n), np.empty(n)
    _matvec(G[0], ref[1], w)
    _matvec(G[0], ref[2], wd)
    _matvec(G[0], ref[3], wdd)
    for j in range(n):
        e = ref[0, j] - x[j]
        v_cmd = S[_SGN, j] * (S[_KP, j] * e + S[_KI, j] * x[3 * n + j]
                              + S[_KD, j] * x[4 * n + j])
        if mode == FF_MOTOR:
            i_ff = (S[_JFF, j] * wd[j] + S[_BM, j] * w[j]) / S[_KT, j]
            di_ff = (S[_JFF, j] * wdd[j] + S[_BM, j] * wd[j]) / S[_KT, j]
            v_cmd = v_cmd + (S[_KB, j] * w[j] + S[_R, j] * i_ff + S[_L, j] * di_ff)
        elif mode == FF_GIVEN:
            v_cmd = v_cmd + ffv[j]
        out[1, j] = v_cmd
        out[2, j] = e
    _matvec(G[0], x[n:2 * n], emf)
    for j in range(n):
        vmax, imax, i = S[_VMAX, j], S[_IMAX, j], x[2 * n + j]
        v = _clip(out[1, j], -vmax, vmax)
        emf_j = S[_KB, j] * emf[j]
        hi = S[_R, j] * imax + emf_j + S[_LIM, j] * (imax - i)
        lo = -S[_R, j] * imax + emf_j - S[_LIM, j] * (imax + i)
        out[0, j] = _clip(_clip(v, lo, hi), -vmax, vmax)


@nb.njit(**_INLINE)
def _solve(A, x):
    """x <- A^-1 x by Gaussian elimination with partial pivoting (A overwritten)."""
    n = x.shape[0]
    for c in range(n):
        p = c
        for r in range(c + 1, n):
            if abs(A[r, c]) > abs(A[p, c]):
                p = r
        if p != c:
            for k in range(n):
                A[c, k], A[p, k] = A[p, k], A[c, k]
            x[c], x[p] = x[p], x[c]
        for r in range(c + 1, n):
            f = A[r, c] / A[c, c]
            for k in range(c, n):
                A[r, k] -= f * A[c, k]
            x[r] -= f * x[c]
    for c in range(n - 1, -1, -1):
        s = x[c]
        for k in range(c + 1, n):
            s -= A[c, k] * x[k]
        x[c] = s / A[c, c]


@nb.njit(nb.float64[::1](nb.float64, _A1, _A2, _A1, _C1, nb.int64, _C2, _C3, _C3,
                         _C1, _C2), **_OPTS)
def rhs(t, x, M, h, ffv, mode, S, G, coef, knots, points):
    """The state derivative of `_Plant.rhs` (M = crba(q), h = nle(q, qd))."""
    n = h.shape[0]
    ref = np.empty((4, n))
    _reference(t, coef, knots, points, ref)
    vve = np.empty((3, n))
    _voltage(x, ref, ffv, mode, S, G, vve)
    qd, i, y = x[n:2 * n], x[2 * n:3 * n], x[4 * n:5 * n]
    w, bq, ki = np.empty(n), np.empty(n), np.empty(n)
    _matvec(G[0], qd, w)
    _matvec(G[2], qd, bq)
    A = np.empty((n, n))
    for r in range(n):
        ki[r] = S[_KT, r] * i[r]
        for c in range(n):
            A[r, c] = M[r, c] + G[1, r, c]
    qdd = np.empty(n)  # tau = Gamma^T (kt i) - B_hat qd - h, then A^-1 tau
    for r in range(n):
        s = 0.0
        for c in range(n):
            s += G[0, c, r] * ki[c]
        qdd[r] = s - bq[r] - h[r]
    _solve(A, qdd)
    out = np.empty(5 * n + 4)
    p_in = p_cu = p_fr = p_mis = 0.0
    for j in range(n):
        v = vve[0, j]
        out[j] = qd[j]
        out[n + j] = qdd[j]
        out[2 * n + j] = (v - S[_R, j] * i[j] - S[_KB, j] * w[j]) / S[_L, j]
        # back-calculation anti-windup; derivative filter (zero for PI loops)
        out[3 * n + j] = vve[2, j] + S[_SGN, j] * (v - vve[1, j]) / S[_KPS, j]
        out[4 * n + j] = S[_PF, j] * (ref[1, j] - qd[j] - y[j])
        p_in += v * i[j]
        p_cu += S[_R, j] * (i[j] * i[j])
        p_fr += w[j] * (S[_BM, j] * w[j])
        p_mis += ((S[_KB, j] - S[_KT, j]) * i[j]) * w[j]
    out[5 * n], out[5 * n + 1], out[5 * n + 2], out[5 * n + 3] = (p_in, p_cu, p_fr,
                                                                  p_mis)
    return out
