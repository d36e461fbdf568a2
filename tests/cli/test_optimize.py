import json

import pytest
from click.testing import CliRunner

from tests.helpers import assert_clean_error
from weldplace.cli.main import cli

QUICK = ["--spacing", "40", "--budget", "1500"]


def run(*args):
    return CliRunner().invoke(cli, list(args))


def test_optimize_json_contract_and_reproducibility():
    a = run("optimize", *QUICK, "--seed", "3", "--json")
    assert a.exit_code == 0, a.output
    doc = json.loads(a.stdout)
    for key in ("method", "seed", "placement", "S_P", "nfev", "feasible"):
        assert key in doc
    assert doc["method"] == "multistart" and doc["seed"] == 3 and doc["nfev"] <= 1500
    assert doc["feasible"] and len(doc["placement"]) == 6 and doc["placement"][1] == 0.0
    b = json.loads(run("optimize", *QUICK, "--seed", "3", "--json").stdout)
    assert b["placement"] == doc["placement"] and b["S_P"] == doc["S_P"]


def test_optimize_out_dir_records_everything(tmp_path):
    res = run(
        "optimize",
        *QUICK,
        "--method",
        "ddpso",
        "--set",
        "T_s=5",
        "--fix",
        "B",
        "-35",
        "--out",
        str(tmp_path / "r"),
    )
    assert res.exit_code == 0, res.output
    doc = json.loads((tmp_path / "r" / "result.json").read_text())
    assert doc["seed"] == 0 and doc["version"] and doc["settings"]["T_s"] == 5
    assert doc["problem"]["lower"][4] == doc["problem"]["upper"][4] == -35.0
    assert doc["placement"][4] == -35.0
    assert len(doc["pose_matrix"]) == 4
    assert (tmp_path / "r" / "points.csv").read_text().count("\n") == 22
    assert "S_P" in res.output and "x = " in res.output


@pytest.mark.parametrize(
    "args, message",
    [
        (["--method", "simplex"], "simplex"),
        (["--set", "nonsense"], "KEY=VALUE"),
        (["--method", "pso", "--set", "swarm=3"], "swarm"),
        (["--budget", "0"], "budget"),
        (["--bound", "x", "2", "1"], "bounds of x"),
    ],
)
def test_bad_input(tmp_path, args, message):
    res = run("optimize", *args, "--out", str(tmp_path / "o"), "--json")
    assert res.exit_code != 0
    assert_clean_error(res, 2)
    assert message in res.stderr
    assert not (tmp_path / "o").exists()


def test_study_command(tmp_path):
    res = run(
        "study",
        "--methods",
        "pso,random",
        "--runs",
        "2",
        *QUICK,
        "--jobs",
        "1",
        "--out",
        str(tmp_path / "s"),
        "--json",
    )
    assert res.exit_code == 0, res.output
    doc = json.loads(res.stdout)
    assert set(doc["methods"]) == {"pso", "random"}
    assert (tmp_path / "s" / "stats.json").is_file()
    human = run(
        "study",
        "--methods",
        "pso,random",
        "--runs",
        "2",
        *QUICK,
        "--jobs",
        "1",
        "--out",
        str(tmp_path / "s"),
    )
    assert "pso" in human.output and "paper pso" in human.output


def test_optimize_reports_agreement_of_restarts():
    doc = json.loads(run("optimize", *QUICK, "--json").stdout)
    ag = doc["agreement"]
    assert ag["restarts"] == 6 and 1 <= ag["agreeing"] <= 6 and ag["within"] == 0.001
    text = run("optimize", *QUICK).output
    assert f"agreement  {ag['agreeing']} of 6 independent restarts" in text
    other = json.loads(run("optimize", *QUICK, "--method", "de", "--json").stdout)
    assert other["agreement"] is None  # a single population has no restarts to compare
