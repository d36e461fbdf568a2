"""How big is the interactive view and how fast does it open? The default run's view.html:
its size, the time to write it, and in headless Chromium (Debian's, software WebGL) the
time from navigation until the plot is drawn, split into loading the page's scripts
(plotly.js) and drawing the 3D scene, plus the time one slider move takes.

Target (issue #14): one view at most 6 MB, opening in at most 2 s.

    python benchmarks/bench_view.py [--folder RUN_DIR] [--repeat 5]
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

# timestamps around Plotly.newPlot, read back after the load
PROBE = (
    "window.__t0=performance.now();Plotly.newPlot(gd",
    "window.__t1=performance.now();gd.setAttribute('data-ready','1')",
)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--folder", type=Path, default=None, help="a run folder (default: a new run)")
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--chromium", default="/usr/bin/chromium")
    args = ap.parse_args()
    from playwright.sync_api import sync_playwright

    from weldplace.report.view import CHROMIUM_FLAGS, build_view

    tmp = Path(tempfile.mkdtemp())
    folder = args.folder
    if folder is None:
        folder = tmp / "run"
        cmd = [sys.executable, "-m", "weldplace", "optimize", "--out", str(folder)]
        subprocess.run(cmd, check=True, capture_output=True)
    t0 = time.perf_counter()
    path = build_view(folder, tmp / "view.html")
    write_s = time.perf_counter() - t0
    t0 = time.perf_counter()
    build_view(folder, tmp / "view.html")
    rewrite_s = time.perf_counter() - t0
    text = path.read_text(encoding="utf-8")
    probed = tmp / "probed.html"
    text = text.replace("Plotly.newPlot(gd", PROBE[0], 1)
    probed.write_text(text.replace("gd.setAttribute('data-ready','1')", PROBE[1], 1), "utf-8")
    print(f"view.html             {path.stat().st_size / 1e6:.2f} MB ({folder})")
    print(f"write view.html       {write_s:.2f} s first, {rewrite_s:.2f} s again")
    total, scripts, draw, move = [], [], [], []
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=args.chromium, args=list(CHROMIUM_FLAGS[1:]))
        for _ in range(args.repeat):
            page = browser.new_page(viewport={"width": 1400, "height": 1000})
            t0 = time.perf_counter()
            page.goto(probed.as_uri())
            page.wait_for_selector("#wpv-plot[data-ready='1']", state="attached")
            total.append(time.perf_counter() - t0)
            a, b = page.evaluate("[window.__t0, window.__t1]")
            scripts.append(a / 1e3)
            draw.append((b - a) / 1e3)
            n = page.evaluate("window.wpv.n")
            for k in range(0, n, max(1, n // 10)):
                t0 = time.perf_counter()
                page.evaluate("k => window.wpv.setPoint(k)", k)
                move.append(time.perf_counter() - t0)
            page.close()
        browser.close()
    med = statistics.median
    print(
        f"open (goto → drawn, Playwright wall clock), median of {args.repeat}: "
        f"{med(total):.2f} s (min {min(total):.2f}, max {max(total):.2f}); target ≤ 2 s"
    )
    in_page = med(scripts) + med(draw)
    print(f"  in the page, navigation start → drawn: {in_page:.2f} s, of which")
    print(f"  scripts loaded (plotly.js parsed):     {med(scripts):.2f} s")
    print(f"  3D scene drawn (Plotly.newPlot):       {med(draw):.2f} s")
    print(f"slider move (setPoint, restyle), median of {len(move)}: {1e3 * med(move):.0f} ms")


if __name__ == "__main__":
    main()
