"""Branch-free double-precision atan, sin, cos, tan, exp and sqrt for the tire kernels.

The Magic Formula spends most of its time in elementary functions (about 45
per tire). The C library's versions are opaque calls, so a loop over the four
tires runs them one tire at a time. These versions are straight-line
arithmetic with selects instead of branches, inlined where they are used, so
that the compiler can evaluate the four tires in one vector register
(:func:`vdlab.model.tires.mf61.mf_forces_lanes`).

Algorithms and coefficients: S. L. Moshier, *Methods and Programs for
Mathematical Functions* (1989), the Cephes library (``atan.c``, ``sin.c``,
``exp.c``): argument reduction, then a rational or polynomial approximation
accurate to about one unit in the last place (the tests check the error
against the C library over wide ranges). The reductions are exact for
|x| < 2**30 in sin, cos and tan (the Magic Formula's arguments are a few
radians at most); beyond that the result loses digits but stays finite.
NaN gives NaN.
"""

from __future__ import annotations

import math
import struct

import numba
import numpy as np

from vdlab.jit import jit

__all__ = ["atan", "sin", "cos", "tan", "exp", "sqrt", "sq", "sgn", "fmin", "fmax"]

_inline = jit(forceinline=True)

# atan: reduction to |t| <= 0.66 with tan(3 pi/8) and 0.66 (Cephes atan.c)
_T3P8 = 2.41421356237309504880  # tan(3 pi / 8)
_MOREBITS = 6.123233995736765886130e-17  # pi/2 = 1.5707963267948966 + _MOREBITS
_P0, _P1, _P2, _P3, _P4 = (-8.750608600031904122785e-1, -1.615753718733365076637e1, -7.500855792314704667340e1,
                           -1.228866684490136173410e2, -6.485021904942025371773e1)
_Q0, _Q1, _Q2, _Q3, _Q4 = (2.485846490142306297962e1, 1.650270098316988542046e2, 4.328810604912902668951e2,
                           4.853903996359136964868e2, 1.945506571482613964425e2)

# sin, cos: reduction by pi/4 in three parts (Cephes sin.c)
_FOPI = 1.27323954473516268615  # 4 / pi
_DP1, _DP2, _DP3 = 7.85398125648498535156e-1, 3.77489470793079817668e-8, 2.69515142907905952645e-15
_S0, _S1, _S2, _S3, _S4, _S5 = (1.58962301576546568060e-10, -2.50507477628578072866e-8, 2.75573136213857245213e-6,
                                -1.98412698295895385996e-4, 8.33333333332211858878e-3, -1.66666666666666307295e-1)
_C0, _C1, _C2, _C3, _C4, _C5 = (-1.13585365213876817300e-11, 2.08757008419747316778e-9, -2.75573141792967388112e-7,
                                2.48015872888517045348e-5, -1.38888888888730564116e-3, 4.16666666666665929218e-2)

# exp: x = n ln 2 + r, Pade form of e**r (Cephes exp.c)
_LOG2E = 1.4426950408889634073599
_LN2_HI, _LN2_LO = 6.93145751953125e-1, 1.42860682030941723212e-6
_EP0, _EP1, _EP2 = 1.26177193074810590878e-4, 3.02994407707441961300e-2, 9.99999999999999999910e-1
_EQ0, _EQ1, _EQ2, _EQ3 = (3.00198505138664455042e-6, 2.52448340349684104192e-3, 2.27265548208155028766e-1,
                          2.00000000000000000009e0)


@_inline
def sgn(x):
    """+1 for x >= 0, else -1 (sgn(0) = +1 keeps the Magic Formula's denominators away from zero)."""
    return 1.0 if x >= 0.0 else -1.0


@_inline
def atan(x):
    """Arc tangent [rad], Cephes atan.c without branches."""
    ax = abs(x)
    big = ax > _T3P8
    mid = ax > 0.66
    # t = -1/ax (big), (ax - 1)/(ax + 1) (mid) or ax, in one division
    num = -1.0 if big else (ax - 1.0 if mid else ax)
    den = ax if big else (ax + 1.0 if mid else 1.0)
    base = 1.5707963267948966 if big else (0.7853981633974483 if mid else 0.0)
    extra = _MOREBITS if big else (0.5 * _MOREBITS if mid else 0.0)
    t = num / den
    z = t * t
    p = (((_P0 * z + _P1) * z + _P2) * z + _P3) * z + _P4
    q = ((((z + _Q0) * z + _Q1) * z + _Q2) * z + _Q3) * z + _Q4
    r = base + (t + (t * z * p / q + extra))
    return r if x >= 0.0 else -r


