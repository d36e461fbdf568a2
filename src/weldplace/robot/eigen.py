"""Compiled natural frequencies: the mass matrix and ``K v = ω² M v``, batched over poses.

The resonance constraint (``optimize --min-frequency-margin``) needs the lowest natural
frequencies at every seam point of every feasible placement: thousands of 6×6 problems per
population. numpy spends ~40 µs a pose on them (most of it on the mass matrix's batched
einsums); here each pose is a few hundred flops in one compiled loop, parallel over poses.

`generalized_eigvalsh` solves ``K v = λ M v`` (symmetric ``K``, symmetric positive definite
``M``) by Cholesky reduction ``M = L Lᵀ``, ``A = L⁻¹ K L⁻ᵀ``, and cyclic Jacobi rotations
on ``A`` until every off-diagonal entry is below ``JACOBI_TOL · sqrt(|a_pp a_qq|)``
(relative accuracy, Demmel & Veselić 1992). `mass_matrices` is `robot.dynamics.mass_matrix`
(the Jacobian sum over links) written per pose. The plain references are
``scipy.linalg.eigh`` and `robot.modes.natural_modes`; tests/robot/test_eigen.py ties them.
"""

from __future__ import annotations

import math

import numpy as np
from numba import prange

from weldplace.jitcache import njit

#: Jacobi stops when every |a_pq| ≤ JACOBI_TOL · sqrt(|a_pp a_qq|)
JACOBI_TOL = 1e-15
#: sweeps at most (6×6 converges in 5-7)
MAX_SWEEPS = 50
#: `margin_pcts` certifies a margin only with its bands widened by this, relative (the
#: eigenvalues of the reduction and of Jacobi agree to ~1e-14 of the largest)
CERTIFY_REL = 1e-9


@njit(cache=True)
def _cholesky(M, L):
    """``M = L Lᵀ`` (lower ``L``), in place into ``L``; False if ``M`` is not positive
    definite."""
    n = M.shape[0]
    for i in range(n):
        for j in range(i + 1):
            s = M[i, j]
            for k in range(j):
                s -= L[i, k] * L[j, k]
            if i == j:
                if not s > 0.0:
                    return False
                L[i, i] = math.sqrt(s)
            else:
                L[i, j] = s / L[j, j]
        for j in range(i + 1, n):
            L[i, j] = 0.0
    return True


@njit(cache=True)
def _forward(L, B):
    """``B ← L⁻¹ B`` for lower-triangular ``L`` (columns of ``B`` in place)."""
    n = L.shape[0]
    for c in range(B.shape[1]):
        for i in range(n):
            s = B[i, c]
            for k in range(i):
                s -= L[i, k] * B[k, c]
            B[i, c] = s / L[i, i]


@njit(cache=True)
def jacobi_eigvalsh(A, w):
    """Eigenvalues of the symmetric ``A (n, n)`` (overwritten) into ``w (n,)``, ascending,
    by cyclic Jacobi rotations."""
    n = A.shape[0]
    for _ in range(MAX_SWEEPS):
        done = True
        for p in range(n - 1):
            for q in range(p + 1, n):
                if abs(A[p, q]) > JACOBI_TOL * math.sqrt(abs(A[p, p] * A[q, q])):
                    done = False
        if done:
            break
        for p in range(n - 1):
            for q in range(p + 1, n):
                apq = A[p, q]
                if apq == 0.0:
                    continue
                app, aqq = A[p, p], A[q, q]
                theta = (aqq - app) / (2.0 * apq)
                if abs(theta) > 1e150:
                    t = 0.5 / theta
                else:
                    t = 1.0 / (abs(theta) + math.sqrt(theta * theta + 1.0))
                    t = -t if theta < 0.0 else t
                c = 1.0 / math.sqrt(t * t + 1.0)
                s = t * c
                for k in range(n):
                    if k != p and k != q:
                        akp, akq = A[k, p], A[k, q]
                        A[k, p] = A[p, k] = c * akp - s * akq
                        A[k, q] = A[q, k] = s * akp + c * akq
                A[p, p] = app - t * apq
                A[q, q] = aqq + t * apq
                A[p, q] = A[q, p] = 0.0
    for i in range(n):
        w[i] = A[i, i]
    w.sort()


@njit(cache=True)
def _pair_eigvals(K, M, L, A, w):
    """Eigenvalues ``w`` of ``K v = λ M v`` (one pair); NaN if ``M`` is not positive
    definite. ``L``, ``A`` scratch ``(n, n)``."""
    if not _reduce(K, M, L, A):
        w[:] = np.nan
        return
    jacobi_eigvalsh(A, w)


