"""Everything the fit kernel (``nfac.engine.kernel``) compiles with numba, in this one module:
the sigmoid, the forward pass, one epoch of a fit in each of the two layouts (samples in the SIMD
lanes, ``_epoch_one``; hidden units in them, ``_epoch_lanes``), the Rprop step, and the whole fits
that call them (``fit_agents``, ``forward_agents``). ``nfac.engine.kernel`` says what holds
numerically.

One module, because numba's on-disk cache (``cache=True``) checks only the source file a
function is defined in: a cached ``fit_agents`` in another file would go on running the old
passes after an edit here (``tests/test_kernel.py`` keeps every compiled function in this file).
"""

from __future__ import annotations

import math

import numpy as np

try:  # the torch path serves machines where numba is missing or cannot compile
    import numba
    from numba import njit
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
TANH_ERROR_LIMIT = 0.9999999  # FANN's tanh error function saturates beyond
# float64 lanes of the vectors numba emits (256-bit, even on AVX-512 CPUs, which LLVM tunes for
# 256): the unit layout pads hidden units to a multiple of it (to 8: 1.1x slower at 20 units)
VECTOR = 4
# option bits of a fit
SQUASH, LECUN, CLIPPED, TANH_ERROR, FANN_RULE = 1, 2, 4, 8, 16

_FLAGS = {"reassoc", "contract", "nsz"}  # no nnan/ninf: divergence must stay visible

AVAILABLE = numba is not None


