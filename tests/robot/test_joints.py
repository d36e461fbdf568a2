"""The general robot model: joints as records, MDH rows derived, base transform, inertia."""

import math

import numpy as np
import pytest

from tests.helpers import random_q
from tests.objective.test_kernel import assert_matches, placements
from tests.robot.test_model import robot_text
from weldplace.errors import RobotFileError, UnsupportedRobotError
from weldplace.geometry import homogeneous, rotx, rotz
from weldplace.objective.problem import Problem
from weldplace.robot.ik import check_ik_family
from weldplace.robot.model import Joint, Robot, parse_robot
from weldplace.seams.builtin import curved_panel

MDH = ("alpha", "a", "d", "offset")


def test_mdh_rows_derived_from_the_joint_origins_are_the_files(robot):
    """The file's rows come back exactly from the origins (the family's twists are exact)."""
    for i, j in enumerate(robot.joints):
        assert j.mdh() == tuple(float(getattr(robot, k)[i]) for k in MDH)
    rng = np.random.default_rng(0)
    for row in rng.uniform(-3, 3, (50, 4)):
        np.testing.assert_allclose(Joint.from_mdh(*row, 1e6, (-1, 1)).mdh(), row, atol=1e-12)


def test_a_general_joint_has_no_mdh_row_but_the_same_kinematics(robot):
    """Joint 3 described in a frame flipped by Rx(π), turning about −z: not MDH, the same arm."""
    F = homogeneous(rotx(math.pi), np.zeros(3))
    joints = list(robot.joints)
    joints[2] = Joint(joints[2].origin @ F, joints[2].limits, joints[2].stiffness, axis=(0, 0, -1))
    joints[3] = Joint(F.T @ joints[3].origin, joints[3].limits, joints[3].stiffness)
    general = Robot("flipped", joints, robot.tool)
    assert joints[2].mdh() is None and not general.has_mdh
    q = random_q(robot, 20, seed=1)
    np.testing.assert_allclose(general.fkine(q), robot.fkine(q), atol=1e-12)
    np.testing.assert_allclose(general.jacob0(q), robot.jacob0(q), atol=1e-12)
    with pytest.raises(UnsupportedRobotError, match="modified DH form"):
        check_ik_family(general)


def test_base_transform_moves_the_arm(robot):
    """A base Tz(0.2) with d1 shorter by 0.2 m is the same robot."""
    rows = {k: np.array(getattr(robot, k)) for k in MDH}
    rows["d"][0] -= 0.2
    based = Robot.from_mdh(
        "based", **rows, stiffness=robot.stiffness, qlim=robot.qlim, tool=robot.tool,
        base=homogeneous(np.eye(3), [0.0, 0.0, 0.2]),
    )  # fmt: skip
    q = random_q(robot, 20, seed=2)
    np.testing.assert_allclose(based.fkine(q), robot.fkine(q), atol=1e-12)
    np.testing.assert_allclose(based.ikine_a(robot.fkine(q)).q, robot.ikine_a(robot.fkine(q)).q,
                               atol=1e-9)  # fmt: skip


def test_kernel_with_a_base_matches_the_reference(robot):
    """A base turned about z and raised: the kernel (named field has_base) and the plain
    reference agree, and the turned robot sees the turned placement."""
    base = homogeneous(rotz(0.5), [0.0, 0.0, 0.1])
    rows = {k: np.array(getattr(robot, k)) for k in MDH}
    rows["d"][0] -= 0.1
    based = Robot.from_mdh("turned", **rows, stiffness=robot.stiffness, qlim=robot.qlim,
                           tool=robot.tool, base=base)  # fmt: skip
    problem = Problem(based, curved_panel(spacing=0.04))
    assert problem._input.has_base
    assert_matches(problem, placements(problem, 8, seed=5))


def test_tilted_base_is_not_in_the_family(robot):
    rows = {k: getattr(robot, k) for k in MDH}
    tilted = Robot.from_mdh("tilted", **rows, stiffness=robot.stiffness, qlim=robot.qlim,
                            tool=robot.tool, base=homogeneous(rotx(0.1), np.zeros(3)))  # fmt: skip
    with pytest.raises(UnsupportedRobotError, match="base"):
        check_ik_family(tilted)


INERTIAL = "mass = 120.0\ncom = [10.0, 0.0, -50.0]\ninertia = [2.0, 3.0, 4.0, 0.1, 0.0, 0.0]\n"


def test_optional_inertia_in_the_robot_file():
    text = robot_text().replace("offset = 0.0\n", "offset = 0.0\n" + INERTIAL, 1)
    text = text.replace("[tool]", "[base]\ntranslation = [0.0, 0.0, 0.0]\n\n[tool]")
    r = parse_robot(text)
    j = r.joints[0]
    assert j.has_inertia and j.mass == 120.0 and not r.has_inertia
    np.testing.assert_allclose(j.com, [0.010, 0.0, -0.050])  # file unit mm → m
    np.testing.assert_allclose(j.inertia, [[2.0, 0.1, 0.0], [0.1, 3.0, 0.0], [0.0, 0.0, 4.0]])
    assert r.with_stiffness(2 * r.stiffness).joints[0].mass == 120.0
    np.testing.assert_array_equal(r.with_stiffness(2 * r.stiffness).stiffness, 2 * r.stiffness)
    assert not parse_robot(robot_text()).joints[0].has_inertia  # old files unchanged


@pytest.mark.parametrize(
    "extra, field",
    [
        ("com = [0.0, 0.0, 0.0]\n", "joint 1.com"),
        ("mass = -1.0\n", "joint 1.mass"),
        ("mass = 1.0\ninertia = [1.0, 1.0, 5.0, 0.0, 0.0, 0.0]\n", "joint 1.inertia"),
        ("mass = 1.0\ninertia = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]\n", "joint 1.inertia"),  # not PD
        ("mass = 1.0\ninertia = [1.0, 1.0, 1.0, 2.0, 0.0, 0.0]\n", "joint 1.inertia"),  # not PD
        ("mass = 1.0\ninertia = [1.0, 1.0]\n", "joint 1.inertia"),
    ],
)
def test_bad_inertia_names_the_field(extra, field):
    text = robot_text().replace("offset = 0.0\n", "offset = 0.0\n" + extra, 1)
    with pytest.raises(RobotFileError, match=field.replace(".", r"\.")):
        parse_robot(text)