@_inline
def _quarter(x):
    """|x| reduced to z in [-pi/4, pi/4] and its quadrant q in {0, 1, 2, 3}: |x| = z + q pi/2 (mod 2 pi)."""
    ax = abs(x)
    y = np.floor(ax * _FOPI)
    y = y + (y - 2.0 * np.floor(0.5 * y))  # odd octants round up to the next even one
    z = ((ax - y * _DP1) - y * _DP2) - y * _DP3
    q = 0.5 * (y - 8.0 * np.floor(0.125 * y))
    return z, q


@_inline
def _sin_poly(z):
    zz = z * z
    return z + z * zz * (((((_S0 * zz + _S1) * zz + _S2) * zz + _S3) * zz + _S4) * zz + _S5)


@_inline
def _cos_poly(z):
    zz = z * z
    return 1.0 - 0.5 * zz + zz * zz * (((((_C0 * zz + _C1) * zz + _C2) * zz + _C3) * zz + _C4) * zz + _C5)


@_inline
def sin(x):
    """Sine, Cephes sin.c without branches."""
    z, q = _quarter(x)
    odd = (q == 1.0) | (q == 3.0)
    v = _cos_poly(z) if odd else _sin_poly(z)
    v = -v if q >= 2.0 else v
    return -v if x < 0.0 else v


@_inline
def cos(x):
    """Cosine, Cephes sin.c (cos) without branches."""
    z, q = _quarter(x)
    odd = (q == 1.0) | (q == 3.0)
    v = _sin_poly(z) if odd else _cos_poly(z)
    return -v if (q == 1.0) | (q == 2.0) else v


@_inline
def tan(x):
    """Tangent as the ratio of the reduced sine and cosine (one division, about two ulp)."""
    z, q = _quarter(x)
    s = _sin_poly(z)
    c = _cos_poly(z)
    odd = (q == 1.0) | (q == 3.0)
    v = -c / s if odd else s / c
    return -v if x < 0.0 else v


if numba.config.DISABLE_JIT:
    def _pow2(k):
        """2**k for an integer-valued float k in [-1022, 1023] (plain Python)."""
        return struct.unpack("<d", struct.pack("<q", (int(k) + 1023) << 52))[0]

    def sqrt(x):
        """Square root; NaN below 0 (plain Python)."""
        return math.sqrt(x) if x >= 0.0 else math.nan
else:
    from llvmlite import ir
    from numba import types
    from numba.extending import intrinsic

    @intrinsic
    def _pow2(typingctx, k):
        """2**k for an integer-valued float k in [-1022, 1023], built from its exponent bits.

        Written in LLVM instructions (conversion, add, shift, bit cast) because
        Numba's own integer conversion and shifts stop the loop vectorizer.
        """
        def codegen(context, builder, signature, args):
            i64 = ir.IntType(64)
            n = builder.fptosi(args[0], i64)
            bits = builder.shl(builder.add(n, ir.Constant(i64, 1023)), ir.Constant(i64, 52))
            return builder.bitcast(bits, ir.DoubleType())
        return types.float64(types.float64), codegen

    @intrinsic
    def sqrt(typingctx, x):
        """Square root (the IEEE instruction; NaN below 0).

        ``math.sqrt`` compiles to a call of the C library's sqrt, which may set
        errno and so stops the loop vectorizer; LLVM's intrinsic does not.
        """
        def codegen(context, builder, signature, args):
            fn = builder.module.declare_intrinsic("llvm.sqrt", [ir.DoubleType()])
            return builder.call(fn, [args[0]])
        return types.float64(types.float64), codegen


@_inline
def sq(x):
    """x * x (Numba's ``x ** 2`` can stop the loop vectorizer)."""
    return x * x


@_inline
def fmin(a, b):
    """min(a, b) as Python's builtin (a unless b < a), as a select: the builtin stops the loop vectorizer."""
    return b if b < a else a


@_inline
def fmax(a, b):
    """max(a, b) as Python's builtin (a unless b > a), as a select."""
    return b if b > a else a


@_inline
def exp(x):
    """Exponential, Cephes exp.c without branches; overflows to inf, underflows to 0."""
    k = np.floor(_LOG2E * x + 0.5)
    k = k if k > -1100.0 else -1100.0  # also maps NaN here, so the integer conversion is defined
    k = k if k < 1100.0 else 1100.0
    r = (x - k * _LN2_HI) - k * _LN2_LO
    rr = r * r
    pr = r * ((_EP0 * rr + _EP1) * rr + _EP2)
    e = 1.0 + 2.0 * (pr / ((((_EQ0 * rr + _EQ1) * rr + _EQ2) * rr + _EQ3) - pr))
    half = np.floor(0.5 * k)  # 2**k as two factors, each a normal number for |k| <= 1100
    e = e * _pow2(half) * _pow2(k - half)
    e = np.inf if x > 709.8 else e  # exp(+inf) = inf, not inf/inf
    return 0.0 if x < -745.2 else e
