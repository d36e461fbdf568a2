"""The interactive cell view as a plotly figure, and the meshes it draws solids with.

`view_figure` turns a `report.scene.Scene` into a plotly figure at the slider's start
point plus the data the page's script (`report/view.js`) needs to move every body to any
other seam point: each moving body's vertices in its own frame and each point's frame
poses. Nothing here computes a pose; it only transforms and styles.
"""

from __future__ import annotations

import html
import math

import numpy as np

#: triangles of a box whose corner ``c`` has bit ``a`` set where it lies at the upper
#: bound of axis ``a`` (the corner order of `plots.placement.BOX_EDGES`)
_QUADS = ((0, 2, 6, 4), (1, 3, 7, 5), (0, 1, 5, 4), (2, 3, 7, 6), (0, 1, 3, 2), (4, 5, 7, 6))
BOX_FACES = np.array([t for a, b, c, d in _QUADS for t in ((a, b, c), (a, c, d))])
AROUND = 16
#: frame indices of a scene's per-point poses: 0 the robot base, 1–6 the joint frames,
#: 7 the TCP (so a capsule row's frame number is its index), 8 the workpiece, 9 the
#: positioner's faceplate (a coordinated weld)
WORKPIECE = 8
FACEPLATE = 9
#: decimals kept for coordinates in the page [m]: 0.1 mm
DECIMALS = 4
#: most cells per side of a workspace map drawn as a layer (every k-th row and column)
LAYER_CELLS = 100
GROUPS = {
    "robot": "robot (links: collision capsules)",
    "skeleton": "robot (joint skeleton: no [collision] in the robot file)",
    "workpiece": "fixture",
    "positioner": "positioner (schematic)",
    "cell": "floor, keep-out, obstacles",
}


def lathe_mesh(profile, origin, direction, around: int = AROUND):
    """A solid of revolution: ``profile`` ``[(t, radius), …]`` [m] along the unit axis
    ``direction`` from ``origin``; returns vertices ``(len(profile)·around, 3)`` and
    triangles ``(F, 3)``. A radius of 0 closes an end."""
    e = np.asarray(direction, float)
    e = e / np.linalg.norm(e)
    u = np.cross(e, [1.0, 0.0, 0.0] if abs(e[0]) < 0.9 else [0.0, 1.0, 0.0])
    u /= np.linalg.norm(u)
    w = np.cross(e, u)
    phi = np.linspace(0.0, 2 * math.pi, around, endpoint=False)
    ring = np.cos(phi)[:, None] * u + np.sin(phi)[:, None] * w
    verts = np.concatenate(
        [np.asarray(origin, float) + t * e + rho * ring for t, rho in profile], axis=0
    )
    faces = []
    for j in range(len(profile) - 1):
        a, b = j * around, (j + 1) * around
        for k in range(around):
            k1 = (k + 1) % around
            faces += [(a + k, a + k1, b + k1), (a + k, b + k1, b + k)]
    return verts, np.array(faces, dtype=np.int32)


def segment_mesh(a, b, radius: float, caps: bool = False, around: int = AROUND):
    """A cylinder (flat ends) or, with ``caps``, a capsule (hemispherical ends) of
    ``radius`` [m] around the segment ``a``–``b``."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    L = float(np.linalg.norm(b - a))
    if caps:
        t = np.linspace(-math.pi / 2, 0.0, 4)
        profile = [(radius * math.sin(p), radius * math.cos(p)) for p in t]
        profile += [(L + radius * math.sin(p), radius * math.cos(p)) for p in -t[::-1]]
    else:
        profile = [(0.0, 0.0), (0.0, radius), (L, radius), (L, 0.0)]
    return lathe_mesh(profile, a, b - a, around)


def box_mesh(corners):
    """The 8 corners ``(8, 3)`` of a box as vertices and its 12 triangles."""
    return np.asarray(corners, float), BOX_FACES


def transform(T: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Points ``v (V, 3)`` in a frame whose pose is ``T (4, 4)`` → the base frame."""
    return v @ T[:3, :3].T + T[:3, 3]


