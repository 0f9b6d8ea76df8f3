"""Floating-point helpers for rpf's numba kernels: CPython's ``math.hypot``.

`hypot` gives the value of Python's ``math.hypot(x, y)`` to the last bit (numba's
and numpy's call the C library's ``hypot``, which differs in the last bit on
~0.1 % of arguments), so that a compiled kernel can reproduce a float kernel
written with ``math``. Imported only by the kernel modules (it imports numba).
"""

from __future__ import annotations

import math

import numba as nb
from llvmlite import ir
from numba.core import types
from numba.extending import intrinsic

_OPTS = {"cache": True, "nogil": True, "error_model": "numpy"}
_HYPOT_MIN = 2.2250738585072014e-308  # smallest normal double
_HYPOT_MAX = 8.98846567431158e307  # 2^1023: the scale 2^-e stays a normal double


@intrinsic
def _fma(typingctx, a, b, c):
    """a * b + c rounded once (LLVM's fma): the exact low part of a product."""
    sig = types.float64(types.float64, types.float64, types.float64)

    def codegen(context, builder, signature, args):
        d = ir.DoubleType()
        fn = builder.module.declare_intrinsic("llvm.fma", [d], ir.FunctionType(
            d, [d, d, d]))
        return builder.call(fn, args)

    return sig, codegen


@intrinsic
def _frexp_scale(typingctx, x):
    """2^-e for a normal x = m 2^e with m in [0.5, 1), the scale of ``frexp``."""
    sig = types.float64(types.float64)

    def codegen(context, builder, signature, args):
        i64 = ir.IntType(64)
        bits = builder.bitcast(args[0], i64)
        field = builder.and_(builder.lshr(bits, ir.Constant(i64, 52)),
                             ir.Constant(i64, 0x7FF))
        out = builder.shl(builder.sub(ir.Constant(i64, 2045), field),
                          ir.Constant(i64, 52))
        return builder.bitcast(out, ir.DoubleType())

    return sig, codegen


@nb.njit(**_OPTS)
def hypot(x, y):
    """``math.hypot(x, y)`` of CPython (its ``vector_norm``) for finite x, y.

    Scaled by a power of two, the squares summed without loss (their low
    parts by fma, the sums by Fast2Sum), the square root corrected once by its
    residual: the value of ``math.hypot`` to the last bit (tests check it).
    """
    x, y = abs(x), abs(y)
    big = y if y > x else x
    if big == 0.0:
        return big
    if not _HYPOT_MIN <= big <= _HYPOT_MAX:  # subnormal or huge: never a pose
        return math.hypot(x, y)
    scale = _frexp_scale(big)
    csum, frac1, frac2 = 1.0, 0.0, 0.0
    for v in (x, y):
        v = v * scale
        hi = v * v
        s = csum + hi
        frac2 += (csum - s) + hi
        csum = s
        frac1 += _fma(v, v, -hi)
    h = math.sqrt(csum - 1.0 + (frac1 + frac2))
    hi = -h * h
    s = csum + hi
    frac2 += (csum - s) + hi
    csum = s
    frac1 += _fma(-h, h, -hi)
    v = csum - 1.0 + (frac1 + frac2)
    h += v / (2.0 * h)
    return h / scale
