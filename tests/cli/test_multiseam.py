"""Whole parts on the command line and in case files (issue #26, docs/multiseam.md)."""

import csv
import json

import numpy as np
import pytest
from click.testing import CliRunner

from tests.helpers import assert_clean_error
from weldplace.case.file import Case, read_case, write_case_folder
from weldplace.cli.main import cli

#: a flat panel 500 × 300 mm, top 250 mm up: three of its edges, 20 mm in from the rim
FIXTURE = "-250 -150 0 250 150 250"
EDGES = {
    "e1.csv": [(x, -130, 250) for x in np.linspace(-200, 200, 9)],
    "e2.csv": [(230, y, 250) for y in np.linspace(-110, 110, 5)],
    "e3.csv": [(-x, 130, 250) for x in np.linspace(-200, 200, 9)],
}
PART = """
[[seam]]
name = "e1.csv"
label = "front"
spacing_mm = 40.0

[[seam]]
name = "e2.csv"
label = "side"
spacing_mm = 40.0
tilt_deg = 2.0

[[seam]]
name = "e3.csv"
label = "back"
spacing_mm = 40.0
"""


def run(*args):
    return CliRunner().invoke(cli, [str(a) for a in args])


@pytest.fixture(scope="module")
def panel(tmp_path_factory):
    d = tmp_path_factory.mktemp("panel")
    for name, pts in EDGES.items():
        rows = "".join(f"{x:g},{y:g},{z:g},0,0,1\n" for x, y, z in pts)
        (d / name).write_text(f"# unit: mm\n# fixture: {FIXTURE}\nx,y,z,nx,ny,nz\n{rows}")
    (d / "part.toml").write_text(PART)
    return d


@pytest.fixture(scope="module")
def optimum(panel, tmp_path_factory):
    out = tmp_path_factory.mktemp("run") / "r"
    res = run("optimize", "--case", panel / "part.toml", "--budget", 3000, "--out", out, "--json")
    assert res.exit_code == 0, res.output
    return json.loads(res.stdout), out


def _alone(panel, name, x, tilt=0.0):
    """One seam evaluated by itself: the plain single-seam command."""
    res = run("evaluate", "--seam", panel / name, "--spacing", 40, "--tilt", tilt,
              "--placement", *x, "--json")  # fmt: skip
    assert res.exit_code == 0, res.output
    return json.loads(res.stdout)


def test_one_placement_feasible_for_every_seam(panel, optimum):
    doc, _ = optimum
    assert doc["feasible"] and doc["n_seams"] == 3
    alone = [_alone(panel, n, doc["placement"], t) for n, t in zip(EDGES, (0, 2, 0), strict=True)]
    assert all(a["feasible"] for a in alone)
    for a, s in zip(alone, doc["seams"], strict=True):
        assert s["S_P"] == pytest.approx(a["S_P"], rel=1e-12)
        assert s["n_points"] == a["n_points"]
        assert s["max_lateral_deviation_mm"] == pytest.approx(a["max_lateral_deviation_mm"])
    assert doc["S_P"] == doc["S_P_sum"] == pytest.approx(sum(a["S_P"] for a in alone))
    mean = [a["S_P"] / a["n_points"] for a in alone]
    assert doc["weakest_seam"] == 1 + int(np.argmin(mean))
    assert [s["weakest"] for s in doc["seams"]] == [k == np.argmin(mean) for k in range(3)]
    assert doc["weakest_mean_S"] == pytest.approx(min(mean))
    worst = max(a["max_lateral_deviation_mm"] for a in alone)
    assert doc["max_lateral_deviation_mm"] == pytest.approx(worst)


def test_result_folder_holds_every_seam(panel, optimum):
    doc, out = optimum
    rec = json.loads((out / "result.json").read_text())
    assert [s["label"] for s in rec["seams"]] == ["front", "side", "back"]
    rows = list(csv.DictReader((out / "points.csv").open()))
    assert [sum(r["seam"] == str(k) for r in rows) for k in (1, 2, 3)] == [
        s["n_points"] for s in rec["seams"]
    ]
    case = read_case(out / "case.toml")  # the replay holds all three seams
    assert [s["label"] for s in case.problem.seams] == ["front", "side", "back"]
    assert [s["tilt_deg"] for s in case.problem.seams] == [0.0, 2.0, 0.0]
    res = run("evaluate", "--case", out / "case.toml", "--placement", *doc["placement"], "--json")
    assert json.loads(res.stdout)["S_P_sum"] == pytest.approx(doc["S_P_sum"], rel=1e-12)


