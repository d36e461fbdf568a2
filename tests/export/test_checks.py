"""Checks before writing (docs/export.md §Checks): each refusal names the point, the joint
and the value, writes nothing, and with --warn becomes a recorded warning."""

from __future__ import annotations

import json
from dataclasses import replace

import numpy as np
import pytest
from click.testing import CliRunner

from tests.export.test_roundtrip import MOVES
from tests.helpers import assert_clean_error
from weldplace import export, results
from weldplace.cli.main import cli
from weldplace.export import checks, fanuc, kuka
from weldplace.export.arm import branch


def run(*args):
    return CliRunner().invoke(cli, ["export", *map(str, args)])


def test_an_infeasible_folder_is_refused_with_its_reason(tmp_path):
    res = CliRunner().invoke(
        cli,
        [
            "optimize",
            "--spacing",
            "80",
            "--budget",
            "60",
            "--bound",
            "x",
            "4",
            "5",
            "--out",
            str(tmp_path / "r"),
        ],
    )
    assert res.exit_code == 0, res.output
    line = assert_clean_error(run(tmp_path / "r", "--post", "kuka-krl", "--json"), 2)
    assert "no feasible path" in line and "point 1:" in line  # x at 4-5 m: the best fails at once
    assert "out of reach by" in line or "past its limit" in line
    assert not (tmp_path / "r" / "programs").exists()


@pytest.mark.parametrize("kind", ["suite", "positioner"])
def test_compensated_is_refused_where_the_folder_has_none(folders, kind, tmp_path):
    line = assert_clean_error(
        run(
            folders[kind], "--post", "abb-rapid", "--compensated", "--out", tmp_path / "o", "--json"
        ),
        2,
    )
    assert "--compensated" in line and "no compensated path" in line
    assert not (tmp_path / "o").exists()


def test_an_approach_past_a_limit_names_the_joint(folders, tmp_path):
    line = assert_clean_error(
        run(
            folders["run"],
            "--post",
            "fanuc-tp",
            "--approach",
            "1500",
            "--out",
            tmp_path / "o",
            "--json",
        ),
        2,
    )
    assert "approach point (1502 mm above seam point 1" in line or "approach point" in line
    assert ("joint " in line and "past its limit" in line) or "out of reach" in line
    assert not (tmp_path / "o").exists()


def test_wrist_and_joint_margins_name_point_joint_value_and_warn_writes(folders, tmp_path):
    line = assert_clean_error(
        run(
            folders["compensate"],
            "--post",
            "kuka-krl",
            "--wrist-margin",
            "89",
            "--out",
            tmp_path / "o",
            "--json",
        ),
        2,
    )
    assert "the approach point: joint 5 = " in line and "from the wrist singularity" in line
    assert "more): nothing written" in line and not (tmp_path / "o").exists()
    line = assert_clean_error(
        run(
            folders["compensate"],
            "--post",
            "kuka-krl",
            "--joint-margin",
            "30",
            "--out",
            tmp_path / "o",
            "--json",
        ),
        2,
    )
    assert "joint margin 30°" in line and "from its limit" in line
    res = run(
        folders["compensate"],
        "--post",
        "kuka-krl",
        "--joint-margin",
        "30",
        "--warn",
        "--out",
        tmp_path / "o",
        "--json",
    )
    assert res.exit_code == 0, res.output
    doc = json.loads((tmp_path / "o" / export.EXPORT_FILE).read_text())
    assert doc["warnings"] and all("joint margin 30°" in w for w in doc["warnings"])


def _path(folder):
    res = results.open(folder)
    return export.build(res, "kuka-krl")[0]


def test_a_configuration_change_or_wrist_flip_in_a_linear_move_is_named(folders):
    path = _path(folders["compensate"])
    limits = path.robot.qlim
    assert checks.findings(path, kuka, limits, 0.0) == []
    # seam point 4 in another elbow branch: the same pose, another configuration
    i = 4
    sol = path.robot.ikine_a(path.robot.fkine(path.q[i])).q
    k = int(branch(path.robot, path.q[i]))
    for other, word in ((k ^ 2, "configuration change"), (k ^ 1, "wrist flip")):
        q = path.q.copy()
        q[i] = sol[other]
        found = checks.findings(replace(path, q=q), kuka, limits, 0.0)
        assert any(word in f and "to seam point 4" in f for f in found), found
        assert any(word in f and "from seam point 4" in f for f in found), found


def test_fanuc_speeds_are_whole_mm_per_s_or_cm_per_min(folders, tmp_path):
    res = run(
        folders["compensate"],
        "--post",
        "fanuc-tp",
        "--feed-rate",
        "1.5",
        "--out",
        tmp_path / "a",
        "--json",
    )
    assert res.exit_code == 0, res.output
    assert "9cm/min" in (tmp_path / "a" / "wp_curved_panel.ls").read_text()
    line = assert_clean_error(
        run(
            folders["compensate"],
            "--post",
            "fanuc-tp",
            "--feed-rate",
            "1.01",
            "--out",
            tmp_path / "b",
            "--json",
        ),
        2,
    )
    assert "feed rate 1.01 mm/s" in line and not (tmp_path / "b").exists()
    assert fanuc.speed_text(2.0, "x") == "2mm/sec"


def test_a_user_template_replaces_the_package_one(folders, tmp_path):
    tpl = tmp_path / "tpl"
    tpl.mkdir()
    (tpl / "abb-rapid.mod.j2").write_text(
        "MODULE {{ name }}\n    ! site line: spindle {{ process.spindle_rpm }} rpm\n"
        "{% for p in points %}    CONST robtarget {{ p.name }} := {{ p.robtarget }};\n"
        "{% endfor %}ENDMODULE\n"
    )
    res = run(
        folders["compensate"],
        "--post",
        "abb-rapid",
        "--templates",
        tpl,
        "--rpm",
        "1234",
        "--out",
        tmp_path / "o",
    )
    assert res.exit_code == 0, res.output
    text = (tmp_path / "o" / "wp_curved_panel.mod").read_text()
    assert "! site line: spindle 1234.0 rpm" in text and text.count("CONST robtarget") == 13
    (tpl / "abb-rapid.mod.j2").write_text("MODULE {{ nonsense_value }}\n")
    line = assert_clean_error(
        run(
            folders["compensate"],
            "--post",
            "abb-rapid",
            "--templates",
            tpl,
            "--out",
            tmp_path / "p",
            "--json",
        ),
        2,
    )
    assert "template abb-rapid.mod.j2" in line and "nonsense_value" in line
    assert not (tmp_path / "p").exists()


def test_process_values_come_from_the_case_and_options(folders, tmp_path):
    res = run(
        folders["compensate"],
        "--post",
        "kuka-krl",
        *MOVES,
        "--dwell",
        "3.5",
        "--feed-rate",
        "4",
        "--out",
        tmp_path / "o",
        "--json",
    )
    doc = json.loads(res.stdout)
    assert doc["process"]["dwell_s"] == 3.5 and doc["process"]["feed_rate_mm_s"] == 4.0
    src = (tmp_path / "o" / "wp_curved_panel.src").read_text()
    assert "WAIT SEC 3.5" in src and "$VEL.CP = 0.0040000" in src
    assert np.isclose(doc["process"]["plunge_speed_mm_s"], 1.0)