def _r(a) -> list:
    """Rounded list for the page; NaN → None (JSON null)."""
    a = np.round(np.asarray(a, dtype=float), DECIMALS)
    return [None if not math.isfinite(x) else x for x in a.ravel().tolist()]


def _num(v, fmt: str) -> str:
    return "–" if v is None or not math.isfinite(v) else format(v, fmt)


def seam_of_points(scene) -> list[tuple[int, str, int, int]]:
    """Per point of ``scene``: its seam (1-based), the seam's label, the point within the
    seam (1-based) and the seam's points; a scene of one seam is seam 1 of ``n`` points."""
    seams = scene.seams or [("", 0, scene.n)]
    return [
        (k, label, i + 1, n)
        for k, (label, _start, n) in enumerate(seams, start=1)
        for i in range(n)
    ]


def hover_texts(scene) -> list[str]:
    """One line-broken text per seam point: index (of a part: the seam and the point in
    it), arc length, S, L_e, L_a2, L_a3, the deviation, the frequency margin where known,
    joint angles, the failure if any."""
    p = scene.points
    out = []
    which = seam_of_points(scene)
    for i in range(len(p["S"])):
        q = " ".join(_num(v, ".1f") for v in p["q_deg"][i])
        k, label, j, n = which[i]
        where = (
            f"seam {k} ({html.escape(label)}): point {j} of {n}" if scene.seams else
            f"point {i + 1} of {len(p['S'])}"
        )  # fmt: skip
        lines = [
            f"{where}, s = {_num(p['s_mm'][i], '.0f')} mm",
            f"S = {_num(p['S'][i], '.4f')}, L_e = {_num(p['L_e'][i], '.4f')} N/µm",
            f"L_a2 = {_num(p['L_a2'][i], '.3f')} m, L_a3 = {_num(p['L_a3'][i], '.3f')} m",
            f"lateral deviation {_num(p['dev_lateral_mm'][i], '.2f')} mm "
            f"(|Δp| {_num(p['dev_norm_mm'][i], '.2f')} mm)",
        ]
        if math.isfinite(p["margin_pct"][i]):
            lines.append(f"frequency margin {p['margin_pct'][i]:.1f} %")
        lines.append(f"q1..q6 = {q} °")
        if p["reason"][i]:  # names from user files (obstacles): text, never markup
            lines.append(f"<b>{html.escape(p['reason'][i])}</b>")
        out.append("<br>".join(lines))
    return out


def _colour_spec(label: str, values: np.ndarray, higher_better: bool) -> dict:
    from plotly.colors import get_colorscale

    finite = values[np.isfinite(values)]
    lo, hi = (float(finite.min()), float(finite.max())) if finite.size else (0.0, 1.0)
    if hi <= lo:
        hi = lo + 1e-9
    return {
        "label": label,
        "values": _r(values),
        # explicit stops: plotly.js knows no "_r" names, and the page restyles with these
        "colorscale": get_colorscale("RdYlGn" if higher_better else "RdYlGn_r"),
        "cmin": lo,
        "cmax": hi,
    }


