import json
import subprocess
import sys

import pytest
from click.testing import CliRunner

from tests.helpers import assert_clean_error
from weldplace.cli.main import cli
from weldplace.stability.directions import PAPER_S


def run(*args):
    return CliRunner().invoke(cli, list(args), catch_exceptions=False)


def test_json_contract_reproduces_paper():
    res = run("directions", "--json")
    assert res.exit_code == 0, res.output
    doc = json.loads(res.stdout)
    feeds = {d["feed"]: d for d in doc["directions"]}
    assert set(feeds) == {"+x", "-x", "+y", "-y"}
    for feed, d in feeds.items():
        assert {"S", "L_e", "L_a", "L_a2", "L_a3", "q_deg"} <= set(d)
        assert len(d["q_deg"]) == 6
        assert d["S"] == pytest.approx(PAPER_S[feed], rel=5e-3)
        assert d["S"] == pytest.approx(d["L_e"] / (1 + d["L_a"]), rel=1e-12)


def test_bench_tcp_with_negative_numbers():
    res = run("directions", "--tcp", "0", "-2.1", "0.7", "--json")
    assert res.exit_code == 0, res.output
    S = {d["feed"]: d["S"] for d in json.loads(res.stdout)["directions"]}
    assert S["+x"] == pytest.approx(0.1844, rel=5e-3)


def test_human_output_shows_paper_values():
    res = run("directions")
    assert res.exit_code == 0
    assert "0.4832" in res.output and "Zong" in res.output and "N/µm" in res.output


def test_force_options_change_the_result():
    a = json.loads(run("directions", "--json").stdout)["directions"][0]["S"]
    b = json.loads(run("directions", "--json", "--fl", "0").stdout)["directions"][0]["S"]
    assert a != pytest.approx(b, rel=1e-3)


@pytest.mark.parametrize(
    "args, message",
    [
        (["--tcp", "0", "x", "0.7"], "not a valid float"),
        (["--tcp", "9", "0", "0.7"], "out of reach"),
        (["--tcp", "0", "nan", "0.7"], "finite"),
        (["--robot", "no-such.toml"], "no-such.toml"),
        (["--fd", "0", "--fr", "0", "--fl", "0"], "must not be zero"),
        (["--config", "sideways"], "sideways"),
    ],
)
def test_bad_input_fails_cleanly(tmp_path, args, message):
    res = CliRunner().invoke(cli, ["directions", "--json", *args])
    assert res.exit_code != 0
    assert_clean_error(res, 2)
    assert message in res.stderr
    assert list(tmp_path.iterdir()) == []


def test_bad_robot_file_names_field(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text('name = "x"\n')
    res = CliRunner().invoke(cli, ["directions", "--robot", str(bad)])
    assert res.exit_code == 2
    assert str(bad) in res.stderr and "joint" in res.stderr


def test_python_dash_m_help():
    out = subprocess.run(
        [sys.executable, "-m", "weldplace", "directions", "--help"],
        capture_output=True,
        text=True,
        check=True,
    )
    assert "--tcp" in out.stdout and "--json" in out.stdout
