"""Dynamic programming over positioner states along the seam (a ladder graph, docs/model.md §10).

Every seam point ``i`` has a set of positioner states with a value ``S_i`` (−inf where the
point is infeasible there) and the robot joint angles that weld it. A path picks one state
per point; it is admissible when, between neighbouring points, each positioner axis moves
at most its speed allows and no robot joint steps more than ``max_step``. The programme
finds the admissible path of largest Σ S_i exactly.

`grid_dp` works on a regular grid of states: the speed limit makes the predecessors of a
state a box (a window of ``w_k`` grid steps per axis), so the best predecessor is a
separable sliding-window maximum (monotone deque, linear in the number of states). The
joint-step limit is an edge constraint the window does not know; it is enforced exactly
and lazily: when the window's best predecessor also satisfies it (the common case), it is
the best admissible one; otherwise the window is searched state by state with the joint
test. `explicit_dp` takes arbitrary states per point (the refinement tube) and tests every
edge. Both are tied to an enumeration of all paths by the tests.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from weldplace.jitcache import njit
from weldplace.objective.kernel import wrap

NEG = -np.inf


class LadderResult(NamedTuple):
    path: np.ndarray  #: (n,) chosen state per point (grid: flat index), −1 where none
    total: float  #: Σ S_i of the path (−inf if none)
    dead_at: int  #: first point no admissible path reaches (−1: a path exists)
    fallback: int  #: states whose window maximum failed the joint test (searched one by one)


@njit(cache=True)
def _joints_ok(qa, qb, max_step):
    for j in range(qa.shape[0]):
        if abs(wrap(qb[j] - qa[j])) > max_step:
            return False
    return True


@njit(cache=True)
def slide_max(vals, idx, w):
    """Sliding-window maximum along the last axis: ``out[r, l] = max vals[r, l−w : l+w+1]``
    (clipped at the ends) and the ``idx`` of the element that attains it. Monotone deque,
    O(size). ``vals, idx : (R, L)``."""
    R, L = vals.shape
    out = np.empty_like(vals)
    oidx = np.empty_like(idx)
    dq = np.empty(L, np.int64)
    for r in range(R):
        head = 0
        tail = 0
        nxt = 0
        for col in range(L):
            hi = min(L - 1, col + w)
            while nxt <= hi:
                v = vals[r, nxt]
                while tail > head and vals[r, dq[tail - 1]] < v:
                    tail -= 1
                dq[tail] = nxt
                tail += 1
                nxt += 1
            while dq[head] < col - w:
                head += 1
            out[r, col] = vals[r, dq[head]]
            oidx[r, col] = idx[r, dq[head]]
    return out, oidx


def window_max(V: np.ndarray, shape: tuple, w) -> tuple[np.ndarray, np.ndarray]:
    """Box-window maximum of ``V`` (flat, grid ``shape``) with half-widths ``w`` per axis,
    separable (one `slide_max` pass per axis); returns the maxima and their flat argmax."""
    vals = V.reshape(shape)
    idx = np.arange(V.size, dtype=np.int64).reshape(shape)
    for a, wa in enumerate(w):
        if shape[a] == 1:
            continue
        v2 = np.ascontiguousarray(np.moveaxis(vals, a, -1))
        i2 = np.ascontiguousarray(np.moveaxis(idx, a, -1))
        tmp_shape = v2.shape
        m, k = slide_max(v2.reshape(-1, shape[a]), i2.reshape(-1, shape[a]), int(wa))
        vals = np.moveaxis(m.reshape(tmp_shape), -1, a)
        idx = np.moveaxis(k.reshape(tmp_shape), -1, a)
    return np.ascontiguousarray(vals).ravel(), np.ascontiguousarray(idx).ravel()


@njit(cache=True)
def _grid_step(V, M, arg, S_next, q_prev, q_next, rep, shape3, w3, max_step, out, back):
    """One point of `grid_dp`: ``out[g] = S_next[g] + max`` over admissible predecessors."""
    G = V.shape[0]
    n1, n2 = shape3[1], shape3[2]
    fallback = 0
    for g in range(G):
        s = S_next[rep[g]]
        out[g] = NEG
        back[g] = -1
        if s == NEG or M[g] == NEG:
            continue
        a = arg[g]
        qb = q_next[rep[g]]
        if _joints_ok(q_prev[rep[a]], qb, max_step):
            out[g] = M[g] + s
            back[g] = a
            continue
        fallback += 1
        c0, r = g // (n1 * n2), g % (n1 * n2)
        c1, c2 = r // n2, r % n2
        best = NEG
        bi = -1
        for i0 in range(max(0, c0 - w3[0]), min(shape3[0], c0 + w3[0] + 1)):
            for i1 in range(max(0, c1 - w3[1]), min(n1, c1 + w3[1] + 1)):
                for i2 in range(max(0, c2 - w3[2]), min(n2, c2 + w3[2] + 1)):
                    p = (i0 * n1 + i1) * n2 + i2
                    if V[p] > best and _joints_ok(q_prev[rep[p]], qb, max_step):
                        best = V[p]
                        bi = p
        if bi >= 0:
            out[g] = best + s
            back[g] = bi
    return fallback


def grid_dp(S, Q, rep, shape, windows, max_step) -> LadderResult:
    """Best admissible path over a regular grid of states.

    Parameters
    ----------
    S : (n, U)
        Value of each distinct state at each point (−inf: infeasible).
    Q : (n, U, 6) [rad]
        Robot joint angles at each distinct state and point.
    rep : (G,) int
        Distinct state of each grid state (flat index into ``shape``); several grid states
        may share one (a rotary axis a whole turn apart).
    shape : tuple of 1–3 ints
        The grid, C order.
    windows : (n − 1, k) int
        Largest move per axis between points i and i + 1, in grid steps.
    max_step : float [rad]
        Largest robot joint step between neighbouring points.
    """
    S = np.ascontiguousarray(S, dtype=float)
    Q = np.ascontiguousarray(Q, dtype=float)
    rep = np.ascontiguousarray(rep, dtype=np.int64)
    n, G = S.shape[0], rep.shape[0]
    shape3 = np.ones(3, np.int64)
    shape3[3 - len(shape) :] = shape
    back = np.full((n, G), -1, np.int64)
    V = S[0][rep].copy()
    if not np.any(V > NEG):
        return LadderResult(np.full(n, -1), NEG, 0, 0)
    fallback = 0
    out = np.empty(G)
    for i in range(1, n):
        w = np.asarray(windows[i - 1], dtype=np.int64)
        M, arg = window_max(V, tuple(shape), w)
        w3 = np.zeros(3, np.int64)
        w3[3 - len(shape) :] = w
        fallback += _grid_step(
            V, M, arg, S[i], Q[i - 1], Q[i], rep, shape3, w3, float(max_step), out, back[i]
        )
        V, out = out, V
        if not np.any(V > NEG):
            return LadderResult(np.full(n, -1), NEG, i, fallback)
    return LadderResult(_backtrack(V, back), float(V.max()), -1, fallback)


def _backtrack(V: np.ndarray, back: np.ndarray) -> np.ndarray:
    n = back.shape[0]
    path = np.empty(n, np.int64)
    path[-1] = int(np.argmax(V))
    for i in range(n - 1, 0, -1):
        path[i - 1] = back[i, path[i]]
    return path


@njit(cache=True)
def _explicit(S, P, Q, delta, max_step, back):
    n, K = S.shape
    k = P.shape[2]
    V = S[0].copy()
    W = np.empty(K)
    for i in range(1, n):
        for b in range(K):
            W[b] = NEG
            back[i, b] = -1
            if S[i, b] == NEG:
                continue
            best = NEG
            for a in range(K):
                if V[a] <= best:
                    continue
                ok = True
                for d in range(k):
                    if abs(P[i, b, d] - P[i - 1, a, d]) > delta[i - 1, d]:
                        ok = False
                        break
                if ok and _joints_ok(Q[i - 1, a], Q[i, b], max_step):
                    best = V[a]
                    back[i, b] = a
            if best > NEG:
                W[b] = best + S[i, b]
        V[:] = W
    return V


def explicit_dp(S, P, Q, delta, max_step) -> LadderResult:
    """Best admissible path over arbitrary states per point, every edge tested.

    ``S (n, K)`` values (−inf infeasible), ``P (n, K, k)`` positioner axes [rad], ``Q (n, K,
    6)`` robot joints [rad], ``delta (n − 1, k)`` largest axis move per step [rad]. O(n K²).
    """
    S = np.ascontiguousarray(S, dtype=float)
    n, K = S.shape
    back = np.full((n, K), -1, np.int64)
    V = _explicit(
        S,
        np.ascontiguousarray(P, dtype=float),
        np.ascontiguousarray(Q, dtype=float),
        np.ascontiguousarray(delta, dtype=float),
        float(max_step),
        back,
    )
    if not np.any(V > NEG):
        return LadderResult(np.full(n, -1), NEG, n - 1, 0)
    return LadderResult(_backtrack(V, back), float(V.max()), -1, 0)
