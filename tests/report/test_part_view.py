"""The 3D view of a part's run folder (issue #26): every seam drawn, the slider walking
the seams in weld order with the seam named; each seam's robot as the single-seam view
of that seam alone draws it."""

import json
import shutil
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from weldplace.cli.main import cli
from weldplace.objective.spec import ProblemSpec
from weldplace.plots.view3d import view_figure
from weldplace.report.scene import placement_scene
from weldplace.report.sources import scene_of
from weldplace.report.view import CHROMIUM_FLAGS

DATA = Path(__file__).parents[2] / "benchmarks" / "data" / "multiseam"
SEAMS = [("front", "panel3-1.csv"), ("side", "panel3-2.csv"), ("back", "panel3-3.csv")]


def invoke(*args):
    return CliRunner().invoke(cli, [str(a) for a in args])


@pytest.fixture(scope="module")
def part_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("partview") / "r"
    res = invoke("optimize", "--case", DATA / "panel3.toml", "--spacing", 40, "--budget", 3000,
                 "--compensate", "--out", out, "--json")  # fmt: skip
    assert res.exit_code == 0, res.output
    doc = json.loads(res.stdout)
    assert doc["feasible"] and doc["compensation"]["feasible"]
    return out, doc


def test_part_scene_is_each_seam_alone_in_weld_order(part_run):
    out, doc = part_run
    scene = scene_of(out)
    n = [s["n_points"] for s in doc["seams"]]
    assert scene.n == sum(n) == doc["n_points"]
    assert [(label, start) for label, start, _n in scene.seams] == [
        ("front", 0),
        ("side", n[0]),
        ("back", n[0] + n[1]),
    ]
    for k, (label, name) in enumerate(SEAMS):
        alone = placement_scene(
            ProblemSpec(seam=str(DATA / name), spacing_mm=40.0).build(), doc["placement"], label
        )
        start, stop = scene.seams[k][1], scene.seams[k][1] + scene.seams[k][2]
        np.testing.assert_allclose(scene.frames[start:stop], alone.frames, atol=1e-12)
        np.testing.assert_allclose(scene.points["S"][start:stop], alone.points["S"], rtol=1e-12)
    fig, data = view_figure(scene)
    (trace,) = [t for t in fig.data if t.name == "seams (3, in weld order)"]
    gaps = [i for i, v in enumerate(trace.x) if v is None]
    assert gaps == [n[0], n[0] + n[1] + 1]  # the line breaks between two seams
    assert data["seam"]["index"][n[0]] == n[0] + 1 and len(trace.text) == scene.n + 2
    assert [s["label"] for s in data["seams"]] == ["front", "side", "back"]
    assert trace.text[data["seam"]["index"][n[0]]].startswith(f"seam 2 (side): point 1 of {n[1]}")


@pytest.fixture(scope="module")
def browser():
    exe = shutil.which("chromium")
    if exe is None:
        pytest.skip("chromium not installed (apt-get install chromium)")
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=exe, args=list(CHROMIUM_FLAGS[1:]))
        yield b
        b.close()


def test_part_view_in_headless_chromium(browser, part_run, tmp_path):
    """The slider walks into seam 2: the label and the readout name it, the tool's marker
    stands on that seam point; no console error."""
    out, doc = part_run
    assert invoke("view", out).exit_code == 0
    scene = scene_of(out)
    page = browser.new_page(viewport={"width": 1400, "height": 1000})
    errors = []
    page.on("console", lambda m: m.type == "error" and errors.append(m.text))
    page.on("pageerror", lambda e: errors.append(str(e)))
    page.goto((out / "view.html").as_uri())
    page.wait_for_selector("#wpv-plot[data-ready='1']", timeout=60_000)
    n1, n2 = doc["seams"][0]["n_points"], doc["seams"][1]["n_points"]
    k = n1 + 2  # the third point of seam 2
    page.evaluate(
        "k => { const s = document.getElementById('wpv-slider'); s.value = String(k);"
        " s.dispatchEvent(new Event('input')); }",
        k,
    )
    page.wait_for_function("k => window.wpv.current() === k", arg=k)
    page.wait_for_timeout(300)
    assert page.inner_text("#wpv-label").startswith(f"seam 2 (side): point 3 / {n2}")
    assert page.inner_text("#wpv-readout").startswith(f"seam 2 (side): point 3 of {n2}")
    marker = page.evaluate(
        "() => { const d = document.getElementById('wpv-plot').data;"
        " const t = d.find(t => t.name === 'point under the tool');"
        " return [t.x[0], t.y[0], t.z[0]]; }"
    )
    np.testing.assert_allclose(marker, scene.tcp[k], atol=2e-4)
    page.screenshot(path=str(tmp_path / "part_view.png"))
    assert errors == []
    page.close()


def test_vibration_modes_of_a_part_run(part_run):
    """``vibration --modes result.json`` of a part: the ranges over every seam, as
    ``modes`` of the same case and placement gives them."""
    out, doc = part_run
    res = invoke("vibration", "--demo", "--modes", out / "result.json", "--json")
    assert res.exit_code == 0, res.output
    got = json.loads(res.stdout)["predicted_modes"]
    res = invoke("modes", "--case", out / "case.toml", "--placement", *doc["placement"], "--json")
    want = json.loads(res.stdout)
    assert want["n_seams"] == 3
    np.testing.assert_allclose(got["f_min_hz"], want["f_min_hz"], rtol=1e-12)
    np.testing.assert_allclose(got["f_max_hz"], want["f_max_hz"], rtol=1e-12)