def view_figure(scene, height: int = 720):
    """The plotly figure of ``scene`` at its start point, and the page script's data:
    ``{"n", "start", "frames", "moving", "seam", "marker", "colourings"}``."""
    import plotly.graph_objects as go

    k0 = scene.start
    F0 = scene.frames[k0]
    if not np.isfinite(F0).all():  # start where the robot stands
        ok = np.flatnonzero(np.isfinite(scene.frames).all(axis=(1, 2, 3)))
        k0 = int(ok[0]) if ok.size else k0
        F0 = scene.frames[k0]
    traces, moving, shown = [], [], set()
    for bodies in _merged(scene.bodies):
        placed, faces, colours, names, offset = [], [], [], [], 0
        for body in bodies:
            T = np.eye(4) if body.frame < 0 else F0[body.frame]
            placed.append(transform(T, body.verts) if np.isfinite(T).all() else body.verts * np.nan)
            faces.append(body.faces + offset)
            colours += [body.colour] * len(body.faces)
            names += [body.name] * len(body.verts)
            offset += len(body.verts)
        v, f, group = np.concatenate(placed), np.concatenate(faces), bodies[0].group
        traces.append(
            go.Mesh3d(
                x=_r(v[:, 0]),
                y=_r(v[:, 1]),
                z=_r(v[:, 2]),
                i=f[:, 0],
                j=f[:, 1],
                k=f[:, 2],
                facecolor=colours,
                opacity=bodies[0].opacity,
                name=GROUPS.get(group, bodies[0].name),
                legendgroup=group,
                showlegend=group not in shown,
                hovertext=names,
                hoverinfo="text",
                flatshading=False,
                lighting={"ambient": 0.55, "diffuse": 0.8, "specular": 0.2},
            )
        )
        shown.add(group)
        parts = [{"frame": b.frame, "v": _r(b.verts)} for b in bodies if b.frame >= 0]
        if parts:
            arm = group in ("robot", "skeleton")  # hidden where the robot cannot reach
            moving.append({"trace": len(traces) - 1, "parts": parts, "arm": arm})
    data = {"n": scene.n, "start": k0, "moving": moving}
    data["frames"] = [
        _r(np.concatenate([F[:, :3, :3].reshape(-1, 9), F[:, :3, 3]], axis=1))
        if np.isfinite(F).all()
        else None
        for F in scene.frames
    ]
    if len(scene.seam):
        key = next(iter(scene.colourings))
        spec = _colour_spec(*scene.colourings[key])
        # a part's seams are one trace, a gap (null) between two seams breaks its line;
        # ``index`` takes a point to its place in the trace
        starts = [start for _label, start, _n in scene.seams[1:]]
        index = [i + int(np.searchsorted(starts, i, side="right")) for i in range(scene.n)]
        gapped = np.insert(scene.seam, starts, np.nan, axis=0)
        placed = transform(F0[WORKPIECE], gapped)
        colour = np.insert(np.asarray(scene.colourings[key][1], float), starts, np.nan)
        scale = {"colorscale": spec["colorscale"], "cmin": spec["cmin"], "cmax": spec["cmax"]}
        texts = hover_texts(scene)
        for at in reversed(starts):
            texts.insert(at, "")
        traces.append(
            go.Scatter3d(
                x=_r(placed[:, 0]),
                y=_r(placed[:, 1]),
                z=_r(placed[:, 2]),
                mode="lines+markers",
                name="seam" if not scene.seams else f"seams ({len(scene.seams)}, in weld order)",
                text=texts,
                hovertemplate="%{text}<extra></extra>",
                line={"width": 6, "color": colour, **scale},
                marker={
                    "size": 3,
                    "color": colour,
                    **scale,
                    "showscale": scene.n > 1,
                    "colorbar": {"title": {"text": spec["label"]}, "len": 0.6},
                },
            )
        )
        data["seam"] = {
            "trace": len(traces) - 1,
            "parts": [{"frame": WORKPIECE, "v": _r(gapped)}],
            "index": index,
        }
        if scene.seams:  # the slider's label names the seam of the point (issue #26)
            data["seams"] = [
                {"label": label, "start": start, "n": n} for label, start, n in scene.seams
            ]
        tcp = scene.tcp
        traces.append(
            go.Scatter3d(
                x=[tcp[k0, 0]],
                y=[tcp[k0, 1]],
                z=[tcp[k0, 2]],
                mode="markers",
                name="point under the tool",
                hoverinfo="skip",
                marker={"size": 6, "color": "black", "symbol": "diamond"},
            )
        )
        data["marker"] = {"trace": len(traces) - 1, "tcp": _r(tcp)}
        data["colourings"] = {
            k: {
                **_colour_spec(*c),
                "values": _r(np.insert(np.asarray(c[1], float), starts, np.nan)),
            }
            for k, c in scene.colourings.items()
        }
        data["colour"] = key
    for layer in scene.layers:
        traces += _layer_traces(layer, go)
    for label, T in scene.triads:
        traces += _triad_traces(label, np.asarray(T, dtype=float), go)
    fig = go.Figure(traces)
    fig.update_layout(
        height=height,
        margin={"l": 0, "r": 0, "t": 10, "b": 0},
        legend={"x": 0.0, "y": 1.0, "bgcolor": "rgba(255,255,255,0.7)"},
        scene={
            "aspectmode": "data",
            "xaxis": {"title": {"text": "x [m]"}},
            "yaxis": {"title": {"text": "y [m]"}},
            "zaxis": {"title": {"text": "z [m]"}},
            "camera": {"eye": {"x": 1.4, "y": -1.4, "z": 0.9}},
        },
        uirevision="keep",  # restyles keep the camera the user turned to
    )
    return fig, data


