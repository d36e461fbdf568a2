"""The page toolkit of every report page: the stylesheet, the page shell, numbers, tables
and figures (embedded as PNG, and kept as PNG and SVG beside the page). The bottom module
of `weldplace.report`: it imports nothing of the package."""

from __future__ import annotations

import base64
import html
import io
from pathlib import Path

from weldplace.io import write_bytes_atomic
from weldplace.version import __version__

CSS = """
body{font-family:system-ui,sans-serif;max-width:1100px;margin:2em auto;color:#222;line-height:1.4}
h1{font-size:1.6em}h2{border-bottom:1px solid #ccc;padding-bottom:.2em;margin-top:1.6em}
table{border-collapse:collapse;margin:.6em 0}td,th{border:1px solid #ccc;padding:.25em .6em;
text-align:right}th{background:#f3f3f3}td.l,th.l{text-align:left}img{max-width:100%}
.note{color:#555;font-size:.9em}code{background:#f3f3f3;padding:0 .2em}
"""
#: what every report page says under its title: where the method comes from
METHOD_NOTE = (
    "Method of Zong, Kang, Chen and Jiang, Processes 2024, 12, 536: S = L_e / (1 + L_a), "
    "S_P = Σ S_i."
)


def page(title: str, body: str, note: str = METHOD_NOTE, css: str = "") -> str:
    """A whole HTML page: ``title`` (escaped) as its title and heading, the version and
    ``note`` (escaped) under it, then ``body`` (HTML)."""
    t = html.escape(title)
    return (
        f'<!DOCTYPE html><html lang="en"><head><meta charset="utf-8"><title>{t}</title>'
        f"<style>{CSS}{css}</style></head><body><h1>{t}</h1>"
        f'<p class="note">weldplace {__version__}. {html.escape(note)}</p>'
        + body
        + "</body></html>\n"
    )


def fmt(v, spec: str = ".2f") -> str:
    """``v`` formatted, or an en dash for None."""
    return "–" if v is None else format(v, spec)


def png_figure(data: bytes, alt: str) -> str:
    """PNG bytes as an embedded ``<figure>``."""
    b64 = base64.b64encode(data).decode()
    return f'<figure><img alt="{html.escape(alt)}" src="data:image/png;base64,{b64}"></figure>'


def embed(fig, alt: str) -> str:
    """A matplotlib figure as an embedded PNG ``<figure>``."""
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=100)
    return png_figure(buf.getvalue(), alt)


def figure_bytes(fig, exts=("png", "svg"), dpi: int = 110) -> dict[str, bytes]:
    """A matplotlib figure rendered to memory per format: a failure writes nothing."""
    out = {}
    for ext in exts:
        buf = io.BytesIO()
        fig.savefig(buf, format=ext, dpi=dpi)
        out[ext] = buf.getvalue()
    return out


def table(head: list[str], rows: list[list], left: int = 1) -> str:
    """An HTML table, every cell escaped; the first ``left`` columns aligned left."""

    def cell(tag, v, i):
        cls = ' class="l"' if i < left else ""
        return f"<{tag}{cls}>{html.escape(str(v))}</{tag}>"

    out = ["<table>"]
    if any(head):
        out.append("<tr>" + "".join(cell("th", h, i) for i, h in enumerate(head)) + "</tr>")
    for r in rows:
        out.append("<tr>" + "".join(cell("td", v, i) for i, v in enumerate(r)) + "</tr>")
    return "\n".join(out) + "</table>"


class Figures:
    """Embeds figures in the page and keeps each as PNG and SVG for ``folder``; `write`
    saves them once the whole page is built, so a failure leaves nothing behind.

    Called as ``img(fig, alt, name)``: returns the ``<figure>`` HTML."""

    def __init__(self, folder: Path):
        self.folder = Path(folder)
        self.saved: list[str] = []
        self._pending: list[tuple[Path, bytes]] = []

    def __call__(self, fig, alt: str, name: str) -> str:
        rendered = figure_bytes(fig)
        for ext, data in rendered.items():
            self._pending.append((self.folder / f"{name}.{ext}", data))
        return png_figure(rendered["png"], alt)  # the PNG kept is the one shown

    def write(self) -> list[str]:
        if self._pending:
            self.folder.mkdir(parents=True, exist_ok=True)
        for path, data in self._pending:
            write_bytes_atomic(path, lambda fh, data=data: fh.write(data))
            self.saved.append(str(path))
        self._pending.clear()
        return self.saved
