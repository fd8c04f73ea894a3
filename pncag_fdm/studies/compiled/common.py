"""What the compiled kernels share: the output vector's layout, the intruder's line, the well-clear numbers,
and the float functions that give CPython's results to the bit (``math.hypot`` of two and three coordinates,
``wrap_pi``) and the flights' exact minima."""

from __future__ import annotations

import math
from collections import namedtuple

import numpy as np
from llvmlite import ir
from numba import njit
from numba.core import cgutils, types
from numba.extending import intrinsic

from ...core.standards import DO365, F3442
from ...tracking.kernels import wrap_pi

GUARD = 1.0 + 1e-9

#: the kernels' output vector, by name (the kernels write ``OUT_AT.<name>``,
#: :func:`~pncag_fdm.studies.compiled.fly_laws` reads the names)
OUT = (
    "samples", "goal", "t_end", "x_end", "y_end", "z_end", "min_range", "t_cpa", "hmd", "vmd", "min_dh",
    "min_norm", "t_min_norm", "nmac", "lowc_do365", "t_first_do365", "time_do365", "lowc_f3442", "t_first_f3442",
    "time_f3442", "time_avoid", "t_first_avoid", "max_a", "max_a_avoid", "switches", "max_lat", "max_vert", "path",
    "time_total", "along_end", "v0", "triggered",
)  # fmt: skip
#: the well-clear definitions' numbers, by name
WELL_CLEAR = ("dmod1", "zthr1", "hmdstar1", "taumod1", "dmod2", "zthr2")
#: an intruder's motion for the kernel: its kind, then a straight line (position, velocity) or a steady turn
#: (position, speed, heading, flight-path angle, turn rate); ``TABLE``: the track is given as arrays
LINE = ("kind", "x", "y", "z", "a", "b", "c", "turn_rate")
TABLE, STRAIGHT, TURNING = 0.0, 1.0, 2.0


def slots(names: tuple[str, ...]):
    """The slot of each name in a vector laid out as ``names``: ``slots(names).<name>`` (a tuple of
    integers, which numba compiles as constants)."""
    return namedtuple("Slots", names)(*range(len(names)))


OUT_AT = slots(OUT)
WC_AT = slots(WELL_CLEAR)
LINE_AT = slots(LINE)
N_OUT = len(OUT)

#: the well-clear definitions' numbers, laid out as WELL_CLEAR
WC = np.array([DO365.dmod_m, DO365.zthr_m, DO365.hmd_star_m, DO365.taumod_s, F3442.dmod_m, F3442.zthr_m])


@njit(cache=True)
def sample_times(dt, total):
    """The flight's sample times ``0, dt, 2 dt, ...`` (``total + 1`` of them) as sequential sums, each the
    previous plus ``dt``: the point-mass model's ``t += dt``, to the bit (``numpy.cumsum`` of the steps
    gives the same floats: it adds in order too)."""
    t = np.empty(total + 1)
    t[0] = 0.0
    for i in range(1, total + 1):
        t[i] = t[i - 1] + dt
    return t


@intrinsic
def fma(typingctx, a, b, c):
    """``a * b + c`` with one rounding (LLVM's fma: the instruction, or the C library's exact one)."""
    sig = types.float64(types.float64, types.float64, types.float64)

    def codegen(context, builder, signature, args):
        fnty = ir.FunctionType(ir.DoubleType(), [ir.DoubleType()] * 3)
        return builder.call(cgutils.get_or_insert_function(builder.module, fnty, "llvm.fma.f64"), args)

    return sig, codegen


@intrinsic
def float_bits(typingctx, x):
    """The IEEE 754 bits of a float64, as an int64."""

    def codegen(context, builder, signature, args):
        return builder.bitcast(args[0], ir.IntType(64))

    return types.int64(types.float64), codegen


@intrinsic
def from_bits(typingctx, n):
    """The float64 of IEEE 754 bits given as an int64."""

    def codegen(context, builder, signature, args):
        return builder.bitcast(args[0], ir.DoubleType())

    return types.float64(types.int64), codegen


