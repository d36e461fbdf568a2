"""Particle swarm optimisation, Eq. (23)–(24), and the rule the whole PSO family shares.

Shared rule (the paper gives none; DDPSO uses the same):
* positions start uniform in the box, velocities start at zero;
* each velocity component is clamped to ``±vmax_frac · (upper − lower)``;
* walls absorb: a particle leaving the box is put back on the wall and that velocity
  component is set to zero.
"""

from __future__ import annotations

import math

import numpy as np

from weldplace.optimize.base import Objective, Optimizer, State


class Swarm:
    """A global-best swarm of particles in the free variables of an `Objective`."""

    def __init__(self, X: np.ndarray):
        self.X = np.array(X, dtype=float)
        self.V = np.zeros_like(self.X)
        self.P = self.X.copy()
        self.Pf = np.full(len(self.X), np.inf)

    @property
    def size(self) -> int:
        return len(self.X)

    @property
    def best_f(self) -> float:
        return float(self.Pf.min()) if self.size else np.inf

    @property
    def best_x(self) -> np.ndarray:
        return self.P[int(np.argmin(self.Pf))]

    def move(self, rng, lo, hi, w, c1, c2, vmax_frac) -> None:
        """One velocity and position update (Eq. 23–24) with clamping and absorbing walls.

        Particles not yet evaluated (a fresh swarm) stay where they are.
        """
        if self.size == 0 or np.all(np.isinf(self.Pf)):
            return
        r1, r2 = rng.random(self.X.shape), rng.random(self.X.shape)
        g = self.best_x
        V = w * self.V + c1 * r1 * (self.P - self.X) + c2 * r2 * (g - self.X)
        vmax = vmax_frac * (hi - lo)
        V = np.clip(V, -vmax, vmax)
        X = self.X + V
        out = (X < lo) | (X > hi)
        self.X = np.clip(X, lo, hi)
        self.V = np.where(out, 0.0, V)

    def tell(self, f: np.ndarray, rel_tol: float = 0.0) -> bool:
        """Update personal bests with values of the first ``len(f)`` particles.

        Returns True if the swarm's best improved by more than ``rel_tol`` (relative).
        """
        before = self.best_f
        k = len(f)
        better = f < self.Pf[:k]
        self.P[:k][better] = self.X[:k][better]
        self.Pf[:k][better] = f[better]
        if not np.isfinite(before):
            return self.best_f < before
        return self.best_f < before - rel_tol * max(1.0, abs(before))

    def take(self, idx: np.ndarray) -> Swarm:
        """Remove particles ``idx`` and return them as a new swarm (bests kept)."""
        out = Swarm.__new__(Swarm)
        out.X, out.V, out.P, out.Pf = self.X[idx], self.V[idx], self.P[idx], self.Pf[idx]
        keep = np.setdiff1d(np.arange(self.size), idx)
        self.X, self.V, self.P, self.Pf = self.X[keep], self.V[keep], self.P[keep], self.Pf[keep]
        return out

    def add(self, other: Swarm) -> None:
        self.X = np.concatenate([self.X, other.X])
        self.V = np.concatenate([self.V, other.V])
        self.P = np.concatenate([self.P, other.P])
        self.Pf = np.concatenate([self.Pf, other.Pf])


class PSO(Optimizer):
    """Standard global-best PSO; defaults are the paper's settings (Section 4.2.1)."""

    name = "pso"

    def __init__(
        self,
        n_particles: int = 50,
        w: float = 0.5,
        c1: float = 0.5,
        c2: float = 0.5,
        vmax_frac: float = 0.2,
    ):
        self.n_particles = n_particles
        self.w = w
        self.c1 = c1
        self.c2 = c2
        self.vmax_frac = vmax_frac

    def start(self, obj: Objective, rng: np.random.Generator) -> SwarmState:
        return SwarmState(self, obj, rng)


class SwarmState(State):
    """One PSO run: the first batch is the initial swarm, each later one a move of it."""

    def __init__(self, opt: PSO, obj: Objective, rng: np.random.Generator):
        super().__init__(obj, rng)
        self.opt = opt
        self.swarm = Swarm(obj.uniform(rng, opt.n_particles))
        self._started = False

    def ask(self) -> np.ndarray:
        if self._started:
            o = self.opt
            self.swarm.move(self.rng, self.obj.lo, self.obj.hi, o.w, o.c1, o.c2, o.vmax_frac)
        return self.swarm.X

    def tell(self, X: np.ndarray, f: np.ndarray) -> None:
        self.swarm.tell(f)
        self.nit += self._started  # iterations = moves; the initial swarm is not one
        self._started = True


class SPSO2011(PSO):
    """PSO with the SPSO-2011 constants w = 1/(2 ln 2), c1 = c2 = 0.5 + ln 2 (global best)."""

    name = "spso2011"

    def __init__(
        self,
        n_particles: int = 50,
        w: float = 1.0 / (2.0 * math.log(2.0)),
        c1: float = 0.5 + math.log(2.0),
        c2: float = 0.5 + math.log(2.0),
        vmax_frac: float = 0.2,
    ):
        super().__init__(n_particles, w, c1, c2, vmax_frac)
