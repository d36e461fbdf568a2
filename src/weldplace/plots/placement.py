"""Figures of one placement: indices along the seam, the stiffness ellipsoid, the cell."""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure
from mpl_toolkits.mplot3d.art3d import Poly3DCollection

BOX_EDGES = [(c, c | b) for b in (1, 2, 4) for c in range(8) if not c & b]


def seam_profile_figure(s_mm, S, L_e, L_a2, L_a3, n_weak: int = 5, title: str = ""):
    """S, L_e [N/µm], L_a2 and L_a3 [m] along the seam [mm]; the weakest points marked."""
    fig = Figure(figsize=(10, 7), layout="constrained")
    axs = fig.subplots(3, 1, sharex=True)
    weak = np.argsort(np.where(np.isfinite(S), S, np.inf))[:n_weak]
    axs[0].plot(s_mm, S, color="k", lw=1.2, label="S = L_e / (1 + L_a)")
    axs[0].plot(s_mm[weak], S[weak], "v", color="tab:red", label=f"{n_weak} weakest points")
    axs[0].set_ylabel("S")
    axs[1].plot(s_mm, L_e, color="tab:blue", label="L_e")
    axs[1].set_ylabel("L_e [N/µm]")
    axs[2].plot(s_mm, L_a2, color="tab:orange", label="L_a2 (joint 2)")
    axs[2].plot(s_mm, L_a3, color="tab:green", label="L_a3 (joint 3)")
    axs[2].set_ylabel("force arm [m]")
    axs[2].set_xlabel("distance along the seam [mm]")
    for ax in axs:
        ax.grid(alpha=0.3)
        ax.legend(loc="best", fontsize=8)
    fig.suptitle(title or "Stability along the seam")
    return fig


def ellipsoid_figure(ell: dict, title: str = ""):
    """The Cartesian stiffness ellipsoid [N/µm] with the welding-force direction and L_e."""
    fig = Figure(figsize=(7, 6), layout="constrained")
    ax = fig.add_subplot(projection="3d")
    u, v = np.meshgrid(np.linspace(0, 2 * np.pi, 40), np.linspace(0, np.pi, 20))
    sphere = np.stack([np.cos(u) * np.sin(v), np.sin(u) * np.sin(v), np.cos(v)], axis=-1)
    pts = (sphere * ell["axes"]) @ ell["directions"].T
    ax.plot_surface(pts[..., 0], pts[..., 1], pts[..., 2], color="tab:blue", alpha=0.25, lw=0)
    for k, name in enumerate(("weakest", "middle", "stiffest")):
        d = ell["directions"][:, k] * ell["axes"][k]
        ax.plot(*np.stack([-d, d]).T, lw=1, color="grey")
        ax.text(*d, f"{name} {ell['axes'][k]:.2f}", fontsize=7)
    f = ell["force_dir"] * ell["L_e"]
    ax.quiver(0, 0, 0, *f, color="tab:red", lw=2, arrow_length_ratio=0.1)
    ax.text(*f, f"force: L_e = {ell['L_e']:.3f} N/µm", color="tab:red", fontsize=8)
    m = float(np.max(ell["axes"]))
    for setlim in (ax.set_xlim, ax.set_ylim, ax.set_zlim):
        setlim(-m, m)
    ax.set_xlabel("x [N/µm]")
    ax.set_ylabel("y [N/µm]")
    ax.set_zlabel("z [N/µm]")
    fig.suptitle(title or f"Stiffness ellipsoid at seam point {ell['point']}")
    return fig


def cell_figure(
    chains: list,
    seam: np.ndarray,
    box,
    keepout_radius: float,
    keepout_height: float,
    title: str = "",
    obstacles: list | None = None,
):
    """3D view [m]: the arm at several seam points, the placed fixture and seam, the floor,
    the robot base keep-out cylinder (the paper's Figure 14a) and the obstacles:
    ``("box", name, corners (8, 3))``, ``("cylinder", name, (x, y, base_z, radius,
    height))`` or ``("mesh", name, (vertices, faces))`` (`objective.report.obstacle_shapes`)."""
    fig = Figure(figsize=(8, 7), layout="constrained")
    ax = fig.add_subplot(projection="3d")
    for k, c in enumerate(chains):
        ax.plot(
            c[:, 0],
            c[:, 1],
            c[:, 2],
            "-o",
            ms=3,
            lw=2,
            color=f"C{k % 10}",
            label="robot at seam points" if k == 0 else None,
        )
    ax.plot(seam[:, 0], seam[:, 1], seam[:, 2], color="tab:red", lw=2.5, label="seam")
    if box is not None:
        for a, b in BOX_EDGES:
            ax.plot(
                *np.stack([box[a], box[b]]).T,
                color="tab:brown",
                lw=1,
                label="fixture" if (a, b) == BOX_EDGES[0] else None,
            )
    th = np.linspace(0, 2 * np.pi, 60)
    for z in (0.0, keepout_height):
        ax.plot(
            keepout_radius * np.cos(th),
            keepout_radius * np.sin(th),
            z,
            color="grey",
            lw=0.8,
            label="keep-out cylinder" if z == 0 else None,
        )
    for t in th[::10]:
        ax.plot(
            [keepout_radius * np.cos(t)] * 2,
            [keepout_radius * np.sin(t)] * 2,
            [0, keepout_height],
            color="grey",
            lw=0.5,
        )
    th = np.linspace(0, 2 * np.pi, 60)
    for k, (kind, name, shape) in enumerate(obstacles or []):
        color = f"C{(k + 3) % 10}"
        if kind == "mesh":
            v, f = shape
            ax.add_collection3d(Poly3DCollection(v[f], facecolor=color, edgecolor="none",
                                                 alpha=0.35, label=f"obstacle {name}"))  # fmt: skip
        elif kind == "box":
            for e, (a, b) in enumerate(BOX_EDGES):
                ax.plot(*np.stack([shape[a], shape[b]]).T, color=color, lw=1.2,
                        label=f"obstacle {name}" if e == 0 else None)  # fmt: skip
        else:
            x, y, z0, r, h = shape
            for z in (z0, z0 + h):
                ax.plot(x + r * np.cos(th), y + r * np.sin(th), z, color=color, lw=1.2,
                        label=f"obstacle {name}" if z == z0 else None)  # fmt: skip
            for t in th[::15]:
                ax.plot([x + r * np.cos(t)] * 2, [y + r * np.sin(t)] * 2, [z0, z0 + h],
                        color=color, lw=0.6)  # fmt: skip
    allpts = np.vstack([seam, *chains] + ([box] if box is not None else []))
    lo, hi = allpts.min(axis=0), allpts.max(axis=0)
    span = max(float(np.max(hi - lo)), 2 * keepout_radius) / 2 + 0.2
    mid = (lo + hi) / 2
    xx, yy = np.meshgrid(
        np.linspace(mid[0] - span, mid[0] + span, 2), np.linspace(mid[1] - span, mid[1] + span, 2)
    )
    ax.plot_surface(xx, yy, np.zeros_like(xx), color="0.85", alpha=0.3)
    ax.set_xlim(mid[0] - span, mid[0] + span)
    ax.set_ylim(mid[1] - span, mid[1] + span)
    ax.set_zlim(0, 2 * span)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")
    ax.legend(loc="upper left", fontsize=8)
    fig.suptitle(title or "Cell: robot, placed fixture and seam")
    return fig
