"""Many independent CMA-ES instances stepped together, so that one objective call serves all.

The algorithm is that of Hansen's tutorial (arXiv:1604.00772, the ``purecma`` reference
implementation of the ``cma`` package): weighted recombination of the best half,
cumulative step-size adaptation, rank-one and rank-μ covariance updates, with its default
constants. What differs is only the layout: every array carries a leading axis over ``K``
instances, so that a multistart of 32 local searches costs one batch evaluation per
iteration instead of 32 (pycma's per-iteration Python overhead, ~1 ms, would dominate a
placement evaluation of ~10 µs).

The search space is the unit box ``[0, 1]^d``; samples outside it are mirrored back in and
the mirrored points enter the update (a Lamarckian repair).
"""

from __future__ import annotations

import math

import numpy as np


def mirror(X: np.ndarray) -> np.ndarray:
    """Reflect points into ``[0, 1]`` along each coordinate (period 2)."""
    Y = np.mod(X, 2.0)
    return np.where(Y > 1.0, 2.0 - Y, Y)


class BatchCMA:
    """``K`` CMA-ES instances in ``[0, 1]^d``.

    Parameters
    ----------
    mean : (K, d)
        Start points.
    sigma : float
        Initial step size, in units of the box side.
    popsize : int
        Offspring per instance and iteration (λ).
    tolx : float
        An instance stops when ``sigma · max sqrt(diag C)`` falls below this.
    tolfun : float
        ... or when its best value over the last ``10 + 30 d / λ`` iterations improved by
        less than this, relative to ``max(1, |best|)``.
    niche : float
        ... or when its mean lies within this distance (Euclidean, over √d: a share of the
        box diagonal) of the mean of an active instance of its group with a better best
        value: two searches in one basin, of which the worse one stops (0: never).
    groups : (K,) int, optional
        Which group each instance belongs to (independent searches stepped together: the
        restarts of a multistart); instances are compared only within their group. `met`
        records, for each one stopped by ``niche``, which it met.
    """

    def __init__(
        self,
        mean: np.ndarray,
        sigma: float,
        popsize: int = 8,
        tolx: float = 1e-6,
        tolfun: float = 1e-7,
        niche: float = 0.0,
        groups: np.ndarray | None = None,
    ):
        self.mean = np.array(mean, dtype=float)
        K, d = self.mean.shape
        self.K, self.d, self.lam = K, d, int(popsize)
        mu = self.lam // 2
        w = math.log((self.lam + 1) / 2) - np.log(np.arange(1, mu + 1))
        self.weights = w / w.sum()
        self.mu = mu
        self.mueff = 1.0 / float(np.sum(self.weights**2))
        me = self.mueff
        self.cc = (4 + me / d) / (d + 4 + 2 * me / d)
        self.cs = (me + 2) / (d + me + 5)
        self.c1 = 2 / ((d + 1.3) ** 2 + me)
        self.cmu = min(1 - self.c1, 2 * (me - 2 + 1 / me) / ((d + 2) ** 2 + me))
        self.damps = 2 * me / self.lam + 0.3 + self.cs
        self.chiN = math.sqrt(d) * (1 - 1 / (4 * d) + 1 / (21 * d * d))
        self.sigma = np.full(K, float(sigma))
        self.C = np.broadcast_to(np.eye(d), (K, d, d)).copy()
        self.B = self.C.copy()
        self.D = np.ones((K, d))
        self.ps = np.zeros((K, d))
        self.pc = np.zeros((K, d))
        self.tolx, self.tolfun, self.niche = tolx, tolfun, niche
        self.best_f = np.full(K, np.inf)
        self.best_x = self.mean.copy()
        self.active = np.ones(K, dtype=bool)
        self.nit = 0
        self.evals = 0  #: offspring evaluated so far, all instances together
        self.spent = np.zeros(K, dtype=np.int64)  #: offspring evaluated per instance
        self.groups = np.zeros(K, dtype=np.int64) if groups is None else np.asarray(groups)
        #: the better instance each one met (stopped by ``niche``), -1 for none
        self.met = np.full(K, -1, dtype=np.int64)
        self._window = 10 + math.ceil(30 * d / self.lam)
        self._recent: list[np.ndarray] = []
        self._Y = np.zeros((K, self.lam, d))

    def ask(self, rng: np.random.Generator) -> np.ndarray:
        """Offspring ``(K_active, λ, d)`` of the active instances, inside the box."""
        idx = np.flatnonzero(self.active)
        Z = rng.standard_normal((len(idx), self.lam, self.d))
        BD = self.B[idx] * self.D[idx, None, :]  # B diag(D)
        Y = Z @ np.swapaxes(BD, 1, 2)  # y = B D z, each row of Z
        X = mirror(self.mean[idx, None, :] + self.sigma[idx, None, None] * Y)
        self._Y[idx] = (X - self.mean[idx, None, :]) / self.sigma[idx, None, None]
        return X

    def tell(self, X: np.ndarray, f: np.ndarray) -> None:
        """Update the active instances with their offspring ``X`` and values ``f (K_a, λ)``."""
        idx = np.flatnonzero(self.active)
        self.evals += f.size
        self.spent[idx] += f.shape[1]
        order = np.argsort(f, axis=1, kind="stable")
        fs = np.take_along_axis(f, order, axis=1)
        better = fs[:, 0] < self.best_f[idx]
        self.best_f[idx] = np.where(better, fs[:, 0], self.best_f[idx])
        self.best_x[idx] = np.where(
            better[:, None], X[np.arange(len(idx)), order[:, 0]], self.best_x[idx]
        )
        Ysel = np.take_along_axis(self._Y[idx], order[:, : self.mu, None], axis=1)
        yw = np.einsum("m,kmd->kd", self.weights, Ysel)
        self.mean[idx] = self.mean[idx] + self.sigma[idx, None] * yw
        # C^(-1/2) y_w = B D^-1 Bᵀ y_w
        B, D = self.B[idx], self.D[idx]
        invsqrt_yw = np.einsum("kij,kj->ki", B, np.einsum("kji,kj->ki", B, yw) / D)
        cs, cc, me, d = self.cs, self.cc, self.mueff, self.d
        ps = (1 - cs) * self.ps[idx] + math.sqrt(cs * (2 - cs) * me) * invsqrt_yw
        nps = np.linalg.norm(ps, axis=1)
        gen = self.nit + 1
        hsig = nps / math.sqrt(1 - (1 - cs) ** (2 * gen)) / self.chiN < 1.4 + 2 / (d + 1)
        pc = (1 - cc) * self.pc[idx] + hsig[:, None] * math.sqrt(cc * (2 - cc) * me) * yw
        c1, cmu = self.c1, self.cmu
        dh = (1 - hsig) * cc * (2 - cc)
        rank_one = np.einsum("ki,kj->kij", pc, pc)
        rank_mu = np.einsum("m,kmi,kmj->kij", self.weights, Ysel, Ysel)
        C = (1 - c1 - cmu + c1 * dh)[:, None, None] * self.C[idx] + c1 * rank_one + cmu * rank_mu
        C = 0.5 * (C + np.swapaxes(C, 1, 2))
        evals, evecs = np.linalg.eigh(C)
        evals = np.maximum(evals, 1e-20)
        self.C[idx], self.B[idx], self.D[idx] = C, evecs, np.sqrt(evals)
        self.ps[idx], self.pc[idx] = ps, pc
        self.sigma[idx] *= np.exp(np.minimum(1.0, (cs / self.damps) * (nps / self.chiN - 1)))
        self.nit = gen
        self._recent.append(self.best_f.copy())
        if len(self._recent) > self._window:
            self._recent.pop(0)
        self._update_active(idx)

    def _update_active(self, idx: np.ndarray) -> None:
        spread = self.sigma[idx] * np.max(self.D[idx], axis=1)
        stop = spread < self.tolx
        if len(self._recent) == self._window:
            scale = np.maximum(1.0, np.abs(self.best_f[idx]))
            stop |= (self._recent[0][idx] - self.best_f[idx]) < self.tolfun * scale
        self.active[idx[stop]] = False
        a = np.flatnonzero(self.active)
        if self.niche > 0.0 and len(a) > 1:
            M, g, f = self.mean[a], self.groups[a], self.best_f[a]
            sq = np.einsum("ij,ij->i", M, M)
            near = sq[:, None] + sq[None, :] - 2.0 * (M @ M.T) < self.niche**2 * self.d
            near &= g[:, None] == g[None, :]
            near &= f[:, None] > f[None, :]
            worse = near.any(axis=1)
            # the best of those it met
            self.met[a[worse]] = a[np.argmin(np.where(near, f[None, :], np.inf), axis=1)[worse]]
            self.active[a[worse]] = False
