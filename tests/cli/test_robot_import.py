import json
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from tests.helpers import assert_clean_error
from weldplace.cli.main import cli
from weldplace.robot.model import load_robot

DATA = Path(__file__).parents[1] / "robot" / "data"
KUKA = str(DATA / "kuka-like-heavy.urdf")
K = "1.1676e6,1.2731e8,1.7187e6,7.3227e5,1.1011e6,8.8932e5"


def run(*args):
    return CliRunner().invoke(cli, list(args))


def test_import_writes_a_working_robot_file(tmp_path):
    out = tmp_path / "kuka.toml"
    res = run("robot", "import", KUKA, "--stiffness", K, "--out", str(out), "--json")
    assert res.exit_code == 0, res.output
    doc = json.loads(res.stdout)
    assert doc["out"] == str(out) and doc["a_mm"][3] == pytest.approx(-55.0)
    r = load_robot(out)
    np.testing.assert_allclose(r.stiffness, [float(k) for k in K.split(",")])
    assert r.has_inertia and doc["inertia"] == [True] * 6
    np.testing.assert_allclose(np.rad2deg(r.qlim[1]), [-20.0, 130.0])  # direction −1: reversed
    P = ["--placement", "1.8", "0", "0.3", "0", "0", "0", "--spacing", "50", "--robot", str(out)]
    for cmd in (["evaluate", *P], ["modes", *P], ["directions", "--robot", str(out)]):
        res = run(*cmd, "--json")
        assert res.exit_code == 0, (cmd, res.output)
    ev = json.loads(run("evaluate", *P, "--json").stdout)
    assert ev["angle_convention"]["name"] == "controller"


def test_stiffness_from_a_robot_file(tmp_path):
    out = tmp_path / "k.toml"
    res = run("robot", "import", KUKA, "--from-robot", "fsw-heavy", "--out", str(out))
    assert res.exit_code == 0, res.output
    np.testing.assert_allclose(load_robot(out).stiffness, load_robot("fsw-heavy").stiffness)


@pytest.mark.parametrize(
    "args, where",
    [
        ([], "--stiffness"),
        (["--stiffness", K, "--from-robot", "fsw-heavy"], "exactly one"),
        (["--stiffness", "1e6,1e6"], "need 6"),
        (["--stiffness", "1e6,1e6,1e6,1e6,1e6,abc"], "K6"),
        (["--stiffness", "1e6,1e6,1e6,1e6,1e6,0"], "K6 = 0"),
        (["--stiffness", K, "--tool", "nope"], "no such link"),
    ],
)
def test_bad_input_writes_nothing(tmp_path, args, where):
    out = tmp_path / "x.toml"
    msg = assert_clean_error(run("robot", "import", KUKA, *args, "--out", str(out), "--json"), 2)
    assert where in msg and not out.exists()


def test_bad_urdf_is_one_line(tmp_path):
    bad = tmp_path / "bad.urdf"
    bad.write_text(Path(KUKA).read_text().replace('type="revolute"', 'type="prismatic"', 1))
    out = tmp_path / "x.toml"
    msg = assert_clean_error(
        run("robot", "import", str(bad), "--stiffness", K, "--out", str(out), "--json"), 2
    )
    assert "joint 'joint_a1' is prismatic" in msg and not out.exists()
    missing = tmp_path / "none.urdf"
    msg = assert_clean_error(
        run("robot", "import", str(missing), "--stiffness", K, "--out", str(out), "--json"), 2
    )
    assert "no such URDF file" in msg


PAPER = DATA / "fsw-heavy.urdf"


@pytest.mark.parametrize(
    "old, new, where",
    [
        (  # caught before the written file is read back: names the URDF, not the TOML
            'ixx="27.8" iyy="18.8" izz="27.8"',
            'ixx="1" iyy="1" izz="27.8"',
            "bad.urdf: link 'link_3': inertial inertia is not a physical inertia",
        ),
        (
            '<parent link="base_link"/><child link="link_1"/>',
            '<parent link="tool0"/><child link="link_1"/>',
            "bad.urdf: closed loop: joints",
        ),
    ],
)
def test_bad_paper_urdf_names_the_urdf(tmp_path, old, new, where):
    text = PAPER.read_text()
    assert old in text
    bad = tmp_path / "bad.urdf"
    bad.write_text(text.replace(old, new, 1))
    out = tmp_path / "r.toml"
    msg = assert_clean_error(
        run("robot", "import", str(bad), "--stiffness", K, "--out", str(out), "--json"), 2
    )
    assert where in msg and "r.toml" not in msg and not out.exists(), msg


@pytest.mark.parametrize("how", ["same path", "relative", "dot-dot", "symlink", "hard link"])
def test_out_onto_the_urdf_itself_is_refused(tmp_path, monkeypatch, how):
    """``--out r.urdf`` on r.urdf replaced the URDF with TOML and exited 0."""
    import os

    urdf = tmp_path / "r.urdf"
    urdf.write_text(Path(KUKA).read_text())
    before = urdf.read_bytes()
    (tmp_path / "sub").mkdir()
    monkeypatch.chdir(tmp_path)
    out = {
        "same path": str(urdf),
        "relative": "./r.urdf",
        "dot-dot": "sub/../r.urdf",
        "symlink": "link.toml",
        "hard link": "hard.urdf",
    }[how]
    if how == "symlink":
        os.symlink("r.urdf", "link.toml")
    if how == "hard link":
        os.link("r.urdf", "hard.urdf")
    res = run("robot", "import", "r.urdf", "--stiffness", K, "--out", out, "--json")
    msg = assert_clean_error(res, 2)
    assert "--out" in msg and "is the URDF being imported" in msg
    assert urdf.read_bytes() == before