@njit(cache=True)
def _reduce(K, M, L, A):
    """``A = L⁻¹ K L⁻ᵀ`` (symmetrised) with ``M = L Lᵀ``: the standard problem of the same
    eigenvalues; False (``A`` unset) if ``M`` is not positive definite."""
    n = K.shape[0]
    if not _cholesky(M, L):
        return False
    for i in range(n):
        for j in range(n):
            A[i, j] = K[i, j]
    _forward(L, A)  # L⁻¹ K
    for i in range(n):  # (L⁻¹ K)ᵀ = K L⁻ᵀ, K symmetric
        for j in range(i + 1, n):
            A[i, j], A[j, i] = A[j, i], A[i, j]
    _forward(L, A)  # L⁻¹ K L⁻ᵀ
    for i in range(n):
        for j in range(i + 1, n):
            A[i, j] = A[j, i] = 0.5 * (A[i, j] + A[j, i])
    return True


@njit(cache=True)
def _tridiagonalize(A, d, e, v, p):
    """Householder reduction of the symmetric ``A (n, n)`` (overwritten) to the tridiagonal
    ``d (n,)`` (diagonal), ``e (n − 1,)`` (off-diagonal) of the same eigenvalues (to
    rounding: a backward-stable reduction). ``v``, ``p (n,)`` scratch."""
    n = A.shape[0]
    for k in range(n - 2):
        d[k] = A[k, k]
        s = 0.0
        for i in range(k + 1, n):
            v[i] = A[i, k]
            s += v[i] * v[i]
        alpha = -math.sqrt(s) if v[k + 1] > 0.0 else math.sqrt(s)
        v[k + 1] -= alpha
        vv = 0.0
        for i in range(k + 1, n):
            vv += v[i] * v[i]
        e[k] = alpha
        if vv == 0.0:  # the column is already reduced
            continue
        tau = 2.0 / vv
        c = 0.0
        for i in range(k + 1, n):  # p = τ A v, then p − (τ/2)(vᵀp) v
            acc = 0.0
            for j in range(k + 1, n):
                acc += A[i, j] * v[j]
            p[i] = tau * acc
            c += v[i] * p[i]
        c *= 0.5 * tau
        for i in range(k + 1, n):
            p[i] -= c * v[i]
        for i in range(k + 1, n):  # A ← H A H = A − v pᵀ − p vᵀ
            for j in range(k + 1, n):
                A[i, j] -= v[i] * p[j] + p[i] * v[j]
    d[n - 2], d[n - 1], e[n - 2] = A[n - 2, n - 2], A[n - 1, n - 1], A[n - 1, n - 2]


@njit(cache=True, inline="always")
def _count_below(d, e, sigma, pivmin):
    """How many eigenvalues of the tridiagonal ``d``, ``e`` lie below ``sigma``: the
    negative pivots of ``T − σ I = L D Lᵀ`` (Sylvester; the Sturm count of LAPACK's
    ``dstebz``, backward stable, a pivot below ``pivmin`` in size taken as −``pivmin``)."""
    count = 0
    q = d[0] - sigma
    for i in range(d.shape[0]):
        if i > 0:
            q = d[i] - sigma - e[i - 1] * e[i - 1] / q
        if abs(q) < pivmin:
            q = -pivmin
        if q < 0.0:
            count += 1
    return count


@njit(cache=True)
def _margin_met(T, d, e, v, p, count, lo, hi):
    """Whether none of the lowest ``count`` eigenvalues of the symmetric ``T`` (overwritten)
    can lie in any band ``[lo[k], hi[k])`` (``hi`` may be inf), each widened by
    `CERTIFY_REL` of itself and of ``T``'s Frobenius norm: the number of eigenvalues below
    both ends (`_count_below` on its tridiagonal form), capped at ``count``, is the same."""
    _tridiagonalize(T, d, e, v, p)
    n = d.shape[0]
    big = 0.0
    for i in range(n):
        big += d[i] * d[i] + (2.0 * e[i] * e[i] if i < n - 1 else 0.0)
    slack = CERTIFY_REL * math.sqrt(big)
    pivmin = 1e-290 * max(1.0, big)
    for k in range(lo.shape[0]):
        below = min(_count_below(d, e, lo[k] * (1.0 - CERTIFY_REL) - slack, pivmin), count)
        if below == count:
            continue
        if not math.isfinite(hi[k]):
            return False
        if min(_count_below(d, e, hi[k] * (1.0 + CERTIFY_REL) + slack, pivmin), count) != below:
            return False
    return True


