"""Everything the fit kernel (``nfac.engine.kernel``) compiles with numba, in this one module:
the whole fits (``fit_agents``) in two layouts (samples in the SIMD lanes, ``_epoch_samples``;
hidden units in them, ``_epoch_units``), the networks' outputs (``forward_agents``, the fits' own
forward pass) and CACLA's decisions (``cacla_steps``). ``nfac.engine.kernel`` says what holds
numerically.

The fits' arithmetic is written out, every rounding of it: 4 float64 lanes at a time (``Vec4``
and its ``v_`` operations, LLVM vector instructions), each multiply-add fused or not as written
(``fma``), and compiled without numba's ``reassoc`` and ``contract`` flags, so that LLVM keeps
every sum in the order written. That order is the one the previous kernel's sums had after LLVM
vectorised them on AVX2 (4-wide vectors, loops interleaved 4 times with a 4-wide epilogue, twice
without one for the 4-input backward; its compiled forms of the sigmoid and the log), found in
its compiled code: the fits give the previous kernel's results bit for bit (every switch, both
layouts: ``benchmarks/kernel_same.py --against main``, numbers in benchmarks/RESULTS.md), and
no longer depend on how LLVM compiles them,
which they did: the previous kernel's fits came out different in the last bits when loaded from
numba's cache than when compiled in the same process, and changed when their passes were
inlined. ``cacla_steps`` still runs the previous scalar passes (``_forward``, ``_backward``,
``_output_gradient``), compiled with ``reassoc`` as before; ``tests/test_kernel.py`` holds the
fits' forward pass equal to ``_forward`` and their sigmoid and log to ``_sigmoid`` and ``_log``.

One module, because numba's on-disk cache (``cache=True``) checks only the source file a
function is defined in: a cached ``fit_agents`` in another file would go on running the old
passes after an edit here (``tests/test_kernel.py`` keeps every compiled function in this file).
"""

from __future__ import annotations

import math

import numpy as np

try:  # the torch path serves machines where numba is missing or cannot compile
    import numba
    from llvmlite import ir
    from numba import njit, types
    from numba.core import cgutils
    from numba.extending import intrinsic, models, register_model
except ImportError:  # pragma: no cover - exercised only without numba
    numba = None

ETA_PLUS, ETA_MINUS, STEP_MAX, STEP_MIN = 1.2, 0.5, 50.0, 0.0
FANN_STEP_FLOOR, FANN_WEIGHT_LIMIT = 1e-4, 1500.0
FANN_ETA_PLUS = 1.2000000476837158  # FANN's float 1.2f (nfac.engine.rprop; a test pins them)
CLIP, SATURATION = 0.98, 17.0
LOG2E, C1, C2 = 1.4426950408889634, 6.93145751953125e-1, 1.42860682030941723212e-6
P0, P1, P2 = 1.26177193074810590878e-4, 3.02994407707441961300e-2, 9.99999999999999999910e-1
Q0, Q1 = 3.00198505138664455042e-6, 2.52448340349684104192e-3
Q2, Q3 = 2.27265548208155028766e-1, 2.00000000000000000009e0
EXP_LIMIT = 708.0
# log(1 + f) = f - f^2/2 + s (f^2/2 + R(s^2)), s = f / (2 + f): fdlibm's method and coefficients
LG1, LG2, LG3 = 6.666666666666735130e-01, 3.999999999940941908e-01, 2.857142874366239149e-01
LG4, LG5 = 2.222219843214978396e-01, 1.818357216161805012e-01
LG6, LG7 = 1.531383769920937332e-01, 1.479819860511658591e-01
LN2_HI, LN2_LO, SQRT2 = 6.93147180369123816490e-01, 1.90821492927058770002e-10, math.sqrt(2.0)
LN2 = C1 + C2  # = LN2_HI + LN2_LO = ln 2 rounded: compiled, both split constants were folded to it
TWO52, TWO52_BITS = 2.0**52, 0x4330000000000000  # 2^52 and its bits: small integers as floats
TANH_ERROR_LIMIT = 0.9999999  # FANN's tanh error function saturates beyond
# float64 lanes of a vector: the unit layout pads hidden units to a multiple of it; the
# sample-major layout pads its rows to two (its loops take two vectors at a time)
VECTOR = 4
# option bits of a fit
SQUASH, LECUN, CLIPPED, TANH_ERROR, FANN_RULE = 1, 2, 4, 8, 16

_FLAGS = {"reassoc", "contract", "nsz"}  # no nnan/ninf: divergence must stay visible
_ORDER = {"nsz"}  # the fits': no reassociation, no contraction; ``fma`` where they fused

AVAILABLE = numba is not None


