"""The workspace stability map (`objective.workspace`) as a heat map."""

from __future__ import annotations

import numpy as np
from matplotlib.colors import ListedColormap
from matplotlib.figure import Figure
from matplotlib.patches import Circle, Patch, Polygon, Rectangle
from scipy.spatial import ConvexHull

from weldplace.objective.workspace import OK_CODE, REASON_TEXT
from weldplace.stability.directions import FEEDS

#: fixed light greys of the infeasible reasons (codes of `REASONS`)
GREYS = {1: "0.96", 2: "0.74", 3: "0.68", 4: "0.58", 5: "0.86"}


def workspace_figure(m, obstacles=()) -> Figure:
    """S over the map's grid (colour), infeasible cells by reason (greys), the robot base,
    the keep-out cylinder, obstacles (``objective.report.obstacle_shapes``) and the bench.

    ``m`` is an `objective.workspace.WorkspaceMap`; axes in m.
    """
    s = m.settings
    fig = Figure(figsize=(9, 8.5), layout="constrained")
    ax = fig.add_subplot()
    codes = sorted(GREYS)
    bad = np.where(m.reason == OK_CODE, np.nan, m.reason.astype(float))
    ax.pcolormesh(
        m.u,
        m.v,
        bad,
        cmap=ListedColormap([GREYS[k] for k in codes]),
        vmin=codes[0] - 0.5,
        vmax=codes[-1] + 0.5,
        shading="nearest",
        rasterized=True,  # a vector mesh of 40 000 cells makes a 15 MB SVG
    )
    handles = []
    if np.isfinite(m.S).any():
        mesh = ax.pcolormesh(m.u, m.v, m.S, cmap="viridis", shading="nearest", rasterized=True)
        fig.colorbar(mesh, ax=ax, label="S = L_e / (1 + L_a)  [L_e in N/µm, L_a in m]")
        i, j = np.unravel_index(np.nanargmax(m.S), m.S.shape)
        (best,) = ax.plot(m.u[j], m.v[i], "r*", ms=12, label=f"S max {m.S[i, j]:.3f}")
        handles.append(best)
    for k in codes:
        n = int(np.sum(m.reason == k))
        if n:
            handles.append(Patch(color=GREYS[k], label=f"{REASON_TEXT[k]} ({n})"))
    (base,) = ax.plot(0.0, 0.0, "k+", ms=12, mew=2, label="robot base")
    handles.append(base)
    _cell(ax, m, s.get("cell", {}), obstacles, handles)
    _bench(ax, m, handles)
    fig.legend(handles=handles, loc="outside lower center", ncols=3, fontsize=8)
    ax.set_xlabel("x [m]")
    ax.set_ylabel(f"{m.axes[1]} [m]")
    ax.set_aspect("equal")
    ax.set_xlim(m.u[0], m.u[-1])
    ax.set_ylim(m.v[0], m.v[-1])
    where = f"z = {m.level:g} m" if m.plane == "xy" else f"y = {m.level:g} m"
    fig.suptitle(
        f"Workspace stability map, feed {m.feed}, tilt {m.tilt_deg:g}°, {m.plane} plane at "
        f"{where}\n{s.get('robot_name', s.get('robot', '?'))}, "
        f"configuration {s.get('configuration', '?')}",
        fontsize=10,
    )
    return fig


def _cell(ax, m, cell: dict, obstacles, handles) -> None:
    """The keep-out cylinder and the obstacles, cut by (xz) or seen from above (xy)."""
    if not cell.get("cell", False):
        return
    r, h = cell.get("keepout_radius", 0.0), cell.get("keepout_height", 0.0)
    if r > 0 and h > 0:
        if m.plane == "xy":
            patch = Circle((0.0, 0.0), r, fill=False, ls="--", ec="k", label="keep-out")
        else:
            half = np.sqrt(max(r * r - m.level * m.level, 0.0))
            patch = Rectangle((-half, 0.0), 2 * half, h, fill=False, ls="--", ec="k")
            patch.set_label("keep-out")
        if m.plane == "xy" or half > 0:
            ax.add_patch(patch)
            handles.append(patch)
    first = True
    for kind, _name, geo in obstacles:
        if kind == "mesh":  # the outline of its vertices seen in the plane
            v = np.asarray(geo[0])[:, [0, 1] if m.plane == "xy" else [0, 2]]
            patch = Polygon(v[ConvexHull(v).vertices], fill=False, ec="tab:red", hatch="//")
        elif kind == "box":
            pts = np.asarray(geo)
            poly = pts[[0, 1, 3, 2], :2] if m.plane == "xy" else pts[[0, 1, 5, 4]][:, [0, 2]]
            patch = Polygon(poly, fill=False, ec="tab:red", hatch="//")
        else:
            x, y, z0, rad, hgt = geo
            if m.plane == "xy":
                patch = Circle((x, y), rad, fill=False, ec="tab:red", hatch="//")
            else:
                patch = Rectangle((x - rad, z0), 2 * rad, hgt, fill=False, ec="tab:red", hatch="//")
        if first:
            view = "footprint" if m.plane == "xy" else "projection"
            patch.set_label(f"obstacles ({view})")
            handles.append(patch)
            first = False
        ax.add_patch(patch)


def _bench(ax, m, handles) -> None:
    """The paper's bench: marked where the plane passes through it, its four S in a box."""
    b = m.bench
    if not b:
        return
    lines = []
    for feed in FEEDS:
        S = b["S"].get(feed)
        text = "out of reach" if S is None else f"{S:.4f}"
        lines.append(f"S{feed} {text}" + ("  <- this map's feed" if feed == m.feed else ""))
    tcp = b["tcp_m"]
    head = f"bench ({tcp[0]:g}, {tcp[1]:g}, {tcp[2]:g}) m"
    if b.get("on_plane"):
        pu, pv = tcp[0], tcp[1] if m.plane == "xy" else tcp[2]
        (mark,) = ax.plot(pu, pv, "wo", mec="k", ms=8, label="bench (paper, Section 3.3)")
        handles.append(mark)
    else:
        head += ", off this plane"
    ax.text(
        0.01,
        0.99,
        "\n".join([head, *lines]),
        transform=ax.transAxes,
        fontsize=7,
        va="top",
        family="monospace",
        bbox={"fc": "white", "alpha": 0.9, "ec": "0.5"},
    )