@njit(cache=True, inline="always")
def _vector_norm(x, y, z, mx):
    """CPython's ``vector_norm`` of the finite, non-negative ``x, y, z`` whose largest is ``mx > 0``: a sum of
    squares scaled by a power of two, with exact products and a differential correction (the products'
    errors from a fused multiply-add, the scale from the exponent's bits)."""
    e = ((float_bits(mx) >> 52) & 0x7FF) - 1022  # frexp's exponent of a normal number
    if e < -1021:  # subnormal: outside any flight's numbers
        return math.sqrt(x * x + y * y + z * z)
    scale = from_bits((1023 - e) << 52) if e < 1023 else math.ldexp(1.0, -e)  # 2 ** -e
    csum = 1.0
    f1 = 0.0
    f2 = 0.0
    for v in (x * scale, y * scale, z * scale):
        hi = v * v
        s = csum + hi
        f2 += (csum - s) + hi
        csum = s
        f1 += fma(v, v, -hi)
    h = math.sqrt(csum - 1.0 + (f1 + f2))
    hi = -h * h
    lo = fma(-h, h, -hi)
    s = csum + hi
    f2 += (csum - s) + hi
    csum = s
    f1 += lo
    h += (csum - 1.0 + (f1 + f2)) / (2.0 * h)
    return h / scale


@njit(cache=True, inline="always")
def hypot(a, b):
    """``math.hypot`` to the bit: CPython's algorithm (a sum of squares scaled by a power of two, with exact
    products and a differential correction), since the platform's ``hypot``, which numba calls, rounds
    otherwise in about one case in a hundred and the law's mode switches can turn such a difference into a
    different flight. The products' errors come from a fused multiply-add, the scale from the exponent's bits."""
    x = abs(a)
    y = abs(b)
    if y == 0.0:  # one coordinate zero: the other, exactly (as CPython's)
        return x
    if x == 0.0:
        return y
    mx = max(x, y)
    if math.isinf(mx):
        return mx
    if math.isnan(x) or math.isnan(y):
        return math.nan
    return _vector_norm(x, y, 0.0, mx)  # a zero coordinate adds nothing, exactly


@njit(cache=True, inline="always")
def exact_minima(rel, j, t, min_s2, min_q, r_norm):
    """The exact (hypot) minima over samples ``0..j`` of the relative positions ``rel`` (intruder minus ownship),
    on the samples whose squares came within a margin far wider than hypot's rounding of the least squares
    ``min_s2`` (horizontal) and ``min_q`` (3D), first of equals as numpy's argmin: ``(min_dh, min_norm,
    t_min_norm, min_range, t_cpa, hmd, vmd)``."""
    min_dh = min_norm = min_range = np.inf
    t_min_norm = t_cpa = hmd = vmd = 0.0
    for jj in range(j + 1):
        sx, sy, sz = rel[jj, 0], rel[jj, 1], rel[jj, 2]
        s2 = sx * sx + sy * sy
        near_h = s2 <= min_s2 * GUARD
        near_r = s2 + sz * sz <= min_q * GUARD
        if near_h or near_r:
            dh = hypot(sx, sy)
            if near_h:
                if dh < min_dh:
                    min_dh = dh
                nr = dh / r_norm
                if nr < min_norm:
                    min_norm, t_min_norm = nr, t[jj]
            if near_r:
                rg = hypot(dh, sz)
                if rg < min_range:
                    min_range, t_cpa, hmd, vmd = rg, t[jj], dh, abs(sz)
    return min_dh, min_norm, t_min_norm, min_range, t_cpa, hmd, vmd


@njit(cache=True, inline="always")
def hypot3(a, b, c):
    """``math.hypot(a, b, c)`` to the bit: CPython's ``vector_norm`` for three coordinates (see :func:`hypot`)."""
    x, y, z = abs(a), abs(b), abs(c)
    mx = max(x, max(y, z))
    if math.isinf(mx):
        return mx
    if math.isnan(x) or math.isnan(y) or math.isnan(z):
        return math.nan
    if mx == 0.0:
        return 0.0
    return _vector_norm(x, y, z, mx)


#: ``wrap_pi`` of a number (the tracker's compiled one, :func:`pncag_fdm.tracking.kernels.wrap_pi`)
wrap = wrap_pi
