"""The interactive cell view: its poses against forward kinematics from the results files,
the meshes, and the page in headless Chromium (no console error, the slider moves the
robot to the pose forward kinematics gives)."""

import csv
import json
import shutil
import time
from importlib.resources import files

import numpy as np
import pytest
from click.testing import CliRunner

from tests.helpers import assert_clean_error
from weldplace.cli.main import cli
from weldplace.objective.spec import ProblemSpec
from weldplace.plots.view3d import BOX_FACES, FACEPLATE, WORKPIECE, segment_mesh, transform
from weldplace.report.sources import scene_of
from weldplace.report.view import CHROMIUM_FLAGS
from weldplace.robot.controller import model_angles

QUICK = ["--spacing", "40", "--budget", "600"]
POSITIONER = [
    "--spacing",
    "40",
    "--grid-step",
    "15",
    "--budget",
    "4000",
    "--base",
    "1.6",
    "0",
    "0.7",
    "-117.1",
]
MAX_VIEW_BYTES = 6_000_000


def invoke(*args):
    return CliRunner().invoke(cli, [str(a) for a in args])


def _folder(factory, name, *args):
    out = factory.mktemp("view") / name
    res = invoke(*args, "--out", out)
    assert res.exit_code == 0, res.output
    return out


@pytest.fixture(scope="module")
def run_folder(tmp_path_factory):
    return _folder(tmp_path_factory, "run", "optimize", *QUICK)


@pytest.fixture(scope="module")
def positioner_folder(tmp_path_factory):
    return _folder(tmp_path_factory, "pos", "positioner", *POSITIONER)


@pytest.fixture(scope="module")
def map_folder(tmp_path_factory):
    return _folder(tmp_path_factory, "map", "map", "--grid", "41")


def _columns(path):
    with open(path, newline="") as fh:
        rows = list(csv.DictReader(fh))
    return lambda c: np.array([float(r[c]) if r[c] else np.nan for r in rows])


def _problem(path):
    return ProblemSpec.from_dict(json.loads(path.read_text())["problem"]).build()


def _joints(col, robot):
    shown = np.radians(np.stack([col(f"q{j}_deg") for j in range(1, 7)], axis=1))
    return model_angles(robot, shown)


def test_run_scene_is_forward_kinematics_of_the_points_file(run_folder):
    """The drawn frames are fkine of the joint angles written to points.csv, and the
    drawn TCP lies on the seam point of the same row."""
    scene = scene_of(run_folder)
    problem = _problem(run_folder / "result.json")
    col = _columns(run_folder / "points.csv")
    q = _joints(col, problem.robot)
    ok = np.isfinite(q).all(axis=1)
    assert ok.sum() >= 0.9 * len(q)
    np.testing.assert_allclose(scene.frames[ok, 1:8], problem.robot.fkine_all(q[ok]), atol=1e-6)
    tcp_mm = np.stack([col("x_mm"), col("y_mm"), col("z_mm")], axis=1)
    np.testing.assert_allclose(1e3 * scene.frames[ok, 7, :3, 3], tcp_mm[ok], atol=1e-3)
    np.testing.assert_allclose(1e3 * scene.tcp, tcp_mm, atol=1e-3)
    np.testing.assert_allclose(scene.points["S"][ok], col("S")[ok], rtol=1e-7)
    assert scene.start == int(np.nanargmin(col("S")))
    assert set(scene.colourings) >= {"S", "deviation", "margin"}


def test_positioner_scene_follows_the_workpiece(positioner_folder):
    """Coordinated weld: the workpiece pose changes per point, the TCP sits on the seam
    point placed by that point's pose, the faceplate carries the mount, and S recomputed
    from the joint angles alone equals the kernel's S in points.csv."""
    scene = scene_of(positioner_folder)
    doc = json.loads((positioner_folder / "positioner.json").read_text())
    W = scene.frames[:, WORKPIECE]
    assert np.ptp(W[:, :3, :3], axis=0).max() > 1e-3  # the positioner turns the workpiece
    placed = np.einsum("nij,nj->ni", W[:, :3, :3], scene.seam) + W[:, :3, 3]
    ok = np.isfinite(scene.frames).all(axis=(1, 2, 3))
    assert ok.all()
    np.testing.assert_allclose(scene.frames[:, 7, :3, 3], placed, atol=1e-6)
    np.testing.assert_allclose(scene.frames[:, FACEPLATE] @ np.array(doc["mount"]), W, atol=1e-12)
    col = _columns(positioner_folder / "points.csv")
    np.testing.assert_allclose(scene.points["S"], col("S"))
    problem = _problem(positioner_folder / "positioner.json")
    from weldplace.stability.indices import pose_indices

    S = pose_indices(problem.robot, _joints(col, problem.robot), problem.force).S
    np.testing.assert_allclose(S, col("S"), rtol=1e-6)
    assert any(b.group == "positioner" and b.frame == FACEPLATE for b in scene.bodies)