def test_evaluate_weakest_and_text(panel, optimum):
    doc, _ = optimum
    res = run("evaluate", "--case", panel / "part.toml", "--placement", *doc["placement"],
              "--combine", "weakest", "--json")  # fmt: skip
    ev = json.loads(res.stdout)
    assert ev["combine"] == "weakest" and ev["value"] == pytest.approx(doc["weakest_mean_S"])
    text = run("evaluate", "--case", panel / "part.toml", "--placement", *doc["placement"])
    assert text.exit_code == 0 and text.output.count("<- weakest") == 1
    assert "seam 3     back (e3)" in text.output


def test_seam_twice_is_a_part(panel):
    x = ("1.6", "0", "0.2", "0", "0", "0")
    args = ("--spacing", 40, "--placement", *x, "--json")
    two = json.loads(run("evaluate", "--seam", panel / "e1.csv", "--seam", panel / "e3.csv",
                         *args).stdout)  # fmt: skip
    a = json.loads(run("evaluate", "--seam", panel / "e1.csv", *args).stdout)
    b = json.loads(run("evaluate", "--seam", panel / "e3.csv", *args).stdout)
    assert "seams" not in a  # one --seam: today's single-seam output
    assert two["n_seams"] == 2 and two["feasible"] == (a["feasible"] and b["feasible"])
    assert two["S_P_reachable"] == pytest.approx(a["S_P_reachable"] + b["S_P_reachable"])


def test_case_round_trip(panel, tmp_path):
    case = read_case(panel / "part.toml")
    path = write_case_folder(tmp_path, Case(case.problem))
    back = read_case(path)
    assert [(s["label"], s["tilt_deg"], s["spacing_mm"]) for s in back.problem.seams] == [
        (s["label"], s["tilt_deg"], s["spacing_mm"]) for s in case.problem.seams
    ]
    # one [[seam]] table is the single-seam case
    (tmp_path / "e1.csv").write_text((panel / "e1.csv").read_text())
    (tmp_path / "one.toml").write_text('[[seam]]\nname = "e1.csv"\ntilt_deg = 1.5\n')
    one = read_case(tmp_path / "one.toml").problem
    assert one.seams == () and one.tilt_deg == 1.5 and one.seam == str(tmp_path / "e1.csv")


@pytest.mark.parametrize(
    "table, message",
    [
        ('[[seam]]\nname = "e1.csv"\n[[seam]]\nname = "e2.csv"\ntilt = 2\n',
         "[seam 2] tilt: unknown key (did you mean 'tilt_deg'?)"),
        ('[[seam]]\nname = "e1.csv"\n[[seam]]\nname = "e2.csv"\ntilt_deg = 99\n',
         "[seam 2] tilt_deg: must be in [-45, 45] °, got 99"),
        ('[[seam]]\nname = "e1.csv"\n[[seam]]\nspacing_mm = 5.0\n', "[seam 2] name: missing"),
        ('[[seam]]\nname = "e1.csv"\n[[seam]]\nname = "nope.csv"\n',
         "[seam 2] name: no such seam file"),
        ('[[seam]]\nname = "e1.csv"\n[[seam]]\nname = "e2.csv"\nconfiguration = "up"\n',
         "[seam 2] configuration: 'up' is not one of"),
        ('[[seam]]\nname = "e1.csv"\n[[seam]]\nname = "e2.csv"\nF_d = 1e9\n',
         "[seam 2] force: |F| must lie in"),
    ],
)  # fmt: skip
def test_bad_seam_tables(panel, tmp_path, table, message):
    for name in EDGES:
        (tmp_path / name).write_text((panel / name).read_text())
    (tmp_path / "bad.toml").write_text(table)
    res = run("evaluate", "--case", tmp_path / "bad.toml", "--placement", 1.6, 0, 0.2, 0, 0, 0)
    assert_clean_error(res, 2, as_json=False)
    assert f"bad.toml: {message}" in res.output


def test_one_seam_commands_refuse_a_part(panel, optimum):
    res = run("landscape", "--case", panel / "part.toml", "--grid", 5)
    assert_clean_error(res, 2, as_json=False)
    assert "landscape takes one seam; this case has 3" in res.output


def test_report_has_one_section_per_seam(optimum):
    doc, out = optimum
    res = run("report", out)
    assert res.exit_code == 0, res.output
    page = (out / "report.html").read_text()
    for k, label in enumerate(("front", "side", "back"), start=1):
        mark = " — the weakest seam" if doc["seams"][k - 1]["weakest"] else ""
        assert f"Seam {k}: {label}{mark}</h2>" in page
        assert f"<b>S_P = {doc['seams'][k - 1]['S_P']:.2f}</b> over" in page
    assert page.count("the weakest seam</h2>") == 1
    for k in (1, 2, 3):  # each seam's deviation; the 3D view of every seam embedded
        assert f"<h3>Seam {k}: deviation under the welding wrench</h3>" in page
    assert "<h2>Interactive cell view</h2>" in page
    assert (
        "A part of 3 seams: the slider walks them in weld order (1 front, 2 side, 3 back)" in page
    )
