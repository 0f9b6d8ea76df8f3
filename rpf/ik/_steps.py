"""The analytic steps of the closed-form UKMS IK (thesis Section 2.4).

Each step is one pure function written once for two kinds of operands: Python
floats with `math` (``MATH``, the single-pose path of `solve`, free of numpy's
per-call overhead) and numpy arrays of N poses (``NUMPY``, `solve_batch`).
Arithmetic operators work on both; the ``ops`` argument supplies the rest.
Every step keeps the operation order of its equation, and the only functions
are square roots and the arctangent of `rpf.ik._atan2` (IEEE operations), so
both paths, and the numba kernel `rpf.ik._jit` that mirrors them, evaluate the
same floating-point expressions to the same bits; only ``cos`` and ``sin`` of a
degenerate joint's reference angle come from `math` or numpy.
"""

from __future__ import annotations

import math
from functools import partial
from typing import Any, NamedTuple

import numpy as np

from rpf.ik._atan2 import atan2_array, atan2_float
from rpf.ik._types import (
    ELBOW_NEAR_TOL,
    LABEL_CHECK_REL,
    WRIST_NEAR_TOL,
    WRIST_SINGULAR_TOL,
)

_ELBOW_NEAR_SQ = ELBOW_NEAR_TOL * ELBOW_NEAR_TOL
_SHOULDER_EDGE = -4.0  # r^2 within 4 slacks of 0 (r2_min <= 0) counts as an edge
_WRIST_NEAR_LOW = 0.5 * WRIST_SINGULAR_TOL  # below it both kernels surely agree


class Ops(NamedTuple):
    """Elementwise functions for one kind of operand (floats or arrays)."""

    sqrt: Any
    atan2: Any
    cos: Any
    sin: Any
    nonneg: Any  # max(x, 0) (x is never NaN or -0.0 here)
    clip_unit: Any  # x clipped to [-1, 1]
    where: Any  # where(condition, if_true, if_false)
    any: Any  # is any element true
    unit: Any  # (cos, sin) of atan2(Y, X) from X and Y: `_unit_math`
    recip: Any  # 1 / h where h > 0, else 0 (h >= 0)


_UNIT_MIN = 1e-150
"""Below this norm of (X, Y) their squares lose digits (or underflow): see
`_unit_math`."""


def _pick(condition, if_true, if_false):
    """``np.where`` for one Python bool."""
    return if_true if condition else if_false


def _unit_math(X, Y, n2):
    """``(cos, sin)`` of ``atan2(Y, X)``, as ``(X, Y) / sqrt(n2)``.

    ``n2``: the squared norm of (X, Y), from a formula the caller shares between
    branches; its square root's reciprocal multiplies (IEEE operations only, so
    Python floats, numpy and numba give the same bits; every norm of the
    kernels is such a square root, none a ``hypot``, whose last bit differs
    between libraries). A norm below `_UNIT_MIN` gives (1, 0): it happens only
    for (X, Y) of a branch out of reach or at a degenerate shoulder or elbow,
    whose angle is replaced by its reference (`arm`, `branch`).
    """
    n = math.sqrt(n2)
    if n > _UNIT_MIN:
        inv = 1.0 / n
        return X * inv, Y * inv
    return 1.0, 0.0


def _unit_numpy(X, Y, n2):
    """`_unit_math` on arrays."""
    n = np.sqrt(n2)
    ok = n > _UNIT_MIN
    with np.errstate(divide="ignore", invalid="ignore"):
        inv = 1.0 / n
    if ok.all():
        return X * inv, Y * inv
    return np.where(ok, X * inv, 1.0), np.where(ok, Y * inv, 0.0)


def _recip_numpy(h):
    with np.errstate(divide="ignore"):
        return np.where(h > 0.0, 1.0 / h, 0.0)


MATH = Ops(
    math.sqrt, atan2_float, math.cos, math.sin,
    partial(max, 0.0), lambda x: min(max(x, -1.0), 1.0), _pick, bool, _unit_math,
    lambda h: 1.0 / h if h > 0.0 else 0.0,
)
NUMPY = Ops(
    np.sqrt, atan2_array, np.cos, np.sin,
    lambda x: np.maximum(x, 0.0), lambda x: np.minimum(np.maximum(x, -1.0), 1.0),
    np.where, np.any, _unit_numpy, _recip_numpy,
)