def test_map_scene_stands_the_robot_on_the_stiffest_cell(map_folder, run_folder):
    """A map folder alone: the robot's TCP at the map's largest S, with S there equal to
    the map's; the map is a layer with holes where infeasible; in a run folder the map
    becomes a layer over the run's scene."""
    from weldplace.results.map import read_map

    m = read_map(map_folder / "map.json")
    scene = scene_of(map_folder)
    i, j = np.unravel_index(np.nanargmax(m.S), m.S.shape)
    np.testing.assert_allclose(scene.frames[0, 7, :3, 3], m.tcp(i, j), atol=1e-9)
    np.testing.assert_allclose(scene.points["S"][0], m.S[i, j], rtol=1e-5)
    (layer,) = scene.layers
    assert layer.S.shape == m.S.shape and np.isnan(layer.S).any() and "feed +x" in layer.label
    assert "+x: 0.184" in layer.bench_text  # the paper's bench (SPEC §3: 0.1844)
    run_map = run_folder.parent / "run-with-map"
    shutil.copytree(run_folder, run_map)
    shutil.copy(map_folder / "map.json", run_map / "map.json")
    assert len(scene_of(run_map).layers) == 1 and scene_of(run_map).n == scene_of(run_folder).n


def test_capsule_and_box_meshes():
    rng = np.random.default_rng(3)
    a, b, r = rng.normal(size=3), rng.normal(size=3), 0.13
    v, f = segment_mesh(a, b, r, caps=True)
    e = (b - a) / np.linalg.norm(b - a)
    t = np.clip((v - a) @ e, 0.0, np.linalg.norm(b - a))
    np.testing.assert_allclose(np.linalg.norm(v - (a + t[:, None] * e), axis=1), r, atol=1e-12)
    assert f.min() == 0 and f.max() == len(v) - 1
    v, _f = segment_mesh(a, b, r)  # a cylinder: on its mantle or on an end disc
    s = (v - a) @ e
    rho = np.linalg.norm(v - a - s[:, None] * e, axis=1)
    assert np.all(np.isclose(s, 0) | np.isclose(s, np.linalg.norm(b - a)))
    assert np.all(np.isclose(rho, 0) | np.isclose(rho, r))
    # each box triangle lies on one face: its three corners share one axis bit
    assert len(BOX_FACES) == 12
    for tri in BOX_FACES:
        bits = [[(c >> k) & 1 for k in range(3)] for c in tri]
        assert any(len({bb[k] for bb in bits}) == 1 for k in range(3)), tri


def test_view_command(run_folder, tmp_path):
    res = invoke("view", run_folder, "--json")
    assert res.exit_code == 0, res.output
    doc = json.loads(res.stdout)
    assert doc["view"] == str(run_folder / "view.html")
    assert 0 < doc["bytes"] <= MAX_VIEW_BYTES
    page = (run_folder / "view.html").read_text()
    assert "https://" not in page.split("<script>")[0]  # nothing fetched at view time
    (tmp_path / "empty").mkdir()
    line = assert_clean_error(invoke("view", tmp_path / "empty", "--json"))
    assert "no results to view" in line
    assert not (tmp_path / "empty" / "view.html").exists()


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


def _open(browser, path):
    """Load a page, fail on any console error; return the page and its load time [s]."""
    page = browser.new_page(viewport={"width": 1400, "height": 1000})
    errors = []
    page.on("console", lambda m: m.type == "error" and errors.append(m.text))
    page.on("pageerror", lambda e: errors.append(str(e)))
    t0 = time.perf_counter()
    page.goto(path.as_uri())
    page.wait_for_selector("#wpv-plot[data-ready='1']", timeout=60_000)
    return page, errors, time.perf_counter() - t0


def _trace(page, name):
    return page.evaluate(
        "n => document.getElementById('wpv-plot').data.findIndex(t => t.name === n)", name
    )


def _xyz(page, i):
    return np.array(
        page.evaluate(
            "i => { const t = document.getElementById('wpv-plot').data[i];"
            " return [Array.from(t.x), Array.from(t.y), Array.from(t.z)]; }",
            i,
        )
    ).T


def _move(page, k):
    page.evaluate(
        "k => { const s = document.getElementById('wpv-slider'); s.value = String(k);"
        " s.dispatchEvent(new Event('input')); }",
        k,
    )
    page.wait_for_function("k => window.wpv.current() === k", arg=k)
    page.wait_for_timeout(200)  # the restyle promise


