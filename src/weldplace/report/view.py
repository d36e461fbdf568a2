"""The interactive 3D cell view as HTML: plotly.js embedded (it works offline), a slider
over the seam points, a colouring menu and a readout of the point under the tool.

`view_html` is the fragment a report embeds; `build_view` writes ``DIR/view.html`` for any
results folder `report.sources.scene_of` knows.
"""

from __future__ import annotations

import html
import json
from importlib.resources import files
from pathlib import Path

from weldplace.io import check_targets, write_text_atomic
from weldplace.plots.view3d import view_figure
from weldplace.report.page import page
from weldplace.report.sources import scene_of

VIEW_FILE = "view.html"
IDS = {
    "plot": "wpv-plot",
    "slider": "wpv-slider",
    "label": "wpv-label",
    "readout": "wpv-readout",
    "colour": "wpv-colour",
    "play": "wpv-play",
}
#: flags for headless Chromium on a closed network (the browser tests, bench_view.py):
#: without the background-networking ones it keeps trying Google's hosts
CHROMIUM_FLAGS = (
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
)
CSS = """
.wpv-controls{display:flex;gap:1em;align-items:center;flex-wrap:wrap;margin:.4em 0}
.wpv-controls input[type=range]{width:28em}#wpv-readout{font-size:.9em;min-height:7em}
"""
_LABELS = {"S": "S", "deviation": "|lateral deviation|", "margin": "frequency margin"}


def _script_json(obj) -> str:
    """JSON safe inside a <script> element."""
    text = obj if isinstance(obj, str) else json.dumps(obj, allow_nan=False)
    return text.replace("</", "<\\/")


def view_html(scene) -> str:
    """The view of ``scene`` as an HTML fragment with its scripts (plotly.js inline)."""
    from plotly.offline import get_plotlyjs  # plotly: only when a view is drawn

    fig, data = view_figure(scene)
    options = "".join(
        f'<option value="{k}">{html.escape(_LABELS.get(k, k))}</option>'
        for k in data.get("colourings", {})
    )
    n, k0 = data["n"], data["start"]
    controls = (
        [
            f'<button id="{IDS["play"]}" type="button">play</button>',
            f'<label>seam point <input id="{IDS["slider"]}" type="range" min="0" max="{n - 1}" '
            f'step="1" value="{k0}"></label> <span id="{IDS["label"]}"></span>',
        ]
        if n > 1
        else []
    )
    if options and n > 1:
        controls.append(
            f'<label>colour the seam by <select id="{IDS["colour"]}">{options}</select></label>'
        )
    notes = "".join(f'<p class="note">{html.escape(t)}</p>' for t in scene.notes)
    js = files("weldplace.report").joinpath("view.js").read_text(encoding="utf-8")
    start = (
        "(function(){var FIG="
        + _script_json(fig.to_json())
        + ";var D="
        + _script_json(data)
        + ";var IDS="
        + _script_json(IDS)
        + ";var gd=document.getElementById(IDS.plot);"
        "Plotly.newPlot(gd,FIG.data,FIG.layout,{displaylogo:false,responsive:true})"
        ".then(function(){window.wpv=window.weldplaceView(gd,D,IDS);"
        "gd.setAttribute('data-ready','1');});})();"
    )
    return "\n".join(
        [
            f"<style>{CSS}</style>",
            f'<div id="{IDS["plot"]}" style="width:100%;height:720px"></div>',
            f'<div class="wpv-controls">{"".join(controls)}</div>',
            f'<div id="{IDS["readout"]}"></div>',
            '<p class="note">Drag to turn, scroll to zoom, hover a seam point for its numbers; '
            "the slider (or play) moves the robot along the seam. Click a legend entry to hide "
            "it. Lengths in m.</p>" + notes,
            f"<script>{get_plotlyjs()}</script>",
            f"<script>{js}</script>",
            f"<script>{start}</script>",
        ]
    )


def build_view(folder: str | Path, out: str | Path | None = None) -> Path:
    """Write the interactive view of a results folder to ``out`` (default
    ``folder/view.html``); return its path."""
    folder = Path(folder)
    path = Path(out) if out is not None else folder / VIEW_FILE
    check_targets([path])
    scene = scene_of(folder)
    note = f"From the results folder {folder.resolve().name}."
    page_text = page(scene.title, view_html(scene), note, css="body{max-width:1400px}")
    write_text_atomic(path, page_text)
    return path