def wrist_centre(P, n, a, p):
    """Wrist centre in frame 0 from the flange's n, a and p components.

    Notes
    -----
    Thesis Eq. 9 in its general form ``p_w = p - a6 n - K6 d6 a`` (the printed
    ``p - (d6 a + a6 n)`` holds for K6 = +1 only).
    """
    a6, k = P.a6, P.K6_d6
    return (p[0] - a6 * n[0] - k * a[0], p[1] - a6 * n[1] - k * a[1],
            p[2] - a6 * n[2] - k * a[2])


def arm(P, px, py, pz, A, theta1_ref, ops):
    """Joint 1 and the elbow terms of arm branch ``A``.

    Returns ``(theta1, c1, s1, x, y, acos C, C, sqrt(1 - C^2), a2 + rho C,
    n2, reachable, r, edge)`` (``n2``: the squared norm of `branch`'s atan2
    arguments of theta2); ``edge`` is True near the elbow boundary
    (``|1 - C^2| < ELBOW_NEAR_TOL^2``, C before clipping), within a few slacks
    of the joint-1 cylinder or within ``SHOULDER_NEAR_REL * L`` of the joint-1
    axis, where `solve_batch` defers to the scalar kernel.

    Notes
    -----
    Joint 1, Eqs. 10-19 with general K1: the wrist lies at ``K1 (s1 px - c1 py) =
    D`` and ``c1 px + s1 py = -A r`` with ``D = d2 + K2 d3``, ``r^2 = px^2 + py^2
    - D^2`` (computed as ``(rxy - |D|)(rxy + |D|)``, rxy = sqrt(px^2 + py^2)), so
    ``theta1 = atan2(-A r py + K1 D px, -A r px - K1 D py)`` (the printed
    Eq. 19 holds for K1 = -1 only); its cosine and sine are those two arguments
    over their norm (no ``cos`` or ``sin`` call). Degenerate shoulder: when the
    wrist centre lies within ``SHOULDER_SINGULAR_REL * L`` of the joint-1 axis (possible
    only for ``D`` that small), theta1 is free and takes ``theta1_ref``, as
    theta4 does at a degenerate wrist. ``r^2 < P.r2_min`` (the wrist centre
    more than ``REACH_TOL_REL * L`` inside the cylinder) is out of reach.
    Elbow, Eqs. 33-41: the wrist in the x1 y1 plane is at ``x = c1 px + s1 py -
    a1``, ``y = K1 (pz - d1)``, at distance ``w = sqrt(x^2 + y^2)`` from joint 2; the
    law of cosines gives ``C = (w^2 - a2^2 - rho^2) / (2 a2 rho)``, rho =
    sqrt(a3^2 + d4^2). A w more than ``REACH_TOL_REL * L`` outside the annulus
    ``[|a2 - rho|, |a2 + rho|]`` is out of reach. The elbow angle is
    ``atan2(sqrt((1 - C)(1 + C)), C)`` with ``1 - C = (|a2 + rho| - w)(|a2 + rho|
    + w) / (2 a2 rho)`` and ``1 + C = (w - |a2 - rho|)(w + |a2 - rho|) / (2 a2
    rho)``: products of length differences, exact to round-off of w at the
    boundary, where ``acos(C)`` would lose half the digits (a product < 0,
    within the slack, counts as 0).
    """
    rxy2 = px * px + py * py
    rxy = ops.sqrt(rxy2)
    r2 = (rxy - P.absD) * (rxy + P.absD)  # rxy^2 - D^2 without cancellation
    r = ops.sqrt(ops.nonneg(r2))
    Ar = r * A
    X1, Y1 = -Ar * px - P.K1D * py, -Ar * py + P.K1D * px
    th1 = ops.atan2(Y1, X1)
    # |(X1, Y1)|^2 = (r^2 + D^2) rxy^2, the same for both arm branches
    c1, s1 = ops.unit(X1, Y1, (r * r + P.D2) * rxy2)
    x = -Ar - P.a1  # c1 px + s1 py - a1, as c1 px + s1 py = -A r
    if P.shoulder_free:
        free = rxy2 < P.shoulder_sing2
        if ops.any(free):
            th1 = ops.where(free, theta1_ref, th1)
            c1, s1 = ops.where(free, ops.cos(theta1_ref), c1), ops.where(
                free, ops.sin(theta1_ref), s1)
            x = ops.where(free, c1 * px + s1 * py - P.a1, x)
    y = P.K1 * (pz - P.d1)
    w2 = x * x + y * y
    C = (w2 - P.a2_sq - P.rho_sq) * P.inv_two_a2_rho
    # 1 - C and 1 + C from the distance w of the wrist centre from joint 2, as
    # products of length differences: no cancellation at the elbow boundary
    w = ops.sqrt(w2)
    one_m = (P.w_sum - w) * (P.w_sum + w) * P.inv_two_a2_rho
    one_p = (w - P.w_dif) * (w + P.w_dif) * P.inv_two_a2_rho
    sin_sq = one_m * one_p
    reach = (r2 >= P.r2_min) & (w <= P.w_max) & (w >= P.w_min)
    edge = ((abs(sin_sq) < _ELBOW_NEAR_SQ) | (r2 < _SHOULDER_EDGE * P.r2_min)
            | (rxy2 < P.shoulder_near2))
    sin_c = ops.sqrt(ops.nonneg(sin_sq))
    C = ops.clip_unit(C)
    u, v_abs = P.a2 + P.rho * C, P.rho * sin_c
    # |(x u + y v, y u - x v)|^2 = w^2 (u^2 + v^2), the same for both elbows
    return (th1, c1, s1, x, y, ops.atan2(sin_c, C), C, sin_c, u,
            w2 * (u * u + v_abs * v_abs), reach, r, edge)


