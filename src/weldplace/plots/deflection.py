"""Figures of the deflection (docs/model.md §9): deviation along the seam, the Pareto front."""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure

COMPONENTS = ("feed", "lateral", "plunge")


def deviation_figure(s_mm, nominal, compensated=None, title: str = ""):
    """Deviation of the TCP in the tool frame (feed, lateral, plunge) [mm] along the seam
    [mm], nominal ``(n, 3)`` and, if given, after compensation ``(n, 3)``."""
    fig = Figure(figsize=(10, 7), layout="constrained")
    axs = fig.subplots(3, 1, sharex=True)
    for k, (ax, name) in enumerate(zip(axs, COMPONENTS, strict=True)):
        ax.plot(s_mm, nominal[:, k], color="tab:red", label="nominal path")
        if compensated is not None:
            ax.plot(s_mm, compensated[:, k], color="tab:blue", label="compensated path")
        ax.axhline(0.0, color="k", lw=0.6)
        ax.set_ylabel(f"{name} [mm]")
        ax.grid(alpha=0.3)
        ax.legend(loc="best", fontsize=8)
    axs[-1].set_xlabel("distance along the seam [mm]")
    fig.suptitle(title or "Deviation of the tool under the welding wrench (tool frame)")
    return fig


def pareto_figure(front_S, front_dev, sample_S, sample_dev, stability_best, deviation_best):
    """S_P against the largest lateral deviation [mm]: random feasible placements, the
    non-dominated front, and the two ends (each ``(S_P, deviation)``) marked."""
    fig = Figure(figsize=(8, 6), layout="constrained")
    ax = fig.add_subplot()
    ax.scatter(sample_dev, sample_S, s=4, color="0.7", label="random feasible placements")
    order = np.argsort(front_dev)
    ax.plot(
        np.asarray(front_dev)[order],
        np.asarray(front_S)[order],
        "o-",
        ms=3,
        color="tab:blue",
        label="non-dominated front",
    )
    ax.plot(
        stability_best[1],
        stability_best[0],
        "*",
        ms=14,
        color="tab:red",
        label=f"stability-optimal (S_P {stability_best[0]:.1f})",
    )
    ax.plot(
        deviation_best[1],
        deviation_best[0],
        "D",
        ms=9,
        color="tab:green",
        label=f"deviation-optimal ({deviation_best[1]:.3g} mm)",
    )
    ax.set_xlabel("largest lateral deviation along the seam [mm]")
    ax.set_ylabel("S_P")
    ax.grid(alpha=0.3)
    ax.legend(loc="best", fontsize=8)
    ax.set_title("Stability S_P against lateral deviation")
    return fig