def test_view_in_headless_chromium(browser, run_folder, tmp_path, record_property):
    """The view loads offline without a console error; moving the slider through the DOM
    redraws the upper arm at the pose forward kinematics gives for that point; the
    colouring menu recolours the seam; a screenshot is kept under tmp_path."""
    assert invoke("view", run_folder).exit_code == 0
    scene = scene_of(run_folder)
    page, errors, seconds = _open(browser, run_folder / "view.html")
    record_property("view_open_s", seconds)
    print(f"view.html opened in {seconds:.2f} s")
    robot = [b for b in scene.bodies if b.group == "robot"]  # one trace, the first

    def arm(k):
        return np.concatenate([transform(scene.frames[k, b.frame], b.verts) for b in robot])

    i = 0
    assert page.evaluate("document.getElementById('wpv-plot').data[0].name").startswith("robot")
    k0 = page.evaluate("window.wpv.current()")
    before = _xyz(page, i)
    np.testing.assert_allclose(before, arm(k0), atol=2e-4)
    k = (k0 + scene.n // 2) % scene.n
    _move(page, k)
    after = _xyz(page, i)
    assert np.abs(after - before).max() > 0.01  # the arm moved [m]
    np.testing.assert_allclose(after, arm(k), atol=2e-4)
    assert f"point {k + 1} of {scene.n}" in page.inner_text("#wpv-readout")
    page.select_option("#wpv-colour", "deviation")
    page.wait_for_timeout(200)
    seam = page.evaluate(
        "document.getElementById('wpv-plot').data.findIndex(t => t.name == 'seam')"
    )
    title = page.evaluate(
        "i => document.getElementById('wpv-plot').data[i].marker.colorbar.title.text", seam
    )
    assert title == "|lateral deviation| [mm]"
    scale = page.evaluate(
        "i => document.getElementById('wpv-plot')._fullData[i].marker.colorscale", seam
    )
    assert scale[0][1] == "rgb(0,104,55)"  # green at the smallest deviation (RdYlGn reversed)
    hover = page.evaluate("i => document.getElementById('wpv-plot').data[i].text", seam)
    assert len(hover) == scene.n
    q = " ".join(f"{v:.1f}" for v in scene.points["q_deg"][k])
    for part in (
        f"point {k + 1} of",
        f"S = {scene.points['S'][k]:.4f}",
        "L_e =",
        "L_a2 =",
        "L_a3 =",
        "lateral deviation",
        "frequency margin",
        f"q1..q6 = {q} °",
    ):
        assert part in hover[k], (part, hover[k])
    shot = tmp_path / "view.png"
    page.screenshot(path=str(shot))
    assert shot.stat().st_size > 50_000
    assert errors == []
    page.close()


def test_report_and_positioner_view_in_headless_chromium(
    browser, run_folder, positioner_folder, tmp_path
):
    """The report embeds the same view; a positioner view moves the workpiece too."""
    assert invoke("report", run_folder).exit_code == 0
    assert (run_folder / "report.html").stat().st_size <= MAX_VIEW_BYTES + 1_500_000
    page, errors, _s = _open(browser, run_folder / "report.html")
    assert "Weakest seam points" in page.inner_text("body")
    page.screenshot(path=str(tmp_path / "report.png"), full_page=True)
    assert errors == []
    page.close()

    assert invoke("view", positioner_folder).exit_code == 0
    page, errors, _s = _open(browser, positioner_folder / "view.html")
    fixture = _trace(page, "fixture")
    before = _xyz(page, fixture)
    k = (page.evaluate("window.wpv.current()") + 7) % page.evaluate("window.wpv.n")
    _move(page, k)
    assert np.abs(_xyz(page, fixture) - before).max() > 1e-3  # the workpiece turned
    page.screenshot(path=str(tmp_path / "positioner.png"))
    assert errors == []
    page.close()


def test_map_view_in_headless_chromium(browser, map_folder, tmp_path):
    """The map as a translucent layer: drawn without a console error, holes (NaN) where
    the grid is infeasible."""
    assert invoke("view", map_folder).exit_code == 0
    page, errors, _s = _open(browser, map_folder / "view.html")
    i = page.evaluate(
        "document.getElementById('wpv-plot').data.findIndex(t => t.type === 'surface')"
    )
    assert i >= 0
    assert page.evaluate("i => document.getElementById('wpv-plot').data[i].opacity", i) < 1
    page.screenshot(path=str(tmp_path / "map.png"))
    assert errors == []
    page.close()
    from weldplace.plots.view3d import view_figure

    fig, _data = view_figure(scene_of(map_folder))
    (surface,) = [t for t in fig.data if t.type == "surface"]
    z = np.asarray(surface.z, dtype=float)
    assert np.isnan(z).any() and np.nanmax(z) == pytest.approx(0.7)  # holes; the plane z


def test_failure_text_from_user_files_is_escaped():
    """An obstacle name reaches the hover and the readout as text, never as markup."""
    from weldplace.plots.view3d import hover_texts
    from weldplace.report.scene import Scene

    n = 2
    points = {k: np.ones(n) for k in ("s_mm", "S", "L_e", "L_a2", "L_a3")}
    points |= {"dev_lateral_mm": np.ones(n), "dev_norm_mm": np.ones(n)}
    points |= {"margin_pct": np.full(n, np.nan), "q_deg": np.zeros((n, 6))}
    points["reason"] = ["", "collision: link 2 with obstacle '<img src=x onerror=alert(1)>'"]
    scene = Scene("t", np.zeros((n, 9, 4, 4)), [], np.zeros((n, 3)), points, {})
    text = hover_texts(scene)[1]
    assert "<img" not in text and "&lt;img src=x onerror=alert(1)&gt;" in text


def test_results_that_no_longer_match_their_inputs_are_refused(tmp_path, positioner_folder):
    """A robot file edited after the run, a positioner points file edited by hand, two
    results in one folder: refused or resolved as the report does, nothing written."""
    from weldplace.results import folder_kind

    robot = tmp_path / "robot.toml"
    shutil.copy(files("weldplace.robot").joinpath("data/fsw-heavy.toml"), robot)
    run = tmp_path / "run"
    res = invoke("optimize", *QUICK, "--robot", robot, "--out", run)
    assert res.exit_code == 0, res.output
    robot.write_text(robot.read_text().replace("a = 1300.0", "a = 1400.0", 1))
    for command in ("view", "report"):
        line = assert_clean_error(invoke(command, run, "--json"))
        assert "robot.toml has changed since the result was written" in line
    assert not (run / "view.html").exists() and not (run / "figures").exists()

    pos = tmp_path / "pos"
    shutil.copytree(positioner_folder, pos)
    for name in ("view.html", "report.html"):
        (pos / name).unlink(missing_ok=True)
    shutil.rmtree(pos / "figures", ignore_errors=True)
    rows = list(csv.DictReader(open(pos / "points.csv", newline="")))
    rows[3]["q1_deg"] = str(float(rows[3]["q1_deg"]) + 20.0)
    with open(pos / "points.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    for command in ("view", "report"):
        line = assert_clean_error(invoke(command, pos, "--json"))
        assert "line 5: q1..q6 put the tool" in line and "mm from seam point 4" in line
    assert not (pos / "figures").exists() and not (pos / "view.html").exists()

    both = tmp_path / "both"
    both.mkdir()
    for name in ("pareto.json", "compensation.json"):
        (both / name).write_text("{}")
    assert folder_kind(both) == "pareto"  # the report and the view agree on what to draw
    assert "pareto" in assert_clean_error(invoke("view", both, "--json")).lower()


def test_unreachable_point_hides_the_arm(browser, run_folder, tmp_path):
    """Where the robot cannot reach a seam point the arm and the point marker disappear,
    rather than staying at the last point it reached."""
    far = tmp_path / "far"
    shutil.copytree(run_folder, far)
    doc = json.loads((far / "result.json").read_text())
    doc["placement"][0] = 3.55  # the far end of the seam leaves the reach
    (far / "result.json").write_text(json.dumps(doc))
    scene = scene_of(far)
    lost = np.flatnonzero(~np.isfinite(scene.frames).all(axis=(1, 2, 3)))
    kept = np.flatnonzero(np.isfinite(scene.frames).all(axis=(1, 2, 3)))
    assert lost.size and kept.size
    assert invoke("view", far).exit_code == 0
    page, errors, _s = _open(browser, far / "view.html")
    visible = "document.getElementById('wpv-plot').data.map(t => t.visible !== false)"
    arm = [0, page.evaluate("document.getElementById('wpv-plot').data.length") - 1]
    _move(page, int(lost[0]))
    shown = page.evaluate(visible)
    assert not shown[arm[0]] and not shown[arm[1]]  # the arm and the marker
    assert "cannot reach this point" in page.inner_text("#wpv-readout")
    _move(page, int(kept[0]))
    shown = page.evaluate(visible)
    assert shown[arm[0]] and shown[arm[1]]
    page.evaluate("window.wpv.setPoint('abc')")  # not a number: ignored
    assert page.evaluate("window.wpv.current()") == int(kept[0])
    assert errors == []
    page.close()
