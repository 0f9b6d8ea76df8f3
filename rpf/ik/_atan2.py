"""The two-argument arctangent of rpf's closed-form IK kernels.

One algorithm in two forms, `atan2_float` for Python floats and `atan2_array`
for numpy arrays, with the same IEEE operations in the same order (no ``fma``,
no library call), so that they and the numba kernel (the atan2 loop of
`rpf.ik._jit.solve_many`, which reads the constants below from the kernel's
constant array) agree to the last bit. The C library's ``atan2`` is as
accurate, but its last bit differs between libm, numpy's SIMD loops and numba,
and its branches cost 19 ns per call on random arguments (a numba loop on the
benchmark machine); this form has none, so the kernel's loop over the twenty
atan2 of a pose vectorises (bench/bench_ik_cpp.py times the whole kernel).

Method (that of fdlibm's ``s_atan.c``, Sun Microsystems 1993, restricted to
[0, 1]): with ``num = min(|x|, |y|)`` and ``den = max(|x|, |y|)``, t = num /
den lies in [0, 1] and is reduced to s with ``|s| <= 7/16``: ``s = t`` below
7/16, ``(t - 1/2) / (1 + t/2)`` below 11/16 (plus atan(1/2)), ``(t - 1) / (t
+ 1)`` above (plus pi/4), each as one division of combinations of num and den.
``atan(s) = s - s^3 P(s^2)`` with fdlibm's degree-10 polynomial, evaluated as
its odd and even halves; then ``pi/2 - atan`` when ``|y| > |x|``, ``pi -
atan`` when x is negative (its sign bit: atan2(0, -0) = pi) and the sign of y.
The constants are fdlibm's (their source names the bit patterns); the
additions of a constant carry its low part. Measured error against CPython's
``math.atan2``: at most one unit in the last place (``tests/test_ik_atan2.py``).
Domain: finite x and y below 1e300 in magnitude (no overflow in ``2 den +
num``); NaN in, NaN out.
"""

from __future__ import annotations

import math

import numpy as np

ATAN_POLY: tuple[float, ...] = (
    3.33333333333329318027e-01, -1.99999999998764832476e-01,
    1.42857142725034663711e-01, -1.11111104054623557880e-01,
    9.09088713343650656196e-02, -7.69187620504482999495e-02,
    6.66107313738753120669e-02, -5.83357013379057348645e-02,
    4.97687799461593236017e-02, -3.65315727442169155270e-02,
    1.62858201153657823623e-02,
)
"""fdlibm's ``aT``: atan(s) = s - s (a0 z + a1 z^2 + ... + a10 z^11), z = s^2."""
ATAN_HALF = (4.63647609000806093515e-01, 2.26987774529616870924e-17)
"""atan(1/2) as a high and a low double (fdlibm's ``atanhi[0]``, ``atanlo[0]``)."""
ATAN_ONE = (7.85398163397448278999e-01, 3.06161699786838301793e-17)
"""pi / 4, high and low."""
HALF_PI = (1.57079632679489655800e+00, 6.12323399573676603587e-17)
"""pi / 2, high and low."""
PI = (3.14159265358979311600e+00, 1.22464679914735317720e-16)
"""pi, high and low."""
CONSTANTS: tuple[float, ...] = ATAN_POLY + ATAN_HALF + ATAN_ONE + HALF_PI + PI
"""All of them in one tuple, in this order (the numba kernel's constant array)."""
_A = ATAN_POLY


def _reduced(s, hi, lo):
    """``hi + lo + atan(s)`` for ``|s| <= 7/16`` (floats or arrays alike): the
    polynomial in its odd and even halves, the low part added before s."""
    z = s * s
    w = z * z
    s1 = z * (_A[0] + w * (_A[2] + w * (_A[4] + w * (_A[6] + w * (_A[8]
                                                                + w * _A[10])))))
    s2 = w * (_A[1] + w * (_A[3] + w * (_A[5] + w * (_A[7] + w * _A[9]))))
    return hi - ((s * (s1 + s2) - lo) - s)


def atan2_float(y: float, x: float) -> float:
    """``atan2(y, x)`` of two Python floats (see the module notes)."""
    ax, ay = abs(x), abs(y)
    swap = ay > ax
    num, den = (ax, ay) if swap else (ay, ax)
    if num <= 0.4375 * den:
        n, d, hi, lo = num, den, 0.0, 0.0
    elif num < 0.6875 * den:
        n, d, hi, lo = num + num - den, den + den + num, ATAN_HALF[0], ATAN_HALF[1]
    else:
        n, d, hi, lo = num - den, num + den, ATAN_ONE[0], ATAN_ONE[1]
    s = n / d if d != 0.0 else 0.0  # d = 0 only at x = y = 0; NaN stays NaN
    r = _reduced(s, hi, lo)
    if swap:
        r = (HALF_PI[0] - r) + HALF_PI[1]
    if math.copysign(1.0, x) < 0.0:
        r = (PI[0] - r) + PI[1]
    return math.copysign(r, y)


def atan2_array(y, x):
    """``atan2(y, x)`` elementwise for numpy arrays (broadcast), as `atan2_float`."""
    ax, ay = np.abs(x), np.abs(y)
    swap = ay > ax
    num, den = np.where(swap, ax, ay), np.where(swap, ay, ax)
    low = num <= 0.4375 * den
    mid = ~low & (num < 0.6875 * den)
    n = np.where(low, num, np.where(mid, num + num - den, num - den))
    d = np.where(low, den, np.where(mid, den + den + num, num + den))
    hi = np.where(low, 0.0, np.where(mid, ATAN_HALF[0], ATAN_ONE[0]))
    lo = np.where(low, 0.0, np.where(mid, ATAN_HALF[1], ATAN_ONE[1]))
    with np.errstate(divide="ignore", invalid="ignore"):
        s = np.where(d != 0.0, n / d, 0.0)
    r = _reduced(s, hi, lo)
    r = np.where(swap, (HALF_PI[0] - r) + HALF_PI[1], r)
    r = np.where(np.signbit(x), (PI[0] - r) + PI[1], r)
    return np.copysign(r, y)
