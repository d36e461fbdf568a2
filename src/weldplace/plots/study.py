"""Figures of a study: convergence curves and solution sets (Figures 11 and 13)."""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure

from weldplace.cell.placement import UNITS, VARIABLES


def _series(values):
    return np.array([np.nan if v is None else v for v in values], dtype=float)


def convergence_figure(by_method: dict[str, list[dict]], best_known: float | None = None):
    """Best S_P so far against evaluations, every run, one panel per method."""
    n = len(by_method)
    fig = Figure(figsize=(10, 3.2 * n), layout="constrained")
    axs = np.atleast_1d(fig.subplots(n, 1, sharex=True))
    for ax, (m, runs) in zip(axs, by_method.items(), strict=True):
        for r in runs:
            ax.plot(r["history"]["nfev"], _series(r["history"]["S_P"]), lw=0.8, alpha=0.6)
        if best_known is not None:
            ax.axhline(best_known, color="k", ls="--", lw=0.8, label=f"best known {best_known:.2f}")
            ax.legend(loc="lower right", fontsize=8)
        ax.set_ylabel("best S_P so far")
        ax.set_title(f"{m}: {len(runs)} runs", fontsize=10)
        ax.grid(alpha=0.3)
    axs[-1].set_xlabel("objective evaluations")
    fig.suptitle("Convergence")
    return fig


def ddpso_swarms_figure(run: dict):
    """One DDPSO run: each swarm's best S_P and size per iteration (the paper's Figure 13a)."""
    h = run["history"]
    it = np.arange(1, len(h["nfev"]) + 1)
    fig = Figure(figsize=(10, 6), layout="constrained")
    ax1, ax2 = fig.subplots(2, 1, sharex=True)
    ax1.plot(it, _series(h["exploit_best"]), color="tab:blue", label="exploiter best")
    ax1.plot(it, _series(h["explore_best"]), color="tab:green", label="explorer best")
    ax1.plot(it, _series(h["S_P"]), "r--", label="overall best")
    ax1.set_ylabel("S_P")
    ax1.legend(loc="lower right", fontsize=8)
    ax2.step(it, h["exploit_size"], color="tab:blue", label="exploiter particles")
    ax2.step(it, h["explore_size"], color="tab:green", label="explorer particles")
    ax2.set_ylabel("particles")
    ax2.set_xlabel("iteration")
    ax2.legend(loc="upper right", fontsize=8)
    for ax in (ax1, ax2):
        ax.grid(alpha=0.3)
    fig.suptitle(f"DDPSO run (seed {run['seed']}): the two swarms")
    return fig


def solutions_figure(by_method: dict[str, list[dict]], free: np.ndarray):
    """Each free placement variable against the final S_P (scatter) and its spread (box),
    per method (the paper's Figures 11 b–f and 13 b–f)."""
    names = [v for v, f in zip(VARIABLES, free, strict=True) if f]
    idx = [VARIABLES.index(v) for v in names]
    fig = Figure(figsize=(3.2 * len(names), 6), layout="constrained")
    axs = fig.subplots(2, len(names), squeeze=False)
    for c, (name, i) in enumerate(zip(names, idx, strict=True)):
        data = []
        for k, (m, runs) in enumerate(by_method.items()):
            x = np.array([r["placement"][i] for r in runs])
            s = _series([r["S_P"] for r in runs])
            axs[0, c].scatter(x, s, s=14, color=f"C{k}", label=m)
            data.append(x)
        axs[1, c].boxplot(data, orientation="horizontal", tick_labels=list(by_method))
        unit = UNITS[i]
        axs[0, c].set_xlabel(f"{name} [{unit}]")
        axs[1, c].set_xlabel(f"{name} [{unit}]")
        axs[0, c].grid(alpha=0.3)
    axs[0, 0].set_ylabel("final S_P")
    axs[0, 0].legend(fontsize=8)
    fig.suptitle("Solutions of all runs")
    return fig