#: length of a drawn frame's axes [m]
TRIAD_LENGTH = 0.25


def _triad_traces(label: str, T: np.ndarray, go) -> list:
    """A frame as three lines from its origin, x red, y green, z blue (one legend entry)."""
    out = []
    for a, colour in enumerate(("#d62728", "#2ca02c", "#1f77b4")):
        p = np.stack([T[:3, 3], T[:3, 3] + TRIAD_LENGTH * T[:3, a]])
        out.append(
            go.Scatter3d(
                x=_r(p[:, 0]),
                y=_r(p[:, 1]),
                z=_r(p[:, 2]),
                mode="lines",
                line={"width": 5, "color": colour},
                name=label,
                legendgroup=label,
                showlegend=a == 0,
                hovertext=f"{label}: {'xyz'[a]}",
                hoverinfo="text",
            )
        )
    return out


def _merged(bodies) -> list[list]:
    """Bodies drawn as one trace each run of the same group, opacity and motion (moving
    or static): one restyle moves the whole arm."""
    runs: dict = {}
    for b in bodies:
        runs.setdefault((b.group, b.opacity, b.frame >= 0), []).append(b)
    return list(runs.values())


def _layer_traces(layer, go) -> list:
    """A workspace map as a translucent plane coloured by S, and its bench marker."""
    step = max(1, math.ceil(max(layer.S.shape) / LAYER_CELLS))  # the picture, not the data
    U, V = np.meshgrid(layer.u[::step], layer.v[::step])
    S = layer.S[::step, ::step]
    level = np.where(np.isfinite(S), layer.level, np.nan)  # infeasible cells: holes
    x, y, z = (U, V, level) if layer.plane == "xy" else (U, level, V)
    x, y, z = (np.round(a, DECIMALS).astype(np.float32) for a in (x, y, z))
    out = (
        []
        if not np.isfinite(S).any()
        else [
            go.Surface(
                x=x,
                y=y,
                z=z,
                surfacecolor=S,
                colorscale="Viridis",
                opacity=0.55,
                name=layer.label,
                showlegend=True,
                showscale=True,
                hovertemplate=f"{layer.label}<br>x %{{x:.3f}} m, "
                "y %{y:.3f} m, z %{z:.3f} m<br>S = %{surfacecolor:.4f}<extra></extra>",
                colorbar={"title": {"text": "S (map)"}, "x": -0.02, "y": 0.3, "len": 0.45},
            )
        ]
    )
    if layer.bench_tcp is not None:
        b = layer.bench_tcp
        out.append(
            go.Scatter3d(
                x=[b[0]],
                y=[b[1]],
                z=[b[2]],
                mode="markers+text",
                name="the paper's bench",
                text=[layer.bench_text],
                textposition="top center",
                hovertext=[layer.bench_text],
                hoverinfo="text",
                marker={"size": 6, "color": "#1f77b4", "symbol": "square"},
            )
        )
    return out
