import math
import re

import numpy as np
import pytest

from weldplace.errors import RobotFileError
from weldplace.robot.model import load_robot, parse_robot

GOOD = """
name = "test-arm"
length_unit = "{unit}"
{joints}
[tool]
translation = [0.0, 0.0, {tool}]
rotation = [0.0, 0.0, 0.0]
"""

JOINT = """
[[joint]]
alpha = {alpha}
a = {a}
d = {d}
offset = 0.0
stiffness = {k}
limits = [{lo}, {hi}]
"""

TABLE1 = [  # alpha, a, d (mm), stiffness, limits  -- the paper's Table 1
    (0, 0, 1050, 1.1676e6, -180, 180),
    (90, 500, 0, 1.2731e8, -55, 90),
    (0, 1300, 0, 1.7187e6, -160, 70),
    (90, 150, 1200, 7.3227e5, -360, 360),
    (-90, 0, 0, 1.1011e6, -120, 120),
    (90, 0, 0, 8.8932e5, -360, 360),
]


def robot_text(rows=TABLE1, unit="mm", scale=1.0, tool=1110.0, override=None):
    override = override or {}
    joints = []
    for i, (alpha, a, d, k, lo, hi) in enumerate(rows, start=1):
        fields = dict(alpha=alpha, a=a * scale, d=d * scale, k=k, lo=lo, hi=hi)
        fields.update(override.get(i, {}))
        joints.append(JOINT.format(**fields))
    return GOOD.format(unit=unit, joints="".join(joints), tool=tool * scale)


def test_builtin_matches_table_1(robot):
    assert robot.name == "fsw-heavy"
    np.testing.assert_allclose(np.rad2deg(robot.alpha), [0, 90, 0, 90, -90, 90])
    np.testing.assert_allclose(robot.a, [0, 0.5, 1.3, 0.15, 0, 0])
    np.testing.assert_allclose(robot.d, [1.05, 0, 0, 1.2, 0, 0])
    np.testing.assert_allclose(np.rad2deg(robot.offset), [0, 90, 0, 0, 0, 0])
    np.testing.assert_allclose(robot.stiffness, [r[3] for r in TABLE1])
    np.testing.assert_allclose(np.rad2deg(robot.qlim), [r[4:] for r in TABLE1])
    np.testing.assert_allclose(robot.tool[:3, 3], [0, 0, 1.11])


def test_user_file_in_metres_equals_builtin(tmp_path, robot):
    path = tmp_path / "arm.toml"
    path.write_text(robot_text(unit="m", scale=1e-3))
    user = load_robot(path)
    np.testing.assert_allclose(user.a, robot.a)
    np.testing.assert_allclose(user.d, robot.d)
    np.testing.assert_allclose(user.tool, robot.tool)
    assert user.source == str(path)


def test_tool_rotation_is_abc(tmp_path):
    text = robot_text().replace("rotation = [0.0, 0.0, 0.0]", "rotation = [90.0, 0.0, 0.0]")
    r = parse_robot(text)
    np.testing.assert_allclose(r.tool[:3, :3], [[0, -1, 0], [1, 0, 0], [0, 0, 1]], atol=1e-15)


@pytest.mark.parametrize(
    "text, field, what",
    [
        (robot_text(rows=TABLE1[:5]), "joint", "exactly 6"),
        (robot_text(override={3: {"k": 0.0}}), "joint 3.stiffness", "> 0"),
        (robot_text(override={2: {"k": -5.0}}), "joint 2.stiffness", "> 0"),
        (robot_text(override={5: {"lo": 130, "hi": -120}}), "joint 5.limits", "below"),
        (robot_text(override={4: {"d": "nan"}}), "joint 4.d", "finite"),
        (robot_text(override={1: {"a": '"zero"'}}), "joint 1.a", "number"),
        (
            robot_text().replace("offset = 0.0", "offset = 0.0\ngear = 3", 1),
            "joint 1.gear",
            "unknown",
        ),
        (re.sub(r"stiffness = \S+\n", "", robot_text(), count=1), "joint 1.stiffness", "missing"),
        (robot_text(unit="inch"), "length_unit", "not one of"),
        (robot_text() + "\ncolour = 'red'\n", "colour", "unknown"),
        (
            robot_text().replace("translation = [0.0, 0.0, 1110.0]", "translation = [0, 1]"),
            "tool.translation",
            "3 numbers",
        ),
        ("name = [", "", "not valid TOML"),
    ],
)
def test_bad_file_names_file_and_field(tmp_path, text, field, what):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(RobotFileError) as err:
        load_robot(path)
    msg = str(err.value)
    assert msg.startswith(str(path))
    assert field in msg
    assert re.search(what, msg)


def test_missing_file_lists_builtins(tmp_path):
    with pytest.raises(RobotFileError, match="fsw-heavy"):
        load_robot(tmp_path / "none.toml")


def test_stiffness_is_read_only(robot):
    with pytest.raises(ValueError):
        robot.stiffness[0] = math.pi