if AVAILABLE:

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
    def _epoch_one(xt, yt, wt, n, size, theta, grad, ni, nh, no, opts, mse_scale, w):
        """One epoch's MSE (at ``theta``) and gradient (into ``grad``) of one agent whose ``n``
        samples are laid out by feature: inputs ``xt [ni, T]``, targets ``yt [no, T]`` (one
        output), sample weights ``wt [T]``. Every loop runs over the samples, contiguous, so it
        vectorises. ``w`` is scratch: ``s [nh, T]``, then rows for z, the outputs, their
        gradient, the exp's 2^k bits and dL/dz."""
        squash, clipped, tanh_error = opts & SQUASH, opts & CLIPPED, opts & TANH_ERROR
        s, out, g, gz = _forward(xt, n, theta, ni, nh, opts, w)
        free = w[nh * (w.shape[0] // (3 * nh + 4)) :]  # the forward pass is done with z
        sq = _output_gradient(
            yt[0], out, wt, g, n, squash, clipped, tanh_error, free[:n], free[n : 2 * n]
        )
        _backward(xt, n, s, g, gz, theta, grad, ni, nh, opts)
        return sq / size * mse_scale

    @njit(cache=True, fastmath=_FLAGS, nogil=True, error_model="numpy")
    def _backward(xt, n, s, g, gz, theta, grad, ni, nh, opts):
        """The gradient (into ``grad``) of a loss whose derivative w.r.t. the output's input is
        ``g [n]`` (the output's derivative included), from the activations ``s`` of
        ``_forward`` on ``xt``; ``gz [n]`` is scratch. Loops over the samples, as
        ``_epoch_one``'s."""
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
    def _epoch_lanes(xp, yt, wt, n, size, tp, gp, ni, nh, hp, opts, mse_scale, w, rows, pw):
        """``_epoch_one`` for short datasets (``n`` under ``LANES_BELOW``), its loops running over
        the hidden units instead of the samples: a loop over 30 samples is mostly set-up and
        scalar remainder, one over ``hp`` units (``nh`` rounded up to a multiple of ``VECTOR``) is
        whole vectors. Inputs stay sample-major (``xp [T, ni]``, the population's own rows); the
        activations are ``s [n, hp]``. Parameters and gradient are padded rows, ``tp, gp [ni +
        3, hp]``: W1's rows, b1, W2, then b2 alone (``fit_agents`` keeps the padding at 0, so a
        padded unit adds exact zeros to the output; its gradient is never used). ``w [3, T hp]``,
        ``rows [5, T]`` and ``pw [3, hp]`` are scratch. Per-unit gradient sums run over the
        samples in order."""
        squash, clipped = opts & SQUASH, opts & CLIPPED
        tanh_error, lecun = opts & TANH_ERROR, opts & LECUN
        gain = math.sqrt(3.0) if lecun else 1.0
        slope = 2.0 * math.atanh(1.0 / math.sqrt(3.0)) if lecun else 1.0
        w1, b1, w2r = tp[:ni], tp[ni], tp[ni + 1]
        gw1, gb1, gw2 = gp[:ni], gp[ni], gp[ni + 1]
        w2, w2s, gzr = pw[0], pw[1], pw[2]
        acc = 0.0
        for j in range(hp):
            w2[j] = w2r[j] * (2.0 * gain)
            w2s[j] = w2[j] * slope
            acc += w2r[j]
        bias = tp[ni + 2, 0] - gain * acc
        z, sg, kb = w[0], w[1], w[2]
        out, g, row1, row2, row3 = rows[0], rows[1], rows[2], rows[3], rows[4, :n]
        for t in range(n):
            zr = z[t * hp : (t + 1) * hp]
            if ni == 4:  # both worlds
                x0, x1, x2, x3 = xp[t, 0], xp[t, 1], xp[t, 2], xp[t, 3]
                for j in range(hp):
                    zr[j] = (
                        b1[j] + x0 * w1[0, j] + x1 * w1[1, j] + x2 * w1[2, j] + x3 * w1[3, j]
                    ) * slope  # slope 1 without LeCun units: exact
            else:
                for j in range(hp):
                    zr[j] = b1[j]
                for i in range(ni):
                    xi = xp[t, i]
                    for j in range(hp):
                        zr[j] += xi * w1[i, j]
                for j in range(hp):
                    zr[j] *= slope
        _sigmoid(z, kb.view(np.int64), kb, sg, n * hp)
        for t in range(n):
            sr = sg[t * hp : (t + 1) * hp]
            o = 0.0
            for j in range(hp):
                o += sr[j] * w2[j]
            out[t] = bias + o
        if squash:
            for t in range(n):
                row1[t] = 2.0 * out[t]
            _sigmoid(row1, row3.view(np.int64), row3, row2, n)
            for t in range(n):
                out[t] = 2.0 * row2[t] - 1.0
        sq = _output_gradient(yt[0], out, wt, g, n, squash, clipped, tanh_error, z[:n], kb[:n])
        gb2 = 0.0
        for t in range(n):
            gb2 += g[t]
        lo, hi = ((1.0 - CLIP) / 2, (1.0 + CLIP) / 2) if clipped else (-np.inf, np.inf)
        for j in range(hp):
            gb1[j] = 0.0
            gw2[j] = 0.0
            for i in range(ni):
                gw1[i, j] = 0.0
        for t in range(n):
            gt = g[t]
            sr = sg[t * hp : (t + 1) * hp]
            if ni == 4:
                x0, x1, x2, x3 = xp[t, 0], xp[t, 1], xp[t, 2], xp[t, 3]
                for j in range(hp):
                    sv = sr[j]
                    sc = min(max(sv, lo), hi)
                    gz = gt * w2s[j] * (sc - sc * sc)
                    gw2[j] += sv * gt
                    gb1[j] += gz
                    gw1[0, j] += x0 * gz
                    gw1[1, j] += x1 * gz
                    gw1[2, j] += x2 * gz
                    gw1[3, j] += x3 * gz
            else:  # dL/dz into a row first, then one loop over the units per input (an
                # inner loop over the inputs would keep the units out of the SIMD lanes)
                for j in range(hp):
                    sv = sr[j]
                    sc = min(max(sv, lo), hi)
                    gz = gt * w2s[j] * (sc - sc * sc)
                    gw2[j] += sv * gt
                    gb1[j] += gz
                    gzr[j] = gz
                for i in range(ni):
                    xi = xp[t, i]
                    gwi = gw1[i]
                    for j in range(hp):
                        gwi[j] += xi * gzr[j]
        for j in range(hp):
            gw2[j] = gw2[j] * (2 * gain) - gb2 * gain  # h^T g
        gp[ni + 2, 0] = gb2
        return sq / size * mse_scale

    @njit(cache=True, fastmath=_FLAGS, nogil=True, error_model="numpy")
    def _rprop(theta, grad, step, prev, fann):
        """One Rprop step on every weight, written with selects (no branches) so it vectorises:
        FANN's variant (``fann``) or iRprop-, exactly as ``nfac.engine.rprop`` states them."""
        d = theta.shape[0]
        if fann:
            for m in range(d):
                gm = grad[m]
                changed = gm * prev[m] < 0
                st = max(step[m], FANN_STEP_FLOOR)
                st = max(st * ETA_MINUS, STEP_MIN) if changed else min(st * FANN_ETA_PLUS, STEP_MAX)
                gm = 0.0 if changed else gm
                step[m] = st
                w = theta[m] - st if gm > 0 else theta[m] + st
                theta[m] = min(max(w, -FANN_WEIGHT_LIMIT), FANN_WEIGHT_LIMIT)
                prev[m] = gm
        else:
            for m in range(d):
                gm = grad[m]
                agreement = gm * prev[m]
                st = step[m]
                grown = min(st * ETA_PLUS, STEP_MAX)
                shrunk = max(st * ETA_MINUS, STEP_MIN)
                st = grown if agreement > 0 else (shrunk if agreement < 0 else st)
                gm = 0.0 if agreement < 0 else gm
                step[m] = st
                w = theta[m]
                theta[m] = w - st if gm > 0 else (w + st if gm < 0 else w)
                prev[m] = gm

    @njit(cache=True, fastmath=_FLAGS, nogil=True, error_model="numpy")
    def _pad(flat, padded, ni, nh, hp, into):
        """A parameter vector (W1 [ni, nh], b1, W2, b2) to rows of ``hp`` (``into``), or back;
        the padding is left as it is (``fit_agents`` zeroes it)."""
        for r in range(ni + 2):
            for j in range(nh):
                if into:
                    padded[r * hp + j] = flat[r * nh + j]
                else:
                    flat[r * nh + j] = padded[r * hp + j]
        if into:
            padded[(ni + 2) * hp] = flat[(ni + 2) * nh]
        else:
            flat[(ni + 2) * nh] = padded[(ni + 2) * hp]

    @njit(cache=True, fastmath=_FLAGS, nogil=True, error_model="numpy")
    def fit_agents(
        idx, x, y, mask, length, size, theta, step, prev, epochs, mse, calm, diverged,
        ni, nh, no, opts, mse_scale, tolerance, min_epochs_below, epoch_cap, lanes_below,
    ):  # fmt: skip
        """Fit agents ``idx`` to the end (rows of the population's arrays, in place): every
        epoch until the MSE changes by less than ``tolerance`` twice, falls below it (from
        epoch ``min_epochs_below``), turns non-finite, or ``epoch_cap`` is reached. Datasets
        shorter than ``lanes_below`` samples fit with ``_epoch_lanes`` (one output only)."""
        d = theta.shape[1]
        cap = x.shape[1]
        w = np.zeros((3 * nh + 4) * cap)
        hp = -(-nh // VECTOR) * VECTOR
        short = max(min(cap, lanes_below - 1), 0) if no == 1 else 0  # longest such dataset
        wl, rows, pw = np.zeros((3, short * hp)), np.zeros((5, short)), np.zeros((3, hp))
        dp = (ni + 3) * hp  # padded parameter rows
        tp, sp, vp, gp = np.zeros(dp), np.zeros(dp), np.zeros(dp), np.zeros(dp)
        xt, yt, wt = np.zeros((ni, cap)), np.zeros((no, cap)), np.zeros(cap)
        grad = np.zeros(d)
        fann = (opts & FANN_RULE) != 0
        for q in range(idx.shape[0]):
            p = idx[q]
            n = length[p]
            for t in range(n):
                for i in range(ni):
                    xt[i, t] = x[p, t, i]
                for o in range(no):
                    yt[o, t] = y[p, t, o]
                wt[t] = mask[p, t, 0]
            th, st, pv = theta[p], step[p], prev[p]
            last = mse[p]
            n_calm = calm[p]
            e = epochs[p]
            bad = False
            lanes = n <= short
            if lanes:  # the fit runs on padded copies: no per-epoch re-layout
                _pad(th, tp, ni, nh, hp, True)
                _pad(st, sp, ni, nh, hp, True)
                _pad(pv, vp, ni, nh, hp, True)
            t2, g2 = tp.reshape((ni + 3, hp)), gp.reshape((ni + 3, hp))
            while True:
                if lanes:
                    err = _epoch_lanes(
                        x[p], yt, wt, n, size[p], t2, g2, ni, nh, hp, opts, mse_scale, wl, rows, pw
                    )
                    _rprop(tp, gp, sp, vp, fann)  # the padding moves too: put back to 0
                    for r in range(ni + 3):
                        for j in range(nh if r < ni + 2 else 1, hp):
                            tp[r * hp + j] = 0.0
                else:
                    err = _epoch_one(
                        xt, yt, wt, n, size[p], th, grad, ni, nh, no, opts, mse_scale, w
                    )
                    _rprop(th, grad, st, pv, fann)
                e += 1
                settled = abs(err - last) < tolerance  # False at the first epoch (NaN)
                n_calm = n_calm + 1 if settled else 0
                last = err
                if not math.isfinite(err):
                    bad = True
                    break
                if n_calm >= 2 or (err < tolerance and e >= min_epochs_below) or e >= epoch_cap:
                    break
            if lanes:
                _pad(th, tp, ni, nh, hp, False)
                _pad(st, sp, ni, nh, hp, False)
                _pad(pv, vp, ni, nh, hp, False)
            if not bad:
                for m in range(d):
                    if not math.isfinite(th[m]):
                        bad = True
                        break
            epochs[p], mse[p], calm[p], diverged[p] = e, last, n_calm, bad

    @njit(cache=True, fastmath=_FLAGS, nogil=True, error_model="numpy")
    def forward_agents(idx, x, length, theta, out, ni, nh, opts):
        """Outputs ``out[q, t, 0]`` of agent ``idx[q]``'s network on its inputs ``x[q, t]``,
        ``t < length[q]``: the fits' own forward pass."""
        cap = x.shape[1]
        w = np.zeros((3 * nh + 4) * cap)
        xt = np.zeros((ni, cap))
        for q in range(idx.shape[0]):
            n = length[q]
            for t in range(n):
                for i in range(ni):
                    xt[i, t] = x[q, t, i]
            y = _forward(xt, n, theta[idx[q]], ni, nh, opts, w)[1]
            for t in range(n):
                out[q, t, 0] = y[t]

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
