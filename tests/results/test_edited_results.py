"""Issue #28, "edited results are drawn as if true" and the report's words: a results
file edited by hand, or one whose inputs changed, is refused before it is drawn or used,
with one line naming the file; the report names only what the folder holds."""

import csv
import json
import shutil
from dataclasses import replace
from importlib.resources import files

import numpy as np
import pytest
from click.testing import CliRunner

from tests.helpers import assert_clean_error
from weldplace.cli.main import cli
from weldplace.objective.spec import ProblemSpec
from weldplace.results.modes import FREQUENCY_RANGE_HZ
from weldplace.results.positioner import S_RTOL

P = ["1.54", "0", "0.56", "0", "-35.7", "-18.2"]


def invoke(*args):
    return CliRunner().invoke(cli, [str(a) for a in args])


def _edit_csv(path, column, factor):
    rows = list(csv.DictReader(open(path, newline="")))
    for r in rows:
        r[column] = repr(float(r[column]) * factor)
    with open(path, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)


@pytest.fixture(scope="module")
def positioner_folder(tmp_path_factory):
    out = tmp_path_factory.mktemp("pos") / "pos"
    res = invoke(
        "positioner", "--spacing", "40", "--grid-step", "15", "--budget", "2000",
        "--base", "1.6", "0", "0.7", "-117.1", "--out", out, "--json",
    )  # fmt: skip
    assert res.exit_code == 0, res.output
    return out


def test_positioner_points_with_S_edited_are_refused(tmp_path, positioner_folder):
    pos = tmp_path / "pos"
    shutil.copytree(positioner_folder, pos)
    assert invoke("view", pos, "--json").exit_code == 0  # as written: its S is its joints'
    _edit_csv(pos / "points.csv", "S", 10.0)
    (pos / "view.html").unlink()
    for command in ("view", "report"):
        line = assert_clean_error(invoke(command, pos, "--json"))
        assert "points.csv: line " in line and ": S = " in line and "its joints give" in line
    assert not (pos / "view.html").exists() and not (pos / "report.html").exists()


def test_positioner_S_tolerance_is_stated_and_small():
    assert 0 < S_RTOL <= 1e-4  # a 1 % edit of one S is refused


@pytest.fixture(scope="module")
def compensate_folder(tmp_path_factory):
    out = tmp_path_factory.mktemp("comp") / "comp"
    res = invoke("compensate", "--spacing", "40", "--placement", *P, "--out", out, "--json")
    assert res.exit_code == 0, res.output
    return out


def test_compensated_points_that_disagree_with_the_record_are_refused(tmp_path, compensate_folder):
    comp = tmp_path / "comp"
    shutil.copytree(compensate_folder, comp)
    _edit_csv(comp / "compensated_points.csv", "nominal_dev_lateral_mm", 100.0)
    for command in ("report", "view"):
        line = assert_clean_error(invoke(command, comp, "--json"))
        assert "compensated_points.csv" in line and "max_lateral_before_mm" in line
    assert not (comp / "report.html").exists() and not (comp / "figures").exists()


def test_report_states_the_record_s_lateral_deviation(compensate_folder, tmp_path):
    comp = tmp_path / "comp"
    shutil.copytree(compensate_folder, comp)
    res = invoke("report", comp, "--json")
    assert res.exit_code == 0, res.output
    record = json.loads((comp / "compensation.json").read_text())
    page = (comp / "report.html").read_text()
    assert f"{record['max_lateral_before_mm']:.3f} mm nominal" in page


@pytest.fixture(scope="module")
def own_robot_run(tmp_path_factory):
    """A run with a user's robot (fsw-heavy's file under another name) and a seam file."""
    d = tmp_path_factory.mktemp("own")
    robot = d / "robot.toml"
    text = files("weldplace.robot").joinpath("data/fsw-heavy.toml").read_text()
    robot.write_text(text.replace('name = "fsw-heavy"', 'name = "my-robot"', 1))
    from weldplace.seams.builtin import BUILTIN_SEAMS
    from weldplace.seams.csvfile import write_seam_csv

    write_seam_csv(BUILTIN_SEAMS["curved-panel"](spacing=0.04), d / "panel.csv")
    run = d / "run"
    res = invoke(
        "optimize", "--robot", robot, "--seam", (d / "panel.csv").resolve(),
        "--spacing", "40", "--budget", "600", "--out", run,
    )  # fmt: skip
    assert res.exit_code == 0, res.output
    return d, run, robot


def test_report_of_a_users_robot(own_robot_run):
    d, run, _robot = own_robot_run
    res = invoke("report", run, "--json")
    assert res.exit_code == 0, res.output
    page = (run / "report.html").read_text()
    title = page.split("<title>")[1].split("</title>")[0]
    assert str(d) not in title and "panel" in title  # the seam's name, not its path
    assert "Natural frequencies" in page  # the section is there, without fsw-heavy's caveat
    assert "fsw-heavy" not in page
    res = invoke("view", run, "--json")
    assert res.exit_code == 0, res.output
    assert str(d) not in (run / "view.html").read_text().split("<script>")[0]


def test_fsw_heavy_masses_are_called_estimates():
    from weldplace.objective.modes import seam_modes
    from weldplace.report.modes import modes_section

    problem = ProblemSpec(spacing_mm=40.0).build()
    sm = seam_modes(problem, np.array([1.54, 0, 0.56, 0, -35.7, -18.2]))

    def img(_fig, _alt, _name):
        return ""

    assert "(fsw-heavy's are estimates)" in modes_section(sm, 2200.0, img, problem.robot)
    other = replace(problem.robot, name="my-robot")
    assert "estimates" not in modes_section(sm, 2200.0, img, other)


def test_vibration_modes_of_a_run_whose_robot_changed_is_refused(own_robot_run, tmp_path):
    _d, run, robot = own_robot_run
    assert invoke("vibration", "--demo", "--modes", run / "result.json", "--json").exit_code == 0
    saved = robot.read_text()
    try:
        robot.write_text(saved.replace("a = 1300.0", "a = 1400.0", 1))
        line = assert_clean_error(
            invoke("vibration", "--demo", "--modes", run / "result.json", "--json")
        )
        assert "robot.toml has changed since the result was written" in line
    finally:
        robot.write_text(saved)


@pytest.mark.parametrize("f_min, f_max", [([-5.0], [6.0]), ([5.0], [1e30]), ([7.0], [6.0])])
def test_modes_json_with_impossible_frequencies_is_refused(tmp_path, f_min, f_max):
    path = tmp_path / "modes.json"
    path.write_text(json.dumps({"placement": [1, 0, 0.5, 0, 0, 0], "f_min_hz": f_min,
                                "f_max_hz": f_max}))  # fmt: skip
    line = assert_clean_error(invoke("vibration", "--demo", "--modes", path, "--json"), 2)
    assert str(path) in line and "mode 1" in line
    assert f"{FREQUENCY_RANGE_HZ[1]:g} Hz" in line