@njit(cache=True, parallel=True)
def generalized_eigvalsh(K, M):
    """Eigenvalues ``(m, n)``, ascending, of ``K[i] v = λ M[i] v`` for ``K, M (m, n, n)``:
    ``K`` symmetric, ``M`` symmetric positive definite (NaN where it is not)."""
    m, n = M.shape[0], M.shape[1]
    w = np.empty((m, n))
    for i in prange(m):
        L = np.empty((n, n))
        A = np.empty((n, n))
        _pair_eigvals(K[i], M[i], L, A, w[i])
    return w


#: poses whose mass matrices `_mass_rows` builds together (rows of this many)
BLOCK = 32


@njit(cache=True)
def _mass_rows(q, a, b, base, origins, axes, mass, com, G, Mr, W):
    """`robot.dynamics.mass_matrix` of the poses ``q[a:b]`` (at most `BLOCK`) into ``Mr (6,
    6, BLOCK)``, pose ``a + t`` in column ``t``: the frames ``T_j = T_{j-1} · origin_j ·
    Rot(axis_j, q_j)``, each link's axis, centre and rotated inertia factor, then
    ``M = Σ_i m_i J_vᵀ J_v + (J_ω G)ᵀ (J_ω G)``, each step over the block's poses in a loop
    that vectorises (rows of poses, the pose last: the margins of a search 1.6× faster than
    pose by pose, the same values bit for bit; tests/robot/test_eigen.py ties it to numpy).
    ``W`` is the scratch of `_rows_scratch`: frames' rows 0-2 ``(7, 12, BLOCK)`` (T[0] the
    base), the rotation, the transform, the axes, centres and rotated inertias, the link
    Jacobian's rows, cos/sin."""
    n, B = q.shape[1], b - a
    T, R, A, z, cc, RG, jv, bw, cs = W
    for e in range(12):
        v = base[e // 4, e % 4]
        for t in range(B):
            T[0, e, t] = v
    for j in range(n):
        x, y, w = axes[j, 0], axes[j, 1], axes[j, 2]
        for t in range(B):  # libm (does not vectorise)
            cs[0, t], cs[1, t] = math.cos(q[a + t, j]), math.sin(q[a + t, j])
        for t in range(B):  # the rotation by q about the unit axis (x, y, w)
            c, sn = cs[0, t], cs[1, t]
            v = 1.0 - c
            R[0, t], R[1, t], R[2, t] = c + x * x * v, x * y * v - w * sn, x * w * v + y * sn
            R[3, t], R[4, t], R[5, t] = y * x * v + w * sn, c + y * y * v, y * w * v - x * sn
            R[6, t], R[7, t], R[8, t] = w * x * v - y * sn, w * y * v + x * sn, c + w * w * v
        for r in range(3):
            o0, o1, o2, o3 = origins[j, r, 0], origins[j, r, 1], origins[j, r, 2], origins[j, r, 3]
            for k in range(3):
                for t in range(B):
                    A[4 * r + k, t] = o0 * R[k, t] + o1 * R[3 + k, t] + o2 * R[6 + k, t]
            for t in range(B):
                A[4 * r + 3, t] = o3
        Tp, Tj = T[j], T[j + 1]
        for r in range(3):  # T_j = T_{j-1} A, rows 0-2 (A's last row 0 0 0 1, as written there)
            for k in range(4):
                last = 1.0 if k == 3 else 0.0
                for t in range(B):
                    Tj[4 * r + k, t] = (
                        Tp[4 * r, t] * A[k, t]
                        + Tp[4 * r + 1, t] * A[4 + k, t]
                        + Tp[4 * r + 2, t] * A[8 + k, t]
                        + Tp[4 * r + 3, t] * last
                    )
        for r in range(3):
            g0, g1, g2 = com[j, 0], com[j, 1], com[j, 2]
            for t in range(B):
                t0, t1, t2 = Tj[4 * r, t], Tj[4 * r + 1, t], Tj[4 * r + 2, t]
                z[j, r, t] = t0 * x + t1 * y + t2 * w
                cc[j, r, t] = Tj[4 * r + 3, t] + t0 * g0 + t1 * g1 + t2 * g2
        for r in range(3):
            for k in range(3):
                h0, h1, h2 = G[j, 0, k], G[j, 1, k], G[j, 2, k]
                for t in range(B):
                    RG[j, 3 * r + k, t] = (
                        Tj[4 * r, t] * h0 + Tj[4 * r + 1, t] * h1 + Tj[4 * r + 2, t] * h2
                    )
    for j in range(n):
        for k in range(n):
            for t in range(B):
                Mr[j, k, t] = 0.0
    for i in range(n):  # link i: moved by joints 0..i
        for j in range(i + 1):
            Tq = T[j + 1]
            for t in range(B):
                d0 = cc[i, 0, t] - Tq[3, t]
                d1 = cc[i, 1, t] - Tq[7, t]
                d2 = cc[i, 2, t] - Tq[11, t]
                z0, z1, z2 = z[j, 0, t], z[j, 1, t], z[j, 2, t]
                jv[j, 0, t] = z1 * d2 - z2 * d1
                jv[j, 1, t] = z2 * d0 - z0 * d2
                jv[j, 2, t] = z0 * d1 - z1 * d0
                for k in range(3):
                    bw[j, k, t] = z0 * RG[i, k, t] + z1 * RG[i, 3 + k, t] + z2 * RG[i, 6 + k, t]
        for j in range(i + 1):
            for k in range(j + 1):
                mi = mass[i]
                for t in range(B):
                    p0, p1, p2 = jv[j, 0, t] * jv[k, 0, t], jv[j, 1, t] * jv[k, 1, t], jv[
                        j, 2, t] * jv[k, 2, t]  # fmt: skip
                    s = mi * (p0 + p1 + p2)
                    p0, p1, p2 = bw[j, 0, t] * bw[k, 0, t], bw[j, 1, t] * bw[k, 1, t], bw[
                        j, 2, t] * bw[k, 2, t]  # fmt: skip
                    s += p0 + p1 + p2
                    Mr[j, k, t] += s
    for j in range(n):
        for k in range(j):
            for t in range(B):
                Mr[k, j, t] = Mr[j, k, t]


@njit(cache=True)
def _rows_scratch(n):
    """Scratch of `_mass_rows` for ``n`` joints and `BLOCK` poses, and its ``Mr``."""
    B = BLOCK
    W = (np.empty((n + 1, 12, B)), np.empty((9, B)), np.empty((12, B)), np.empty((n, 3, B)),
         np.empty((n, 3, B)), np.empty((n, 9, B)), np.empty((n, 3, B)), np.empty((n, 3, B)),
         np.empty((2, B)))  # fmt: skip
    return W, np.empty((n, n, B))


@njit(cache=True, parallel=True)
def mass_matrices(q, base, origins, axes, mass, com, G):
    """Mass matrices ``(m, 6, 6)`` [kg·m²] at poses ``q (m, 6)`` [rad] (`_mass_rows`)."""
    m, n = q.shape[0], q.shape[1]
    out = np.empty((m, n, n))
    for blk in prange((m + BLOCK - 1) // BLOCK):
        W, Mr = _rows_scratch(n)
        a, b = blk * BLOCK, min(m, (blk + 1) * BLOCK)
        _mass_rows(q, a, b, base, origins, axes, mass, com, G, Mr, W)
        for i in range(a, b):
            for j in range(n):
                for k in range(n):
                    out[i, j, k] = Mr[j, k, i - a]
    return out


@njit(cache=True)
def _pose_scratch(stiffness):
    """Scratch of one pose's frequencies for ``n = len(stiffness)`` joints: ``M``, the
    diagonal ``K``, and the ``L``, ``A``, ``w`` of `_pair_eigvals`."""
    n = stiffness.shape[0]
    K = np.zeros((n, n))
    for j in range(n):
        K[j, j] = stiffness[j]
    return np.empty((n, n)), K, np.empty((n, n)), np.empty((n, n)), np.empty(n)


@njit(cache=True, parallel=True)
def lowest_frequencies(q, stiffness, base, origins, axes, mass, com, G, count):
    """The lowest ``count`` natural frequencies ``(m, count)`` [Hz], ascending, at poses
    ``q (m, 6)`` [rad] of the flexible-joint model ``diag(stiffness) v = ω² M(q) v``; NaN
    where ``q`` is not finite."""
    m, n = q.shape[0], q.shape[1]
    f = np.empty((m, count))
    for blk in prange((m + BLOCK - 1) // BLOCK):
        Mi, K, L, S, w = _pose_scratch(stiffness)
        W, Mr = _rows_scratch(n)
        a, b = blk * BLOCK, min(m, (blk + 1) * BLOCK)
        _mass_rows(q, a, b, base, origins, axes, mass, com, G, Mr, W)
        for i in range(a, b):
            finite = True
            for j in range(n):
                finite &= np.isfinite(q[i, j])
            if not finite:
                f[i, :] = np.nan
                continue
            _column(Mr, i - a, Mi)
            _pair_eigvals(K, Mi, L, S, w)
            for k in range(count):
                f[i, k] = math.sqrt(max(w[k], 0.0)) / (2.0 * math.pi)
    return f


@njit(cache=True, inline="always")
def _column(Mr, t, M):
    """``M (n, n)`` = the mass matrix of column ``t`` of `_mass_rows`' ``Mr``."""
    for j in range(M.shape[0]):
        for k in range(M.shape[1]):
            M[j, k] = Mr[j, k, t]


@njit(cache=True, parallel=True, error_model="numpy")
def margin_pcts(q, stiffness, base, origins, axes, mass, com, G, count, rpm, harmonics, least,
                chunks):  # fmt: skip
    """The smallest margin [%] of the lowest ``count`` modes to the spindle harmonics
    k = 1…``harmonics`` of ``rpm`` (`robot.modes.margin` of `lowest_frequencies`, the same
    value bit for bit) at poses ``q (m, 6)`` [rad]; +inf where it is certified to be at
    least ``least`` [%] without solving for the frequencies (`_margin_met`: no eigenvalue
    among the lowest ``count`` in a band where the margin is below ``least``). NaN where
    ``q`` is not finite or ``M`` not positive definite. The poses are shared among
    ``chunks`` parallel chunks, each allocating its scratch once."""
    m, n = q.shape[0], q.shape[1]
    out = np.empty(m)
    p = least / 100.0
    fs = np.empty(harmonics)
    lo, hi = np.empty(harmonics), np.empty(harmonics)
    for k in range(harmonics):  # |k f_s − f| < p f ⟺ k f_s / (1 + p) < f < k f_s / (1 − p)
        fs[k] = (k + 1) * rpm / 60.0
        lo[k] = (2.0 * math.pi * fs[k] / (1.0 + p)) ** 2
        hi[k] = (2.0 * math.pi * fs[k] / (1.0 - p)) ** 2 if p < 1.0 else np.inf
    chunks = min(m, chunks)
    for c in prange(chunks):
        Mi, K, L, S, w = _pose_scratch(stiffness)
        W, Mr = _rows_scratch(n)
        Tc = np.empty((n, n))
        e, v, pv = np.empty(n - 1), np.empty(n), np.empty(n)
        end = (c + 1) * m // chunks
        for a in range(c * m // chunks, end, BLOCK):
            b = min(end, a + BLOCK)
            _mass_rows(q, a, b, base, origins, axes, mass, com, G, Mr, W)
            for i in range(a, b):
                _column(Mr, i - a, Mi)
                out[i] = _pose_margin(q[i], Mi, count, harmonics, least, fs, lo, hi, K, L, S,
                                      Tc, w, e, v, pv)  # fmt: skip
    return out


@njit(cache=True, error_model="numpy")
def _pose_margin(qi, Mi, count, harmonics, least, fs, lo, hi, K, L, S, Tc, w, e, v, pv):
    """`margin_pcts` at one pose ``qi (6,)`` of mass matrix ``Mi``; the arguments after
    ``K`` are scratch."""
    n = qi.shape[0]
    for j in range(n):
        if not np.isfinite(qi[j]):
            return np.nan
    if not _reduce(K, Mi, L, S):
        return np.nan
    for r in range(n):
        for k in range(n):
            Tc[r, k] = S[r, k]
    if least > 0.0 and _margin_met(Tc, w, e, v, pv, count, lo, hi):
        return np.inf
    jacobi_eigvalsh(S, w)
    best, first = np.inf, np.nan  # as margin(): the first smallest, NaN taken as inf
    for j in range(count):
        f = math.sqrt(max(w[j], 0.0)) / (2.0 * math.pi)
        for k in range(harmonics):
            r = np.abs(fs[k] - f) / f * 100.0
            x = np.inf if np.isnan(r) else r
            if (j == 0 and k == 0) or x < best:
                best, first = x, r
    return first