def in_frame1(P, c1, s1, w):
    """Components of a world vector w in frame 1, as `in_frame3` takes them.

    Returns ``(c1 wx + s1 wy, s1 wx - c1 wy, K1 wz)``: the x1 component, K1
    times the z1 component and the y1 component (``x1 = (c1, s1, 0)``,
    ``y1 = (0, 0, K1)``, ``z1 = K1 (s1, -c1, 0)`` for alpha1 = K1 pi / 2).
    """
    wx, wy, wz = w
    return c1 * wx + s1 * wy, s1 * wx - c1 * wy, P.K1 * wz


def in_frame3(P, c23, s23, h, cross, K1_wz):
    """Components in frame 3 of a world vector from its `in_frame1` parts."""
    return (c23 * h + K1_wz * s23, P.K1_k23 * cross,
            P.k23 * (s23 * h - K1_wz * c23))


def branch(P, x, y, acos_c, cos_c, sin_c, u, n2, AE, a1, n1, refs, ops):
    """Joints 2 to 6 of one (A, E) branch.

    ``x .. u`` come from `arm`; ``a1`` and ``n1`` are the `in_frame1` parts of
    the approach and normal vectors. Returns
    ``(theta2, theta3, theta4, theta5, theta6, singular, W = +1, check, near)``:
    ``check`` is True when a label of this branch is within `LABEL_CHECK_REL`
    of its tie (the kernel then re-evaluates the labels), ``near`` when the
    wrist is near-degenerate (``WRIST_SINGULAR_TOL / 2 <= |sin theta5| <
    WRIST_NEAR_TOL``, `solve_batch` defers to the scalar kernel).

    Notes
    -----
    Joint 3 (Eqs. 33-41): ``theta3 = gamma - A E acos(C)`` (``acos_c`` of `arm`),
    gamma = atan2(K3 d4, a3), so that ``E = A sign(K3 d4 c3 - a3 s3)`` (Eq. 7).
    Joint 2 (Eqs. 20-32): the planar rotation taking ``(u, v) = (a2 + rho C,
    -K2 A E rho sqrt(1 - C^2))`` onto (x, y); when the wrist centre lies within
    ``SHOULDER_SINGULAR_REL * L`` of the joint-2 axis (folded elbow of an arm
    with ``|a2| = rho``, e.g. the Staubli TX90) theta2 is free and takes
    ``refs[0]``. Wrist (Eqs. 42-64, general signs: errata of Eqs. 45-46 and
    53-54): the approach vector ``m = K6 R03^T a`` gives ``theta4 = atan2(K5 m_y,
    K5 m_x)`` and ``theta5 = atan2(|m_xy|, -K4 K5 m_z)`` (``sin theta5 >= 0``
    first). When ``|m_xy| < WRIST_SINGULAR_TOL`` theta4 takes ``refs[1]`` and
    theta5 is exactly 0 or pi. theta6 comes from n in the frame of joint 5,
    exact at a degenerate wrist. Eq. 8, ``W = sign(s . z4)`` with ``s . z4 = K5
    K6 cos theta6`` (``n . z4 = K5 sin theta6`` when that is 0), says whether
    this solution has W = +1.

    No ``cos`` or ``sin`` of a computed angle: the cosines and sines of theta2,
    theta2 + K2 theta3, theta4 and theta5 that the later steps need come from
    the atan2 arguments (over their norm, or ``m_xy / |m_xy|`` and ``(-K4 K5
    m_z, |m_xy|)`` for the unit vector m), and theta3's from ``cos gamma``,
    ``sin gamma``, ``C`` and ``sqrt(1 - C^2)``; the atan2 results are outputs
    only, so a compiled kernel can evaluate them side by side.
    """
    th3 = P.gamma - AE * acos_c
    v = (P.neg_K2_rho * AE) * sin_c
    X2, Y2 = x * u + y * v, y * u - x * v
    th2 = ops.atan2(Y2, X2)
    c2, s2 = ops.unit(X2, Y2, n2)
    if P.elbow_free:
        free = x * x + y * y < P.elbow_sing2
        if ops.any(free):
            th2 = ops.where(free, refs[0], th2)
            c2, s2 = ops.where(free, ops.cos(refs[0]), c2), ops.where(
                free, ops.sin(refs[0]), s2)
    # cos and sin of theta3 = gamma - A E acos_c, then of theta2 + K2 theta3
    c3 = P.cos_gamma * cos_c + AE * (P.sin_gamma * sin_c)
    K2_s3 = P.K2 * (P.sin_gamma * cos_c - AE * (P.cos_gamma * sin_c))
    c23, s23 = c2 * c3 - s2 * K2_s3, s2 * c3 + c2 * K2_s3
    mx, my, mz = in_frame3(P, c23, s23, *a1)
    if P.K6 < 0:
        mx, my, mz = -mx, -my, -mz
    nx, ny, nz = in_frame3(P, c23, s23, *n1)
    hyp = ops.sqrt(mx * mx + my * my)
    sing = hyp < WRIST_SINGULAR_TOL
    cos5 = P.neg_K4K5 * mz
    th4 = ops.atan2(P.K5 * my, P.K5 * mx)
    th5 = ops.atan2(hyp, cos5)
    inv = ops.recip(hyp)
    c4, s4, c5, s5 = (P.K5 * mx) * inv, (P.K5 * my) * inv, cos5, hyp
    if ops.any(sing):
        th4 = ops.where(sing, refs[1], th4)
        up = cos5 >= 0.0
        th5 = ops.where(sing, ops.where(up, 0.0, np.pi), th5)
        c4 = ops.where(sing, ops.cos(refs[1]), c4)
        s4 = ops.where(sing, ops.sin(refs[1]), s4)
        c5 = ops.where(sing, ops.where(up, 1.0, -1.0), c5)
        s5 = ops.where(sing, 0.0, s5)
    c6 = (nx * c4 + ny * s4) * c5 + (P.K4 * nz) * s5
    s6 = P.K4K5 * (s4 * nx - c4 * ny)
    th6 = ops.atan2(s6, c6)
    # & and | act on Python bools and on bool arrays alike
    w_pos = (P.K5K6 * c6 > 0.0) | ((c6 == 0.0) & (P.K5 * s6 > 0.0))
    check = (P.rho * sin_c < P.check_m) | (abs(c6) < LABEL_CHECK_REL)
    near = (hyp >= _WRIST_NEAR_LOW) & (hyp < WRIST_NEAR_TOL)
    return th2, th3, th4, th5, th6, sing, w_pos, check, near


def twin(th4, th5, th6):
    """The flip twin (theta4 + pi, -theta5, theta6 + pi): same pose, opposite W."""
    return th4 + np.pi, -th5, th6 + np.pi
