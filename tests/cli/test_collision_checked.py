"""Say when a check is off (issue #22, deliverable 7): a robot without collision geometry."""

import json
from pathlib import Path

import pytest
from click.testing import CliRunner

import weldplace.robot
from weldplace.cli.main import cli

PLACEMENT = ["--placement", "1.6", "0", "0.2", "0", "-35", "0"]


def run(*args):
    return CliRunner().invoke(cli, list(args))


@pytest.fixture(scope="module")
def bare_robot(tmp_path_factory):
    """fsw-heavy without its [collision] section (as `robot import` writes robot files)."""
    text = (Path(weldplace.robot.__file__).parent / "data" / "fsw-heavy.toml").read_text()
    path = tmp_path_factory.mktemp("robot") / "bare.toml"
    path.write_text(text[: text.index("[collision]")])
    return str(path)


def test_evaluate_says_the_collision_check_is_off(bare_robot):
    res = run("evaluate", "--robot", bare_robot, "--spacing", "40", *PLACEMENT, "--json")
    assert res.exit_code == 0, res.output
    doc = json.loads(res.stdout)
    assert doc["collision_checked"] is False
    assert "no collision geometry" in doc["collision_checked_note"]
    text = run("evaluate", "--robot", bare_robot, "--spacing", "40", *PLACEMENT).stdout
    assert sum("collision  not checked: " in ln for ln in text.splitlines()) == 1


def test_checked_with_collision_geometry_and_off_by_choice():
    doc = json.loads(run("evaluate", "--spacing", "40", *PLACEMENT, "--json").stdout)
    assert doc["collision_checked"] is True and "collision_checked_note" not in doc
    res = run("evaluate", "--spacing", "40", *PLACEMENT)
    assert "not checked" not in res.stdout
    off = json.loads(
        run("evaluate", "--spacing", "40", *PLACEMENT, "--no-collision", "--json").stdout
    )
    assert off["collision_checked"] is False and "turned off" in off["collision_checked_note"]


def test_optimize_json_result_and_report_say_it(bare_robot, tmp_path):
    out = tmp_path / "run"
    args = ["optimize", "--robot", bare_robot, "--spacing", "40", "--budget", "400"]
    res = run(*args, "--out", str(out), "--json")
    assert res.exit_code == 0, res.output
    doc = json.loads(res.stdout)
    assert doc["collision_checked"] is False and doc["collision_checked_note"]
    rec = json.loads((out / "result.json").read_text())
    assert rec["collision_checked"] is False
    assert rec["collision_checked_note"] == doc["collision_checked_note"]
    text = run(*args).stdout
    assert "collision  not checked: " in text
    rep = run("report", str(out))
    assert rep.exit_code == 0, rep.output
    html = (out / "report.html").read_text()
    assert "arm and tool collision" in html and "no collision geometry" in html