if AVAILABLE:
    # ---- CACLA's passes (and, as the fits' references, the previous kernel's): LLVM's order --

    @njit(cache=True, fastmath=_FLAGS, nogil=True, error_model="numpy")
    def _sigmoid(v, k, bits, out, h):
        """out[j] = 1 / (1 + exp(-v[j])) for j < h, in loops that vectorise: Cody-Waite
        reduction x = n ln2 + r, |r| <= ln2 / 2, Cephes' rational exp(r) = (Q + rP) / (Q - rP)
        (P, Q polynomials in r^2; error ~1e-16), 2^n built in the exponent bits (``bits`` is
        the float64 view of the int64 ``k``), and one division: s = (Q - rP) / ((Q - rP) +
        2^n (Q + rP)). ``v`` is overwritten (scratch); ``out`` must not be ``v`` (aliased arrays
        do not vectorise)."""
        for j in range(h):
            x = -v[j]
            xc = min(max(x, -EXP_LIMIT), EXP_LIMIT)
            n = math.floor(xc * LOG2E + 0.5)
            r = (xc - n * C1) - n * C2
            rr = r * r
            rp = r * ((P0 * rr + P1) * rr + P2)
            q = ((Q0 * rr + Q1) * rr + Q2) * rr + Q3
            k[j] = (np.int64(n) + 1023) << 52
            den = q - rp
            out[j] = q + rp if x == x else x  # NaN stays NaN: divergence must show
            v[j] = den
        for j in range(h):
            out[j] = v[j] / (v[j] + out[j] * bits[j])

    @njit(cache=True, fastmath=_FLAGS, nogil=True, error_model="numpy")
    def _log(v, ex, n):
        """v[t] = log(v[t]) for t < n, positive normal numbers, in loops that vectorise (a libm
        call per sample does not): v = m 2^e with m in [sqrt(1/2), sqrt(2)), then fdlibm's
        log(m), within an ulp. The exponent bits are read through the int64 view of ``v``;
        ``ex`` is scratch."""
        k = v.view(np.int64)
        for t in range(n):
            b = k[t]
            ex[t] = ((b >> 52) & 0x7FF) - 1023
            k[t] = (b & 0x000FFFFFFFFFFFFF) | 0x3FF0000000000000  # m in [1, 2)
        for t in range(n):
            m, e = v[t], ex[t]
            big = m > SQRT2
            m = m * 0.5 if big else m
            e = e + 1.0 if big else e
            f = m - 1.0
            s = f / (2.0 + f)
            z = s * s
            w = z * z
            r = z * (LG1 + w * (LG3 + w * (LG5 + w * LG7))) + w * (LG2 + w * (LG4 + w * LG6))
            half = 0.5 * f * f
            v[t] = e * LN2_HI - ((half - (s * (half + r) + e * LN2_LO)) - f)

    @njit(cache=True, fastmath=_FLAGS, nogil=True, error_model="numpy")
    def _forward(xt, n, theta, ni, nh, opts, w):
        """The network's output on ``n`` samples ``xt [ni, T]``, one output: s = sigmoid(k (x W1
        + b1)), y = s (2A W2) + (b2 - A sum W2), then tanh(y) = 2 sigmoid(2y) - 1 for a
        squashed output. ``w`` is flat scratch (``scratch_size``); returns its views (s
        ``[nh * n]``, hidden unit j at ``s[j n : (j + 1) n]``, the output ``[n]``, and two
        free rows). All hidden units' sigmoids are one long loop."""
        lecun = opts & LECUN
        gain = math.sqrt(3.0) if lecun else 1.0
        slope = 2.0 * math.atanh(1.0 / math.sqrt(3.0)) if lecun else 1.0
        a, b, c = ni * nh, ni * nh + nh, ni * nh + nh + nh
        cap = w.shape[0] // (3 * nh + 4)
        big = nh * cap
        s, z = w[: nh * n], w[big : big + nh * n]
        kb = w[2 * big : 2 * big + nh * n]
        out, row1 = w[3 * big : 3 * big + n], w[3 * big + cap : 3 * big + cap + n]
        row2, row3 = w[3 * big + 2 * cap : 3 * big + 2 * cap + n], w[3 * big + 3 * cap :]
        for j in range(nh):
            zj = z[j * n : (j + 1) * n]
            bj = theta[a + j]
            if ni == 4 and not lecun:  # both worlds: one fused pass
                w0, w1, w2, w3 = theta[j], theta[nh + j], theta[2 * nh + j], theta[3 * nh + j]
                x0, x1, x2, x3 = xt[0], xt[1], xt[2], xt[3]
                for t in range(n):
                    zj[t] = bj + w0 * x0[t] + w1 * x1[t] + w2 * x2[t] + w3 * x3[t]
                continue
            for t in range(n):
                zj[t] = bj
            for i in range(ni):
                wij = theta[i * nh + j]
                xi = xt[i]
                for t in range(n):
                    zj[t] += wij * xi[t]
            if lecun:
                for t in range(n):
                    zj[t] *= slope
        _sigmoid(z, kb.view(np.int64), kb, s, nh * n)  # (z apart from s: aliasing would not
        acc = 0.0  # vectorise)
        for j in range(nh):
            acc += theta[b + j]
        bias = theta[c] - gain * acc
        for t in range(n):
            out[t] = bias
        for j in range(nh):
            w2 = theta[b + j] * (2.0 * gain)
            sj = s[j * n : (j + 1) * n]
            for t in range(n):
                out[t] += sj[t] * w2
        if opts & SQUASH:
            row3 = row3[:n]
            for t in range(n):
                row1[t] = 2.0 * out[t]
            _sigmoid(row1, row3.view(np.int64), row3, row2, n)
            for t in range(n):
                out[t] = 2.0 * row2[t] - 1.0
        return s, out, row1, row2

    @njit(cache=True, fastmath=_FLAGS, nogil=True, error_model="numpy")
    def _output_gradient(y, out, wt, g, n, squash, clipped, tanh_error, r1, r2):
        """The output's error on ``n`` samples, both layouts' way: returns the weighted squared
        error and leaves in ``g`` d loss / d output times the output's derivative (FANN's tanh
        error function if ``tanh_error``; a squashed output's derivative clipped if
        ``clipped``). ``r1`` and ``r2`` are scratch rows of ``n``."""
        sq = 0.0
        for t in range(n):
            diff = (y[t] - out[t]) * wt[t]
            sq += diff * diff
            g[t] = diff
        if tanh_error:  # log((1 + d) / (1 - d)) where |d| < the limit, else +-SATURATION
            for t in range(n):
                d = g[t] / 2 if squash else g[t]
                d = min(max(d, -TANH_ERROR_LIMIT), TANH_ERROR_LIMIT)  # the log's argument
                r1[t] = (1 + d) / (1 - d)  # in [5e-8, 2e7]
            _log(r1, r2, n)
            for t in range(n):
                d = g[t] / 2 if squash else g[t]
                e = SATURATION * (1.0 if d > 0 else -1.0)
                g[t] = (r1[t] if abs(d) < TANH_ERROR_LIMIT else e) * wt[t]
        for t in range(n):  # d loss / d output (times the output's derivative)
            gt = -g[t]
            if squash:
                yc = min(max(out[t], -CLIP), CLIP) if clipped else out[t]
                gt = gt * (1 - yc * yc)
            g[t] = gt
        return sq

    @njit(cache=True, fastmath=_FLAGS, nogil=True, error_model="numpy")
    def _backward(xt, n, s, g, gz, theta, grad, ni, nh, opts):
        """The gradient (into ``grad``) of a loss whose derivative w.r.t. the output's input is
        ``g [n]`` (the output's derivative included), from the activations ``s`` of
        ``_forward`` on ``xt``; ``gz [n]`` is scratch. Loops over the samples."""
        clipped, lecun = opts & CLIPPED, opts & LECUN
        gain = math.sqrt(3.0) if lecun else 1.0
        slope = 2.0 * math.atanh(1.0 / math.sqrt(3.0)) if lecun else 1.0
        a, b, c = ni * nh, ni * nh + nh, ni * nh + nh + nh
        gb2 = 0.0
        for t in range(n):
            gb2 += g[t]
        grad[c] = gb2
        for j in range(nh):
            sj = s[j * n : (j + 1) * n]
            acc = 0.0
            for t in range(n):
                acc += sj[t] * g[t]
            grad[b + j] = acc * (2 * gain) - gb2 * gain  # h^T g
        # hidden layer: dL/dz = sum_o g_o (2A W2) * k s (1 - s), clipped s in [0.01, 0.99]
        lo, hi = (1.0 - CLIP) / 2, (1.0 + CLIP) / 2
        for j in range(nh):
            sj = s[j * n : (j + 1) * n]
            if ni == 4 and not lecun:  # both worlds: one fused pass
                w2 = theta[b + j] * 2.0
                x0, x1, x2, x3 = xt[0], xt[1], xt[2], xt[3]
                a0 = a1 = a2 = a3 = ab = 0.0
                if clipped:
                    for t in range(n):
                        sc = min(max(sj[t], lo), hi)
                        gzt = g[t] * w2 * (sc - sc * sc)
                        a0 += x0[t] * gzt
                        a1 += x1[t] * gzt
                        a2 += x2[t] * gzt
                        a3 += x3[t] * gzt
                        ab += gzt
                else:
                    for t in range(n):
                        gzt = g[t] * w2 * (sj[t] - sj[t] * sj[t])
                        a0 += x0[t] * gzt
                        a1 += x1[t] * gzt
                        a2 += x2[t] * gzt
                        a3 += x3[t] * gzt
                        ab += gzt
                grad[j], grad[nh + j], grad[2 * nh + j], grad[3 * nh + j] = a0, a1, a2, a3
                grad[a + j] = ab
                continue
            w2 = theta[b + j] * (2.0 * gain)
            for t in range(n):
                gz[t] = g[t] * w2
            if clipped:
                for t in range(n):
                    sc = min(max(sj[t], lo), hi)
                    gz[t] *= sc - sc * sc
            else:
                for t in range(n):
                    gz[t] *= sj[t] - sj[t] * sj[t]
            if lecun:
                for t in range(n):
                    gz[t] *= slope
            for i in range(ni):
                xi = xt[i]
                acc = 0.0
                for t in range(n):
                    acc += xi[t] * gz[t]
                grad[i * nh + j] = acc
            acc = 0.0
            for t in range(n):
                acc += gz[t]
            grad[a + j] = acc

    @njit(cache=True, fastmath=_FLAGS, nogil=True, error_model="numpy")
    def cacla_steps(
        idx, s, s2, a, r, discount, absorbing, critic, actor, variance, delta, finite,
        ni, nc, na, opts_c, opts_a, alpha_c, alpha_a, beta, cacla_var,
    ):  # fmt: skip
        """One CACLA decision for agents ``idx`` (rows of ``critic``, ``actor``, ``variance``;
        their transition in row q of ``s``, ``s2``, ``a``, ``r``, ``discount``, ``absorbing``),
        as ``nfac.engine.agents.cacla`` states it: delta (into ``delta[q]``) with the critic
        before its update, one SGD step of the critic, then the actor's steps toward ``a`` (one
        if delta > 0; CACLA+Var, ``cacla_var``: ceil(delta / sqrt(var))); ``finite[q]``: whether
        delta and the agent's parameters are all finite after it."""
        wc, wa = np.zeros((3 * nc + 4) * 2), np.zeros(3 * na + 4)
        xt, xa = np.zeros((ni, 2)), np.zeros((ni, 1))
        gc, ga = np.zeros(critic.shape[1]), np.zeros(actor.shape[1])
        g, target, one = np.zeros(2), np.zeros(1), np.ones(1)
        squash, clipped = opts_a & SQUASH, opts_a & CLIPPED
        for q in range(idx.shape[0]):
            p = idx[q]
            for i in range(ni):
                xt[i, 0], xt[i, 1], xa[i, 0] = s[q, i], s2[q, i], s[q, i]
            theta = critic[p]
            h, v, _, gz = _forward(xt, 2, theta, ni, nc, opts_c, wc)
            d = r[q] + discount[q] * v[1] * (1 - absorbing[q]) - v[0]
            delta[q] = d
            g[0], g[1] = -d, 0.0  # d loss / d V(s), V(s') held fixed
            _backward(xt, 2, h, g, gz, theta, gc, ni, nc, opts_c)
            for m in range(theta.shape[0]):
                theta[m] -= alpha_c * gc[m]
            if cacla_var:
                var = (1 - beta) * variance[p] + beta * d * d
                variance[p] = var
                ratio = d / math.sqrt(var)  # <= 1 / sqrt(beta), as var >= beta d^2
                times = int(math.ceil(ratio)) if 0 < ratio < 1e6 else 0
            else:
                times = 1 if d > 0 else 0
            theta = actor[p]
            for _ in range(times):
                h, u, _, gz = _forward(xa, 1, theta, ni, na, opts_a, wa)
                target[0] = a[q]  # the loss (pi(s) - a)^2 / 2, as a fit's squared error
                _output_gradient(target, u, one, g, 1, squash, clipped, False, g, g)
                _backward(xa, 1, h, g, gz, theta, ga, ni, na, opts_a)
                for m in range(theta.shape[0]):
                    theta[m] -= alpha_a * ga[m]
            ok = math.isfinite(d)
            for m in range(critic.shape[1]):
                ok = ok and math.isfinite(critic[p, m])
            for m in range(actor.shape[1]):
                ok = ok and math.isfinite(actor[p, m])
            finite[q] = ok

    # ---- 4-lane vectors for the fits ------------------------------------------------------------

    @intrinsic
    def fma(typingctx, a, b, c):
        """a * b + c, rounded once (the FMA instruction, or libm's fma without one)."""

        def codegen(context, builder, signature, args):
            return builder.fma(*args)

        return types.float64(types.float64, types.float64, types.float64), codegen

    class _Vec4(types.Type):
        """4 float64 lanes, an LLVM <4 x double>, operated on by the ``v_`` intrinsics."""

        def __init__(self):
            super().__init__(name="Vec4")

    VEC4 = _Vec4()
    _V4, _I4 = ir.VectorType(ir.DoubleType(), 4), ir.VectorType(ir.IntType(64), 4)
    _LANE = [ir.Constant(ir.IntType(32), k) for k in range(4)]

    @register_model(_Vec4)
    class _Vec4Model(models.PrimitiveModel):
        def __init__(self, dmm, fe_type):
            super().__init__(dmm, fe_type, _V4)

    def _splat(value, vty=_V4):
        return ir.Constant(vty, [value] * 4)

    def _vector_op(name, arity, build):
        """The intrinsic ``name`` on ``arity`` Vec4s, its IR ``build(builder, *args)``."""

        def codegen(context, builder, signature, args):
            return build(builder, *args)

        result = VEC4(*[VEC4] * arity), codegen
        typer = {  # (numba reads an intrinsic's parameters: no *args)
            1: lambda typingctx, a: result,
            2: lambda typingctx, a, b: result,
            3: lambda typingctx, a, b, c: result,
            4: lambda typingctx, a, b, c, d: result,
        }[arity]
        typer.__name__ = typer.__qualname__ = name
        return intrinsic(typer)

    def _call(builder, fn, *args):
        fnty = ir.FunctionType(_V4, [_V4] * len(args))
        return builder.call(cgutils.get_or_insert_function(builder.module, fnty, fn), args)

    def _select(predicate):
        return lambda b, p, q, x, y: b.select(b.fcmp_ordered(predicate, p, q), x, y)

    def _pow2(b, n):  # 2^n, n integral in [-1022, 1023]: the bits of 2^52 + 1023 + n, shifted
        bits = b.bitcast(b.fadd(n, _splat(TWO52 + 1023.0)), _I4)
        return b.bitcast(b.shl(bits, _splat(52, _I4)), _V4)

    def _exponent(b, v):  # a positive normal's exponent, as a float (2^52 + k - 2^52 - 1023)
        k = b.and_(b.lshr(b.bitcast(v, _I4), _splat(52, _I4)), _splat(0x7FF, _I4))
        k = b.bitcast(b.or_(k, _splat(TWO52_BITS, _I4)), _V4)
        return b.fsub(b.fsub(k, _splat(TWO52)), _splat(1023.0))

    def _mantissa(b, v):  # in [1, 2)
        m = b.and_(b.bitcast(v, _I4), _splat(0x000FFFFFFFFFFFFF, _I4))
        return b.bitcast(b.or_(m, _splat(0x3FF0000000000000, _I4)), _V4)

    v_add = _vector_op("v_add", 2, lambda b, x, y: b.fadd(x, y))
    v_sub = _vector_op("v_sub", 2, lambda b, x, y: b.fsub(x, y))
    v_mul = _vector_op("v_mul", 2, lambda b, x, y: b.fmul(x, y))
    v_div = _vector_op("v_div", 2, lambda b, x, y: b.fdiv(x, y))
    v_neg = _vector_op("v_neg", 1, lambda b, x: b.fneg(x))
    v_fma = _vector_op("v_fma", 3, lambda b, x, y, z: _call(b, "llvm.fma.v4f64", x, y, z))
    v_floor = _vector_op("v_floor", 1, lambda b, x: _call(b, "llvm.floor.v4f64", x))
    v_abs = _vector_op("v_abs", 1, lambda b, x: _call(b, "llvm.fabs.v4f64", x))
    v_if_gt = _vector_op("v_if_gt", 4, _select(">"))  # p > q ? x : y, lane by lane (no: NaN)
    v_if_lt = _vector_op("v_if_lt", 4, _select("<"))
    v_if_eq = _vector_op("v_if_eq", 4, _select("=="))
    v_pow2 = _vector_op("v_pow2", 1, _pow2)  # (without the int conversions AVX2 lacks)
    v_exponent = _vector_op("v_exponent", 1, _exponent)
    v_mantissa = _vector_op("v_mantissa", 1, _mantissa)

    def _broadcast(builder, x):
        one = builder.insert_element(ir.Constant(_V4, None), x, _LANE[0])
        zeros = ir.Constant(ir.VectorType(ir.IntType(32), 4), [0] * 4)
        return builder.shuffle_vector(one, ir.Constant(_V4, None), zeros)

    @intrinsic
    def v_splat(typingctx, x):
        """(x, x, x, x)"""

        def codegen(context, builder, signature, args):
            return _broadcast(builder, args[0])

        return VEC4(types.float64), codegen

    @intrinsic
    def v_zero(typingctx):
        def codegen(context, builder, signature, args):
            return _splat(0.0)

        return VEC4(), codegen

    @intrinsic
    def v_first(typingctx, x):
        """(x, 0, 0, 0): a 4-wide epilogue's partial sums, started from the main loop's sum."""

        def codegen(context, builder, signature, args):
            return builder.insert_element(_splat(0.0), args[0], _LANE[0])

        return VEC4(types.float64), codegen

    @intrinsic
    def v_sum(typingctx, x):
        """(x0 + x2) + (x1 + x3): how the vectorised loops summed their lanes at the end."""

        def codegen(context, builder, signature, args):
            lane = [builder.extract_element(args[0], k) for k in _LANE]
            return builder.fadd(builder.fadd(lane[0], lane[2]), builder.fadd(lane[1], lane[3]))

        return types.float64(VEC4), codegen

    def _address(context, builder, arrty, arr, indices):
        """The address of ``arr[indices]`` (1-d or 2-d, C-contiguous; no bounds or wraparound
        checks: the fits index only what they allocated)."""
        array = context.make_array(arrty)(context, builder, arr)
        at = indices[-1]
        if len(indices) == 2:
            width = cgutils.unpack_tuple(builder, array.shape, 2)[1]
            at = builder.add(builder.mul(indices[0], width), at)
        return builder.gep(array.data, [at])

    def _lanes(context, builder, arrty, arr, indices):
        return builder.bitcast(_address(context, builder, arrty, arr, indices), _V4.as_pointer())

    @intrinsic
    def v_load(typingctx, a, i):
        """a[i:i + 4]"""

        def codegen(context, builder, signature, args):
            return builder.load(
                _lanes(context, builder, signature.args[0], args[0], args[1:]), align=8
            )

        return VEC4(a, i), codegen

    @intrinsic
    def v_load2(typingctx, a, r, i):
        """a[r, i:i + 4]"""

        def codegen(context, builder, signature, args):
            return builder.load(
                _lanes(context, builder, signature.args[0], args[0], args[1:]), align=8
            )

        return VEC4(a, r, i), codegen

    @intrinsic
    def v_store(typingctx, a, i, x):
        """a[i:i + 4] = x"""

        def codegen(context, builder, signature, args):
            ptr = _lanes(context, builder, signature.args[0], args[0], args[1:2])
            builder.store(args[2], ptr, align=8)
            return context.get_dummy_value()

        return types.none(a, i, VEC4), codegen

    @intrinsic
    def v_store2(typingctx, a, r, i, x):
        """a[r, i:i + 4] = x"""

        def codegen(context, builder, signature, args):
            ptr = _lanes(context, builder, signature.args[0], args[0], args[1:3])
            builder.store(args[3], ptr, align=8)
            return context.get_dummy_value()

        return types.none(a, r, i, VEC4), codegen

    @intrinsic
    def v_bcast(typingctx, a, i):
        """(a[i], a[i], a[i], a[i])"""

        def codegen(context, builder, signature, args):
            ptr = _address(context, builder, signature.args[0], args[0], args[1:])
            return _broadcast(builder, builder.load(ptr, align=8))

        return VEC4(a, i), codegen

    # ---- the fits --------------------------------------------------------------------------------
    # Compiled without numba's reference counting (``_nrt``): these take views only, and a view's
    # reference count costs as much as a short loop. Small helpers are inlined by numba, so that
    # their loops sit in the fit's own (the larger ones LLVM inlines as it sees fit).
    _OPS = dict(fastmath=_ORDER, nogil=True, error_model="numpy", _nrt=False, inline="always")
    _PASS = dict(fastmath=_ORDER, nogil=True, error_model="numpy", _nrt=False)

    @njit(**_OPS)
    def _vmax(x, c):
        """max(x, c) lane by lane, as Python's: c where c > x, else x (NaN stays)"""
        return v_if_gt(c, x, c, x)

    @njit(**_OPS)
    def _vmin(x, c):
        return v_if_lt(c, x, c, x)

    SIG_CONSTANTS = (-EXP_LIMIT, EXP_LIMIT, LOG2E, 0.5, LN2, P0, P1, P2, Q0, Q1, Q2, Q3)

    @njit(fastmath=_ORDER, nogil=True, error_model="numpy")
    def _sig_constants():
        """``_sig``'s constants, 4 lanes each."""
        kc = np.empty(4 * len(SIG_CONSTANTS))
        for k in range(len(SIG_CONSTANTS)):
            for lane in range(4):
                kc[4 * k + lane] = SIG_CONSTANTS[k]
        return kc

    @njit(**_PASS)
    def _sig(v, kc):
        """1 / (1 + exp(-v)) as ``_sigmoid`` computes it. Its compiled form, written out: the
        reduction's two ln2 terms folded into one, the polynomials' multiply-adds fused (and 2^n
        made from n's bits without the int conversions AVX2 lacks: the same numbers). Its
        constants are read from ``kc`` (``_sig_constants``), 4 lanes each: from memory an
        operation takes them as operands, where a constant of the code took two instructions
        to load (64-bit address, broadcast) at every use in the fits' loops."""
        x = v_neg(v)
        xc = _vmin(_vmax(x, v_load(kc, 0)), v_load(kc, 4))
        n = v_floor(v_fma(xc, v_load(kc, 8), v_load(kc, 12)))
        r = v_fma(v_neg(n), v_load(kc, 16), xc)
        rr = v_mul(r, r)
        rp = v_mul(r, v_fma(v_fma(rr, v_load(kc, 20), v_load(kc, 24)), rr, v_load(kc, 28)))
        q = v_fma(v_fma(rr, v_load(kc, 32), v_load(kc, 36)), rr, v_load(kc, 40))
        q = v_fma(q, rr, v_load(kc, 44))
        num = v_if_eq(x, x, v_add(q, rp), x)  # NaN stays NaN: divergence must show
        den = v_sub(q, rp)
        return v_div(den, v_fma(v_pow2(n), num, den))

    @njit(**_PASS)
    def _ln(v):
        """log(v) for positive normal v, as ``_log`` computes it; compiled, ln2's two parts were
        folded into one and its sums regrouped, as written here."""
        e, m = v_exponent(v), v_mantissa(v)
        e = v_if_gt(m, v_splat(SQRT2), v_add(e, v_splat(1.0)), e)
        m = v_if_gt(m, v_splat(SQRT2), v_mul(m, v_splat(0.5)), m)
        f = v_add(m, v_splat(-1.0))
        s = v_div(f, v_add(m, v_splat(1.0)))
        z = v_mul(s, s)
        w = v_mul(z, z)
        odd = v_fma(v_fma(v_fma(w, v_splat(LG7), v_splat(LG5)), w, v_splat(LG3)), w, v_splat(LG1))
        even = v_fma(v_fma(w, v_splat(LG6), v_splat(LG4)), w, v_splat(LG2))
        half = v_mul(v_mul(f, f), v_splat(0.5))
        r = v_fma(odd, z, v_fma(even, w, half))
        return v_fma(r, s, v_sub(v_fma(e, v_splat(LN2), f), half))

    @njit(**_PASS)
    def _tanh_error(d, half):
        """FANN's tanh error function of the errors ``d`` (``half``: 0.5 for a tanh output, whose
        error is halved, else 1), as ``_output_gradient`` computes it."""
        dd = v_mul(d, half)
        dc = _vmin(_vmax(dd, v_splat(-TANH_ERROR_LIMIT)), v_splat(TANH_ERROR_LIMIT))
        lg = _ln(v_div(v_add(dc, v_splat(1.0)), v_sub(v_splat(1.0), dc)))
        sat = v_if_gt(dd, v_zero(), v_splat(SATURATION), v_splat(-SATURATION))
        return v_if_lt(v_abs(dd), v_splat(TANH_ERROR_LIMIT), lg, sat)

    @njit(**_OPS)
    def _sum16(a, i, n, pairs=True):
        """sum_t a[i + t], t < n, in the order of the loop the kernel had (LLVM vectorised it so):
        four 4-wide partial sums c0..c3 (lane k of c_q: the terms 16 m + 4 q + k) added (c0 + c1) +
        (c2 + c3) (``pairs``; one loop had them in a chain, ((c0 + c1) + c2) + c3) and across lanes
        (``v_sum``); then a 4-wide epilogue from that sum in lane 0; then the rest one by one."""
        m = n - n % 16
        s = 0.0
        if m > 0:
            c0 = c1 = c2 = c3 = v_zero()
            for t in range(i, i + m, 16):
                c0, c1 = v_add(v_load(a, t), c0), v_add(v_load(a, t + 4), c1)
                c2, c3 = v_add(v_load(a, t + 8), c2), v_add(v_load(a, t + 12), c3)
            c = (
                v_add(v_add(c0, c1), v_add(c2, c3))
                if pairs
                else v_add(v_add(v_add(c0, c1), c2), c3)
            )
            s = v_sum(c)
        m4 = n - n % 4
        if m4 > m:
            e = v_first(s)
            for t in range(i + m, i + m4, 4):
                e = v_add(v_load(a, t), e)
            s = v_sum(e)
            m = m4
        for t in range(i + m, i + n):
            s = s + a[t]
        return s

    @njit(**_OPS)
    def _dot16_main(a, b, m):
        """The 16-wide part of ``_dot16(a, 0, b, 0, n)``, m = n - n % 16 > 0."""
        c0 = c1 = c2 = c3 = v_zero()
        for t in range(0, m, 16):
            c0 = v_fma(v_load(a, t), v_load(b, t), c0)
            c1 = v_fma(v_load(a, t + 4), v_load(b, t + 4), c1)
            c2 = v_fma(v_load(a, t + 8), v_load(b, t + 8), c2)
            c3 = v_fma(v_load(a, t + 12), v_load(b, t + 12), c3)
        return v_sum(v_add(v_add(c0, c1), v_add(c2, c3)))

    @njit(**_OPS)
    def _dot16(a, b, n):
        """sum_t a[t] b[t], t < n, each term fused into its partial sum, in ``_sum16``'s order
        (lanes combined in pairs)."""
        m = n - n % 16
        s = _dot16_main(a, b, m) if m > 0 else 0.0
        m4 = n - n % 4
        if m4 > m:
            e = v_first(s)
            for t in range(m, m4, 4):
                e = v_fma(v_load(a, t), v_load(b, t), e)
            s = v_sum(e)
            m = m4
        for t in range(m, n):
            s = fma(a[t], b[t], s)
        return s

    @njit(**_OPS)
    def _dz(ws, j, g, w2, lo, hi, t):
        """dL/dz of hidden unit j at samples t..t + 3: (g w2) (s - s^2), s clipped to [lo, hi]
        in the derivative, the latter fused."""
        sc = _vmin(_vmax(v_load2(ws, j, t), lo), hi)
        return v_mul(v_mul(v_load(g, t), w2), v_fma(v_neg(sc), sc, sc))

    @njit(**_OPS)
    def _hidden8(ws, j, g, w2, lo, hi, xt, z, n):
        """Hidden unit j's gradient on 4 inputs without LeCun units: sum_t dz_t x_i[t] for each
        input and sum_t dz_t, in the order of the fused loop the kernel had for them: two 4-wide
        partial sums per sum (lane k of c_q: the terms 8 m + 4 q + k), added and summed across
        lanes, no epilogue; then the rest one by one (its dz through the row ``z``)."""
        m = n - n % 8
        r0 = r1 = r2 = r3 = rb = 0.0
        if m > 0:
            a0 = a1 = a2 = a3 = ab = b0 = b1 = b2 = b3 = bb = v_zero()
            for t in range(0, m, 8):
                z0, z1 = _dz(ws, j, g, w2, lo, hi, t), _dz(ws, j, g, w2, lo, hi, t + 4)
                a0, b0 = v_fma(z0, v_load2(xt, 0, t), a0), v_fma(z1, v_load2(xt, 0, t + 4), b0)
                a1, b1 = v_fma(z0, v_load2(xt, 1, t), a1), v_fma(z1, v_load2(xt, 1, t + 4), b1)
                a2, b2 = v_fma(z0, v_load2(xt, 2, t), a2), v_fma(z1, v_load2(xt, 2, t + 4), b2)
                a3, b3 = v_fma(z0, v_load2(xt, 3, t), a3), v_fma(z1, v_load2(xt, 3, t + 4), b3)
                ab, bb = v_add(z0, ab), v_add(z1, bb)
            r0, r1 = v_sum(v_add(a0, b0)), v_sum(v_add(a1, b1))
            r2, r3, rb = v_sum(v_add(a2, b2)), v_sum(v_add(a3, b3)), v_sum(v_add(ab, bb))
        for t in range(m, n, 4):
            v_store(z, t, _dz(ws, j, g, w2, lo, hi, t))
        for t in range(m, n):
            zt = z[t]
            r0, r1 = fma(zt, xt[0, t], r0), fma(zt, xt[1, t], r1)
            r2, r3, rb = fma(zt, xt[2, t], r2), fma(zt, xt[3, t], r3), zt + rb
        return r0, r1, r2, r3, rb

    @njit(**_OPS)
    def _dots4(xt, i, z, n):
        """``_dot16`` of rows i..i + 3 of ``xt`` with ``z``; their epilogues and rests side by
        side."""
        m = n - n % 16
        s0 = s1 = s2 = s3 = 0.0
        if m > 0:
            s0 = _dot16_main(xt[i], z, m)
            s1 = _dot16_main(xt[i + 1], z, m)
            s2 = _dot16_main(xt[i + 2], z, m)
            s3 = _dot16_main(xt[i + 3], z, m)
        m4 = n - n % 4
        if m4 > m:
            e0, e1, e2, e3 = v_first(s0), v_first(s1), v_first(s2), v_first(s3)
            for t in range(m, m4, 4):
                zt = v_load(z, t)
                e0, e1 = v_fma(v_load2(xt, i, t), zt, e0), v_fma(v_load2(xt, i + 1, t), zt, e1)
                e2, e3 = v_fma(v_load2(xt, i + 2, t), zt, e2), v_fma(v_load2(xt, i + 3, t), zt, e3)
            s0, s1, s2, s3 = v_sum(e0), v_sum(e1), v_sum(e2), v_sum(e3)
        for t in range(m4, n):
            zt = z[t]
            s0, s1 = fma(xt[i, t], zt, s0), fma(xt[i + 1, t], zt, s1)
            s2, s3 = fma(xt[i + 2, t], zt, s2), fma(xt[i + 3, t], zt, s3)
        return s0, s1, s2, s3

    @njit(**_OPS)
    def _output_error(yf, wf, out, d, g, n, opts, in_order):
        """The weighted squared error of the outputs ``out`` against ``yf`` (weights ``wf``); the
        errors into ``d`` and dL/d(output input) into ``g`` (8 lanes at a time: rows padded to
        a multiple of 8), as ``_output_gradient`` computes them. The sum's order: ``_dot16``'s,
        or one by one where that loop did not vectorise (``in_order``: ``_output_gradient`` wrote
        its gradient within 128 bytes after its outputs, and LLVM's overlap check sent it to the
        scalar loop)."""
        squash, tanh_error = (opts & SQUASH) != 0, (opts & TANH_ERROR) != 0
        clip = v_splat(CLIP if opts & CLIPPED else np.inf)
        half, one = v_splat(0.5 if squash else 1.0), v_splat(1.0)
        for t in range(0, n, 8):  # (two vectors at a time: two chains for the CPU to overlap)
            u = t + 4
            o, wt, p, wu = v_load(out, t), v_load(wf, t), v_load(out, u), v_load(wf, u)
            dt, du = v_mul(v_sub(v_load(yf, t), o), wt), v_mul(v_sub(v_load(yf, u), p), wu)
            v_store(d, t, dt)
            v_store(d, u, du)
            if tanh_error:
                dt, du = v_mul(_tanh_error(dt, half), wt), v_mul(_tanh_error(du, half), wu)
            gt, gu = v_neg(dt), v_neg(du)
            if squash:  # the tanh output's derivative (1 - y^2, fused)
                yc, yd = _vmin(_vmax(o, v_neg(clip)), clip), _vmin(_vmax(p, v_neg(clip)), clip)
                gt, gu = v_mul(gt, v_fma(v_neg(yc), yc, one)), v_mul(gu, v_fma(v_neg(yd), yd, one))
            v_store(g, t, gt)
            v_store(g, u, gu)
        if not in_order:
            return _dot16(d, d, n)
        sq = 0.0
        for t in range(n):
            sq = fma(d[t], d[t], sq)
        return sq

    @njit(**_OPS)
    def _forward_samples(xt, n, th, ni, nh, opts, slope, ws, kc):
        """The network ``th``'s hidden values (rows ``ws[:nh]``) and outputs (row ``ws[nh + 1]``)
        on the inputs ``xt`` [ni, T], samples in the SIMD lanes, 8 at a time (T a multiple of 8;
        lanes past n compute what is there and are never used): the arithmetic of ``_forward``
        in its compiled order. ``slope``: the LeCun units' (1 without)."""
        squash, lecun = opts & SQUASH, opts & LECUN
        gain = math.sqrt(3.0) if lecun else 1.0
        vslope = v_splat(slope)
        a, b, c = ni * nh, ni * nh + nh, ni * nh + nh + nh
        out = ws[nh + 1]
        fused = ni == 4 and not lecun  # both worlds: one fused pass per unit
        for j in range(nh):  # hidden values s = sigmoid(k (x W1 + b1)), 8 samples at a time
            bj = v_splat(th[a + j])
            if fused:
                w0, w1 = v_splat(th[j]), v_splat(th[nh + j])
                w2, w3 = v_splat(th[2 * nh + j]), v_splat(th[3 * nh + j])
                for t in range(0, n, 8):
                    u = t + 4
                    zt = v_fma(v_load2(xt, 1, t), w1, v_fma(v_load2(xt, 0, t), w0, bj))
                    zu = v_fma(v_load2(xt, 1, u), w1, v_fma(v_load2(xt, 0, u), w0, bj))
                    zt = v_fma(v_load2(xt, 3, t), w3, v_fma(v_load2(xt, 2, t), w2, zt))
                    zu = v_fma(v_load2(xt, 3, u), w3, v_fma(v_load2(xt, 2, u), w2, zu))
                    v_store2(ws, j, t, _sig(zt, kc))
                    v_store2(ws, j, u, _sig(zu, kc))
                continue
            for t in range(0, n, 8):
                u = t + 4
                zt, zu = bj, bj
                for i in range(ni):
                    wij = v_bcast(th, i * nh + j)
                    zt, zu = v_fma(wij, v_load2(xt, i, t), zt), v_fma(wij, v_load2(xt, i, u), zu)
                v_store2(ws, j, t, _sig(v_mul(zt, vslope), kc))
                v_store2(ws, j, u, _sig(v_mul(zu, vslope), kc))
        bias = v_splat(th[c] - _sum16(th, b, nh, False) * gain)
        g2 = v_splat(2.0 * gain)
        for t in range(0, n, 8):
            u = t + 4
            o, p = bias, bias
            for j in range(nh):
                w2 = v_mul(v_bcast(th, b + j), g2)
                o, p = v_fma(v_load2(ws, j, t), w2, o), v_fma(v_load2(ws, j, u), w2, p)
            if squash:  # tanh(y) = 2 sigmoid(2y) - 1
                o = v_fma(v_splat(2.0), _sig(v_mul(v_splat(2.0), o), kc), v_splat(-1.0))
                p = v_fma(v_splat(2.0), _sig(v_mul(v_splat(2.0), p), kc), v_splat(-1.0))
            v_store(out, t, o)
            v_store(out, u, p)

    @njit(**_OPS)
    def _epoch_samples(
        xt, yf, wf, n, size, th, gr, ni, nh, opts, slope, mse_scale, ws, in_order, kc
    ):
        """One epoch's MSE (at ``th``) and gradient (into ``gr``), samples in the SIMD lanes:
        inputs ``xt`` [ni, T], targets ``yf`` and weights ``wf`` [T]; scratch ``ws`` [nh + 4, T]:
        the hidden values (a row per unit), then rows for dL/dz, the outputs, their errors and
        dL/d(output). The arithmetic of ``_forward``, ``_output_gradient`` and ``_backward``, in
        their compiled order."""
        lecun = opts & LECUN
        gain = math.sqrt(3.0) if lecun else 1.0
        lo, hi = ((1.0 - CLIP) / 2, (1.0 + CLIP) / 2) if opts & CLIPPED else (-np.inf, np.inf)
        vlo, vhi, vslope = v_splat(lo), v_splat(hi), v_splat(slope)
        a, b, c = ni * nh, ni * nh + nh, ni * nh + nh + nh
        z, out, d, g = ws[nh], ws[nh + 1], ws[nh + 2], ws[nh + 3]
        _forward_samples(xt, n, th, ni, nh, opts, slope, ws, kc)
        sq = _output_error(yf, wf, out, d, g, n, opts, in_order)
        gb2 = _sum16(g, 0, n)  # the output layer's gradient
        gr[c] = gb2
        gg = gb2 * gain
        for j in range(nh):
            gr[b + j] = fma(_dot16(ws[j], g, n), 2.0 * gain, -gg)  # h^T g
        for j in range(nh):  # the hidden layer's
            w2 = v_splat(th[b + j] * (2.0 * gain))
            if ni == 4 and not lecun:  # (slope 1)
                gr[j], gr[nh + j], gr[2 * nh + j], gr[3 * nh + j], gr[a + j] = _hidden8(
                    ws, j, g, w2, vlo, vhi, xt, z, n
                )
                continue
            for t in range(0, n, 8):  # dL/dz into a row first
                z0, z1 = _dz(ws, j, g, w2, vlo, vhi, t), _dz(ws, j, g, w2, vlo, vhi, t + 4)
                v_store(z, t, v_mul(z0, vslope))
                v_store(z, t + 4, v_mul(z1, vslope))
            four = ni - ni % 4  # inputs 4 at a time: 4 sums side by side
            for i in range(0, four, 4):
                s0, s1, s2, s3 = _dots4(xt, i, z, n)
                gr[i * nh + j], gr[(i + 1) * nh + j] = s0, s1
                gr[(i + 2) * nh + j], gr[(i + 3) * nh + j] = s2, s3
            for i in range(four, ni):
                gr[i * nh + j] = _dot16(xt[i], z, n)
            gr[a + j] = _sum16(z, 0, n)
        return sq * mse_scale / size

    @njit(**_OPS)
    def _epoch_units(
        xp, yf, wf, n, size, tp, gp, ni, opts, slope, mse_scale, ws, wr, wz, in_order, kc
    ):
        """``_epoch_samples`` for short datasets, hidden units in the SIMD lanes: inputs ``xp``
        [T, ni] (the population's rows), parameters and gradient padded rows ``tp, gp`` [ni + 3,
        hp] (W1's rows, b1, W2, then b2 alone; the padding 0, so padded units add exact zeros).
        Scratch ``ws`` [T + 2, hp]: the hidden values (a row per sample), then 2 A W2 and its
        product with the LeCun slope; ``wr`` [3, T]: the outputs, their errors and dL/d(output),
        T a multiple of 8; ``wz`` [4 T]: 4 units' dL/dz per sample. The arithmetic of the
        previous kernel's unit layout (``_epoch_lanes``, up to git 6c1c1e6) in its compiled
        order."""
        squash, lecun = opts & SQUASH, opts & LECUN
        gain = math.sqrt(3.0) if lecun else 1.0
        lo, hi = ((1.0 - CLIP) / 2, (1.0 + CLIP) / 2) if opts & CLIPPED else (-np.inf, np.inf)
        vlo, vhi, vslope = v_splat(lo), v_splat(hi), v_splat(slope)
        hp = tp.shape[1]
        vo, bo = ni + 1, ni  # rows of W2, b1
        cap = ws.shape[0] - 2
        g2, g2s = 2.0 * gain, (2.0 * gain) * slope
        for j in range(0, hp, 4):
            v2 = v_load2(tp, vo, j)
            v_store2(ws, cap, j, v_mul(v2, v_splat(g2)))
            v_store2(ws, cap + 1, j, v_mul(v2, v_splat(g2s)))
        bias = fma(-gain, _sum16(tp[vo], 0, hp), tp[ni + 2, 0])
        for t in range(n):  # hidden values
            if ni == 4:
                x0, x1 = v_splat(xp[t, 0]), v_splat(xp[t, 1])
                x2, x3 = v_splat(xp[t, 2]), v_splat(xp[t, 3])
                for j in range(0, hp, 4):
                    zj = v_fma(
                        x1, v_load2(tp, 1, j), v_fma(x0, v_load2(tp, 0, j), v_load2(tp, bo, j))
                    )
                    zj = v_fma(x3, v_load2(tp, 3, j), v_fma(x2, v_load2(tp, 2, j), zj))
                    v_store2(ws, t, j, _sig(v_mul(zj, vslope), kc))
                continue
            for j in range(0, hp, 4):
                zj = v_load2(tp, bo, j)
                for i in range(ni):
                    zj = v_fma(v_splat(xp[t, i]), v_load2(tp, i, j), zj)
                v_store2(ws, t, j, _sig(v_mul(zj, vslope), kc))
        out, d, g = wr[0], wr[1], wr[2]
        for t in range(n):
            out[t] = bias + _dot16(ws[t], ws[cap], hp)
        if squash:
            for t in range(0, n, 4):
                o = v_load(out, t)
                o = _sig(v_mul(v_splat(2.0), o), kc)
                v_store(out, t, v_fma(v_splat(2.0), o, v_splat(-1.0)))
        sq = _output_error(yf, wf, out, d, g, n, opts, in_order)
        gb2 = _sum16(g, 0, n)
        for j in range(0, hp, 4):  # each sum runs over the samples in order
            w2s = v_load2(ws, cap + 1, j)
            av, ab = v_zero(), v_zero()
            if ni == 4:  # the 4 inputs' sums in the same pass: 6 chains side by side
                a0 = a1 = a2 = a3 = v_zero()
                for t in range(n):
                    gt, sv = v_splat(g[t]), v_load2(ws, t, j)
                    sc = _vmin(_vmax(sv, vlo), vhi)
                    gz = v_mul(v_mul(gt, w2s), v_fma(v_neg(sc), sc, sc))
                    av = v_fma(sv, gt, av)
                    ab = v_add(gz, ab)
                    a0, a1 = v_fma(gz, v_splat(xp[t, 0]), a0), v_fma(gz, v_splat(xp[t, 1]), a1)
                    a2, a3 = v_fma(gz, v_splat(xp[t, 2]), a2), v_fma(gz, v_splat(xp[t, 3]), a3)
                v_store2(gp, 0, j, a0)
                v_store2(gp, 1, j, a1)
                v_store2(gp, 2, j, a2)
                v_store2(gp, 3, j, a3)
            else:
                for t in range(n):
                    gt, sv = v_splat(g[t]), v_load2(ws, t, j)
                    sc = _vmin(_vmax(sv, vlo), vhi)
                    gz = v_mul(v_mul(gt, w2s), v_fma(v_neg(sc), sc, sc))
                    av = v_fma(sv, gt, av)
                    ab = v_add(gz, ab)
                    v_store(wz, 4 * t, gz)
                four = ni - ni % 4  # inputs 4 at a time: 4 sums side by side
                for i in range(0, four, 4):
                    a0 = a1 = a2 = a3 = v_zero()
                    for t in range(n):
                        gz = v_load(wz, 4 * t)
                        a0 = v_fma(gz, v_splat(xp[t, i]), a0)
                        a1 = v_fma(gz, v_splat(xp[t, i + 1]), a1)
                        a2 = v_fma(gz, v_splat(xp[t, i + 2]), a2)
                        a3 = v_fma(gz, v_splat(xp[t, i + 3]), a3)
                    v_store2(gp, i, j, a0)
                    v_store2(gp, i + 1, j, a1)
                    v_store2(gp, i + 2, j, a2)
                    v_store2(gp, i + 3, j, a3)
                for i in range(four, ni):
                    ai = v_zero()
                    for t in range(n):
                        ai = v_fma(v_load(wz, 4 * t), v_splat(xp[t, i]), ai)
                    v_store2(gp, i, j, ai)
            v_store2(gp, vo, j, v_fma(av, v_splat(g2), v_splat(-(gb2 * gain))))  # h^T g
            v_store2(gp, bo, j, ab)
        gp[ni + 2, 0] = gb2
        return sq * mse_scale / size

    @njit(**_OPS)
    def _fann_step(gm, pm, st, w):
        """FANN's Rprop step of 4 weights ``w``: (weights, steps, gradients to keep)."""
        zero = v_zero()
        changed = v_mul(gm, pm)
        st = _vmax(st, v_splat(FANN_STEP_FLOOR))
        shrunk = _vmax(v_mul(st, v_splat(ETA_MINUS)), v_splat(STEP_MIN))
        st = v_if_lt(
            changed, zero, shrunk, _vmin(v_mul(st, v_splat(FANN_ETA_PLUS)), v_splat(STEP_MAX))
        )
        gm = v_if_lt(changed, zero, zero, gm)
        w = v_if_gt(gm, zero, v_sub(w, st), v_add(w, st))
        w = _vmin(_vmax(w, v_splat(-FANN_WEIGHT_LIMIT)), v_splat(FANN_WEIGHT_LIMIT))
        return w, st, gm

    @njit(**_OPS)
    def _irprop_step(gm, pm, st, w):
        """iRprop-'s step of 4 weights ``w``: (weights, steps, gradients to keep)."""
        zero = v_zero()
        agreement = v_mul(gm, pm)
        grown = _vmin(v_mul(st, v_splat(ETA_PLUS)), v_splat(STEP_MAX))
        shrunk = _vmax(v_mul(st, v_splat(ETA_MINUS)), v_splat(STEP_MIN))
        st = v_if_gt(agreement, zero, grown, v_if_lt(agreement, zero, shrunk, st))
        gm = v_if_lt(agreement, zero, zero, gm)
        w = v_if_gt(gm, zero, v_sub(w, st), v_if_lt(gm, zero, v_add(w, st), w))
        return w, st, gm

    @njit(**_OPS)
    def _step(theta, grad, step, prev, fann):
        """``_rprop`` on all of ``theta`` (its length a multiple of 8), 8 weights at a time."""
        for m in range(0, theta.shape[0], 8):
            k = m + 4
            g0, p0, s0, w0 = v_load(grad, m), v_load(prev, m), v_load(step, m), v_load(theta, m)
            g1, p1, s1, w1 = v_load(grad, k), v_load(prev, k), v_load(step, k), v_load(theta, k)
            if fann:
                w0, s0, g0 = _fann_step(g0, p0, s0, w0)
                w1, s1, g1 = _fann_step(g1, p1, s1, w1)
            else:
                w0, s0, g0 = _irprop_step(g0, p0, s0, w0)
                w1, s1, g1 = _irprop_step(g1, p1, s1, w1)
            v_store(theta, m, w0)
            v_store(step, m, s0)
            v_store(prev, m, g0)
            v_store(theta, k, w1)
            v_store(step, k, s1)
            v_store(prev, k, g1)

    @njit(**_PASS)
    def _pad_rows(flat, padded, rows, width, hp, into):
        """``rows`` rows of ``width`` of a parameter vector to rows of ``hp`` (``into``), or back
        (a last row of 1: b2). The padding is left as it is (``fit_agents`` zeroes it)."""
        for r in range(rows + 1):
            for j in range(width if r < rows else 1):
                if into:
                    padded[r * hp + j] = flat[r * width + j]
                else:
                    flat[r * width + j] = padded[r * hp + j]

    @njit(**_OPS)
    def _settle(err, last, n_calm, e, tolerance, min_epochs_below, epoch_cap):
        """The fit's bookkeeping after epoch ``e``: (calm epochs, ended, diverged)."""
        settled = abs(err - last) < tolerance  # False at the first epoch (NaN)
        n_calm = n_calm + 1 if settled else 0
        if not math.isfinite(err):
            return n_calm, True, True
        ended = n_calm >= 2 or (err < tolerance and e >= min_epochs_below) or e >= epoch_cap
        return n_calm, ended, False

    @njit(**_PASS)
    def _fit_samples(
        xt, yf, wf, n, size, tp, gp, sp, vp, ni, nh, opts, slope, mse_scale, ws, in_order,
        last, n_calm, e, tolerance, min_epochs_below, epoch_cap, kc,
    ):  # fmt: skip
        """One agent's fit to the end in the sample-major layout (``_epoch_samples``, then the
        Rprop step, every epoch): (epochs, last MSE, calm epochs, diverged)."""
        fann = (opts & FANN_RULE) != 0
        while True:
            err = _epoch_samples(
                xt, yf, wf, n, size, tp, gp, ni, nh, opts, slope, mse_scale, ws, in_order, kc
            )
            _step(tp, gp, sp, vp, fann)
            e += 1
            n_calm, ended, bad = _settle(
                err, last, n_calm, e, tolerance, min_epochs_below, epoch_cap
            )
            last = err
            if ended:
                return e, last, n_calm, bad

    @njit(**_PASS)
    def _fit_units(
        xp, yf, wf, n, size, t2, g2, tp, gp, sp, vp, ni, nh, opts, slope, mse_scale, wu, wr, wz,
        in_order, last, n_calm, e, tolerance, min_epochs_below, epoch_cap, kc,
    ):  # fmt: skip
        """``_fit_samples`` with hidden units in the SIMD lanes (``_epoch_units``), on padded
        rows ``t2`` (``tp`` flat) whose padding is put back to 0 after every step."""
        fann = (opts & FANN_RULE) != 0
        hp = t2.shape[1]
        while True:
            err = _epoch_units(
                xp, yf, wf, n, size, t2, g2, ni, opts, slope, mse_scale, wu, wr, wz, in_order, kc
            )
            _step(tp, gp, sp, vp, fann)  # the padding moves too
            for r in range(ni + 3):
                for j in range(nh if r < ni + 2 else 1, hp):
                    t2[r, j] = 0.0
            e += 1
            n_calm, ended, bad = _settle(
                err, last, n_calm, e, tolerance, min_epochs_below, epoch_cap
            )
            last = err
            if ended:
                return e, last, n_calm, bad

    @njit(cache=True, fastmath=_ORDER, nogil=True, error_model="numpy")
    def fit_agents(
        idx, x, y, mask, length, size, theta, step, prev, epochs, mse, calm, diverged,
        ni, nh, no, opts, mse_scale, tolerance, min_epochs_below, epoch_cap, lanes_below,
    ):  # fmt: skip
        """Fit agents ``idx`` to the end (rows of the population's arrays, in place): every
        epoch until the MSE changes by less than ``tolerance`` twice, falls below it (from
        epoch ``min_epochs_below``), turns non-finite, or ``epoch_cap`` is reached. Datasets
        shorter than ``lanes_below`` samples fit with ``_epoch_units`` (one output only), the
        others with ``_epoch_samples``; both on padded copies of the agent's parameters and Rprop
        state (rows of a multiple of 4 lanes), written back at the end."""
        d = theta.shape[1]
        cap = x.shape[1]
        cap4 = -(-cap // (2 * VECTOR)) * 2 * VECTOR  # (the sample-major loops take 8 at a time)
        hp = -(-nh // VECTOR) * VECTOR
        short = max(min(cap, lanes_below - 1), 0) if no == 1 else 0  # longest such dataset
        short4 = -(-short // (2 * VECTOR)) * 2 * VECTOR
        ws, wu = np.zeros((nh + 4, cap4)), np.zeros((short + 2, hp))
        wr, wz = np.zeros((3, short4)), np.zeros(4 * short)
        xt, yf, wf = np.zeros((ni, cap4)), np.zeros(cap4), np.zeros(cap4)
        dp = -(-max((ni + 3) * hp, d) // (2 * VECTOR)) * 2 * VECTOR  # padded parameters
        tp, sp, vp, gp = np.zeros(dp), np.zeros(dp), np.zeros(dp), np.zeros(dp)
        t2, g2 = (
            tp[: (ni + 3) * hp].reshape((ni + 3, hp)),
            gp[: (ni + 3) * hp].reshape((ni + 3, hp)),
        )
        slope = 2.0 * math.atanh(1.0 / math.sqrt(3.0)) if opts & LECUN else 1.0
        kc = _sig_constants()
        for q in range(idx.shape[0]):
            p = idx[q]
            n = length[p]
            for t in range(n):
                for i in range(ni):
                    xt[i, t] = x[p, t, i]
                yf[t] = y[p, t, 0]
                wf[t] = mask[p, t, 0]
            th, st, pv = theta[p], step[p], prev[p]
            lanes = n <= short
            for k in range(dp):  # the padding starts at 0 (and, for the units, stays there)
                tp[k], sp[k], vp[k], gp[k] = 0.0, 0.0, 0.0, 0.0
            if lanes:
                _pad_rows(th, tp, ni + 2, nh, hp, True)
                _pad_rows(st, sp, ni + 2, nh, hp, True)
                _pad_rows(pv, vp, ni + 2, nh, hp, True)
                e, last, n_calm, bad = _fit_units(
                    x[p], yf, wf, n, size[p], t2, g2, tp, gp, sp, vp, ni, nh, opts, slope,
                    mse_scale, wu, wr, wz, short < 16, mse[p], calm[p], epochs[p], tolerance,
                    min_epochs_below, epoch_cap, kc,
                )  # fmt: skip
                _pad_rows(th, tp, ni + 2, nh, hp, False)
                _pad_rows(st, sp, ni + 2, nh, hp, False)
                _pad_rows(pv, vp, ni + 2, nh, hp, False)
            else:
                tp[:d] = th
                sp[:d] = st
                vp[:d] = pv
                e, last, n_calm, bad = _fit_samples(
                    xt, yf, wf, n, size[p], tp, gp, sp, vp, ni, nh, opts, slope, mse_scale, ws,
                    cap < 16, mse[p], calm[p], epochs[p], tolerance, min_epochs_below, epoch_cap,
                    kc,
                )  # fmt: skip
                th[:] = tp[:d]
                st[:] = sp[:d]
                pv[:] = vp[:d]
            if not bad:
                for m in range(d):
                    if not math.isfinite(th[m]):
                        bad = True
                        break
            epochs[p], mse[p], calm[p], diverged[p] = e, last, n_calm, bad

    @njit(cache=True, fastmath=_ORDER, nogil=True, error_model="numpy")
    def forward_agents(idx, x, length, theta, out, ni, nh, opts):
        """Outputs ``out[q, t, 0]`` of agent ``idx[q]``'s network on its inputs ``x[q, t]``,
        ``t < length[q]``: the fits' own forward pass (``_forward_samples``)."""
        cap = -(-x.shape[1] // (2 * VECTOR)) * 2 * VECTOR
        ws, xt = np.zeros((nh + 4, cap)), np.zeros((ni, cap))
        slope = 2.0 * math.atanh(1.0 / math.sqrt(3.0)) if opts & LECUN else 1.0
        kc = _sig_constants()
        for q in range(idx.shape[0]):
            n = length[q]
            for t in range(n):
                for i in range(ni):
                    xt[i, t] = x[q, t, i]
            _forward_samples(xt, n, theta[idx[q]], ni, nh, opts, slope, ws, kc)
            for t in range(n):
                out[q, t, 0] = ws[nh + 1, t]
