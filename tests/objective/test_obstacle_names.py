"""Obstacle names come back verbatim in the failure reasons, text and JSON."""

import json

from click.testing import CliRunner

from weldplace.case.file import Case, case_text
from weldplace.cell.obstacles import Box
from weldplace.cli.main import cli
from weldplace.objective.spec import ProblemSpec

PLACEMENT = ["1.8", "0", "0.3", "0", "0", "0"]


def test_a_hyphenated_obstacle_name_is_kept(tmp_path):
    """``elbow-pole`` came back as ``elbow−pole`` (U+2212): the minus sign meant for the
    clearance was put on every hyphen of the text."""
    path = tmp_path / "cell.toml"
    spec = ProblemSpec(spacing_mm=40.0, obstacles=(Box("elbow-pole", (4, 4, 1), (1, 0, 2.6)),))
    path.write_text(case_text(Case(spec)))
    args = ["evaluate", "--case", str(path), "--placement", *PLACEMENT]
    doc = json.loads(CliRunner().invoke(cli, [*args, "--json"]).stdout)
    hit = [f for f in doc["failures"] if f["reason"] == "collision"]
    assert hit and all(f["with"] == "obstacle 'elbow-pole'" for f in hit)
    assert all("'elbow-pole'" in f["text"] and "−" in f["text"] for f in hit)  # −444.0 mm
    assert hit[0]["clearance_mm"] < 0
    text = CliRunner().invoke(cli, args).stdout
    assert "elbow-pole" in text and "elbow−pole" not in text
