"""Dynamic dual particle swarm optimisation (DDPSO), Section 4.2.2 and Figure 12.

Two independent swarms share a constant total of N particles: the exploiter (starts with
all N) and the explorer (starts empty).

1. When the exploiter's best has not improved (by more than ``stall_tol``, relative) for
   ``T_s`` iterations, the explorer is
   activated with ``ΔN`` fresh particles spread uniformly over the whole domain, taken
   from the exploiter (its worst particles by personal best).
2. When both have stagnated for ``T_s`` iterations:
   * explorer worse than exploiter: the explorer is re-initialised with ``ΔN`` more
     particles than before (the exploiter shrinks, never below ``N_min``);
   * explorer better: the roles swap. The explorer becomes the exploiter with all N
     particles (the old exploiter's particles join it, personal bests kept) and a new,
     empty explorer waits for the next stagnation.

The paper gives no values for ``T_s``, ``ΔN``, ``N_min`` nor says what "stagnated"
means. Here a swarm stagnates while its best improves by no more than ``stall_tol``
(1e-4, relative) per iteration: without that, a swarm creeping up by round-off never
counts as stagnant and the explorer starts late. The defaults T_s = 5 iterations,
ΔN = 20 and N_min = 10 particles won the grid of ``benchmarks/tune_ddpso.py``
(T_s ∈ {5, 10, 20, 40} × ΔN ∈ {5, 10, 20} × N_min ∈ {10, 20}, paper swarm and budget,
10 seeds on each of curved-panel and saddle, scored by mean S_P relative to the best
found per case): score 0.883, against 0.833 for T_s = 10 and at best 0.828 for
T_s = 40. A freshly initialised explorer is evaluated where it starts before it moves;
its first evaluation counts as an improvement, so "stagnated for T_s" means T_s
iterations after that.
Movement, clamping and walls follow the PSO family's rule (`optimize.pso`). Both swarms
are evaluated in one batch each iteration.
"""

from __future__ import annotations

import numpy as np

from weldplace.errors import InputError
from weldplace.optimize.base import Objective, State
from weldplace.optimize.pso import PSO, Swarm


class DDPSO(PSO):
    """Dynamic dual PSO; swarm constants default to the paper's (N 50, w 0.5, c 0.5)."""

    name = "ddpso"

    def __init__(
        self,
        n_particles: int = 50,
        w: float = 0.5,
        c1: float = 0.5,
        c2: float = 0.5,
        vmax_frac: float = 0.2,
        T_s: int = 5,
        delta_n: int = 20,
        n_min: int = 10,
        stall_tol: float = 1e-4,
    ):
        if not 0 < delta_n < n_particles or not 0 < n_min <= n_particles - delta_n:
            raise InputError(
                f"DDPSO needs 0 < ΔN < N and 0 < N_min ≤ N − ΔN (N={n_particles}, "
                f"ΔN={delta_n}, N_min={n_min})"
            )
        if T_s < 1:
            raise InputError(f"DDPSO needs T_s ≥ 1 iteration, got {T_s}")
        super().__init__(n_particles, w, c1, c2, vmax_frac)
        self.T_s = T_s
        self.delta_n = delta_n
        self.n_min = n_min
        self.stall_tol = stall_tol

    def start(self, obj: Objective, rng: np.random.Generator) -> DualSwarmState:
        return DualSwarmState(self, obj, rng)


class DualSwarmState(State):
    """The bookkeeping of one DDPSO run: each batch is both swarms, moved (tested step by
    step). The first batch is the initial exploiter, evaluated where it starts."""

    def __init__(self, opt: DDPSO, obj: Objective, rng: np.random.Generator):
        super().__init__(obj, rng)
        self.opt = opt
        self.exploit = Swarm(obj.uniform(rng, opt.n_particles))
        self.explore = Swarm(np.empty((0, obj.dim)))
        self.explore_size = 0  # ΔN·k of the current explorer (0 = inactive)
        self.stall_exploit = 0
        self.stall_explore = 0
        self.events: list[tuple[int, str]] = []
        self._started = False

    @property
    def total(self) -> int:
        return self.exploit.size + self.explore.size

    def ask(self) -> np.ndarray:
        if self._started:
            o = self.opt
            lo, hi = self.obj.lo, self.obj.hi
            self.exploit.move(self.rng, lo, hi, o.w, o.c1, o.c2, o.vmax_frac)
            self.explore.move(self.rng, lo, hi, o.w, o.c1, o.c2, o.vmax_frac)
        return np.concatenate([self.exploit.X, self.explore.X])

    def tell(self, X: np.ndarray, f: np.ndarray) -> None:
        k = self.exploit.size
        tol = self.opt.stall_tol
        up1 = self.exploit.tell(f[:k], tol)
        up2 = self.explore.tell(f[k:], tol) if len(f) > k else False
        h = self.obj.history
        h.log("exploit_best", self.exploit.best_f)
        h.log("explore_best", self.explore.best_f)
        h.log("exploit_size", self.exploit.size)
        h.log("explore_size", self.explore.size)
        if self._started:
            self._update(up1, up2)
            self.nit += 1
        self._started = True

    def _fresh_explorer(self, size: int) -> None:
        """Explorer with ``size`` uniform particles; the exploiter gives up particles to
        keep the total at N (its worst by personal best)."""
        give = self.exploit.size - (self.opt.n_particles - size)
        if give > 0:
            worst = np.argsort(self.exploit.Pf)[::-1][:give]
            self.exploit.take(worst)
        self.explore = Swarm(self.obj.uniform(self.rng, size))
        self.explore_size = size
        self.stall_explore = 0

    def _update(self, up1: bool, up2: bool) -> None:
        """Stagnation counters and the swarms' roles after one iteration (Figure 12)."""
        o = self.opt
        self.stall_exploit = 0 if up1 else self.stall_exploit + 1
        self.stall_explore = 0 if up2 else self.stall_explore + 1
        n_it = len(self.obj.history.nfev)
        if self.explore_size == 0:
            if self.stall_exploit >= o.T_s:
                self._fresh_explorer(o.delta_n)
                self.events.append((n_it, "activate"))
        elif self.stall_exploit >= o.T_s and self.stall_explore >= o.T_s:
            if self.explore.best_f < self.exploit.best_f:
                self.explore.add(self.exploit)
                self.exploit, self.explore = self.explore, Swarm(np.empty((0, self.obj.dim)))
                self.explore_size = 0
                self.stall_exploit = 0
                self.events.append((n_it, "swap"))
            else:
                size = min(self.explore_size + o.delta_n, o.n_particles - o.n_min)
                self._fresh_explorer(size)
                self.events.append((n_it, f"reinit {size}"))
        assert self.total == o.n_particles
