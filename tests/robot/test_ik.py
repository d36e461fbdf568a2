import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tests.helpers import random_q, rotation_error
from weldplace.errors import UnsupportedRobotError
from weldplace.geometry import wrap_angle
from weldplace.robot.ik import CONFIGURATIONS, configuration_index, wrist_centre
from weldplace.robot.model import Robot


def _roundtrip_errors(robot, T, sol):
    """Position [m] and rotation [rad] errors of fk(ik(T)) on every reachable branch."""
    Tk = robot.fkine(np.nan_to_num(sol.q))
    pos = np.linalg.norm(Tk[..., :3, 3] - T[:, None, :3, 3], axis=-1)
    rot = rotation_error(
        Tk[..., :3, :3], np.broadcast_to(T[:, None, :3, :3], Tk[..., :3, :3].shape)
    )
    return np.where(sol.reachable, pos, 0.0), np.where(sol.reachable, rot, 0.0)


def test_roundtrip_all_branches_1000_poses(robot):
    q = random_q(robot, 1000, seed=10)
    T = robot.fkine(q)
    sol = robot.ikine_a(T)
    assert sol.q.shape == (1000, 8, 6)
    # The shoulder that made the pose gives 4 solutions (elbow x wrist); the other
    # shoulder gives 4 more only when the wrist is also in reach from behind.
    assert set(np.unique(sol.reachable.sum(axis=1))) <= {4, 8}
    np.testing.assert_array_equal(sol.reachable[:, 0::2], sol.reachable[:, 1::2])
    assert sol.reachable.all(axis=1).mean() > 0.3  # all 8 branches are exercised
    pos, rot = _roundtrip_errors(robot, T, sol)
    assert pos.max() < 1e-9
    assert rot.max() < 1e-9
    # the configuration that made the pose is among the solutions
    diff = np.abs(wrap_angle(sol.q - q[:, None, :]))
    assert np.all(np.nanmin(np.max(diff, axis=-1), axis=-1) < 1e-7)
    # and it is marked within limits
    match = np.nanargmin(np.max(diff, axis=-1), axis=-1)
    assert np.all(sol.within_limits[np.arange(1000), match])


def test_branch_names(robot):
    q = random_q(robot, 400, seed=11)
    T = robot.fkine(q)
    sol = robot.ikine_a(T)
    w = wrist_centre(robot, T)
    for k, name in enumerate(CONFIGURATIONS):
        shoulder, elbow, wrist = name.split("/")
        ok = sol.reachable[:, k]
        frames = robot.fkine_all(sol.q[ok, k])
        x1 = frames[:, 0, :3, 0]
        in_front = np.einsum("ij,ij->i", w[ok], x1) > 0
        assert np.all(in_front == (shoulder == "front")), name
        j2, el, wc = frames[:, 1, :3, 3], frames[:, 2, :3, 3], frames[:, 3, :3, 3]
        np.testing.assert_allclose(wc, w[ok], atol=1e-9)
        # elbow named by the sign of the planar elbow angle (SPEC §2), measured here from
        # the joint positions alone: the turn from the upper arm to the forearm link in the
        # vertical arm plane (horizontal coordinate along x1, then z)
        u = np.stack([np.einsum("ij,ij->i", (el - j2)[:, :2], x1[:, :2]), (el - j2)[:, 2]], 1)
        v = np.stack([np.einsum("ij,ij->i", (wc - el)[:, :2], x1[:, :2]), (wc - el)[:, 2]], 1)
        beta = np.arctan2(u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0], np.einsum("ij,ij->i", u, v))
        clear = np.abs(np.sin(beta)) > 1e-9
        assert np.all((beta[clear] <= 0) == (elbow == "up")), name
        # and, while the wrist centre is in front of joint 2, "up" is the elbow above the
        # line from joint 2 to the wrist centre
        h_el, h_j2, h_wc = (np.einsum("ij,ij->i", p[:, :2], x1[:, :2]) for p in (el, j2, wc))
        t = (h_el - h_j2) / np.where(np.abs(h_wc - h_j2) > 1e-3, h_wc - h_j2, 1.0)
        above = el[:, 2] > j2[:, 2] + t * (wc[:, 2] - j2[:, 2])
        front = (h_wc - h_j2) > 1e-3
        assert np.all(above[front & clear] == (elbow == "up")), name
        th5 = sol.q[ok, k, 4] + robot.offset[4]
        assert np.all((th5 >= 0) == (wrist == "noflip")), name


@settings(max_examples=300, deadline=None)
@given(st.lists(st.floats(-1.0, 1.0), min_size=6, max_size=6))
def test_roundtrip_property(robot, u):
    lo, hi = robot.qlim[:, 0], robot.qlim[:, 1]
    q = lo + (hi - lo) * (np.array(u) + 1.0) / 2.0
    T = robot.fkine(q)[None]
    sol = robot.ikine_a(T)
    pos, rot = _roundtrip_errors(robot, T, sol)
    assert pos.max() < 1e-9 and rot.max() < 1e-9
    assert sol.reachable.any()


def test_unreachable_pose_is_nan(robot):
    T = np.eye(4)
    T[:3, 3] = [10.0, 0.0, 1.0]
    sol = robot.ikine_a(T)
    assert not sol.reachable.any() and not sol.within_limits.any()
    assert np.isnan(sol.q).all()


def test_wrist_joints_take_one_more_turn(robot):
    # q4 = 200° is represented as -160° and is within the ±360° limits
    q = np.array([0.1, 0.2, -0.3, np.deg2rad(200.0), 0.5, np.deg2rad(-250.0)])
    sol = robot.ikine_a(robot.fkine(q)[None])
    k = np.nanargmin(np.max(np.abs(wrap_angle(sol.q[0] - q)), axis=-1))
    assert sol.within_limits[0, k]
    assert np.all(np.abs(sol.q[0, k]) <= np.pi)


def test_joint_limits_mark_branches(robot):
    q = np.array([0.0, np.deg2rad(80.0), np.deg2rad(60.0), 0.0, 0.3, 0.0])
    sol = robot.ikine_a(robot.fkine(q)[None])
    assert sol.within_limits[0].sum() < sol.reachable[0].sum()
    for k in np.flatnonzero(sol.within_limits[0]):
        qk = sol.q[0, k]
        assert np.all(qk[:3] >= robot.qlim[:3, 0] - 1e-9) and np.all(
            qk[:3] <= robot.qlim[:3, 1] + 1e-9
        )


def test_configuration_index():
    assert configuration_index("front/up/noflip") == 0
    assert configuration_index("back/down/flip") == 7
    with pytest.raises(ValueError, match="front/up/noflip"):
        configuration_index("sideways")


@pytest.mark.parametrize(
    "field, index, value",
    [("alpha", 2, 0.3), ("d", 1, 0.2), ("a", 4, 0.1), ("d", 4, 0.05)],
)
def test_unsupported_geometry_raises(robot, field, index, value):
    rows = {k: np.array(getattr(robot, k)) for k in ("alpha", "a", "d", "offset")}
    rows[field][index] = value
    bad = Robot.from_mdh(robot.name, **rows, stiffness=robot.stiffness, qlim=robot.qlim,
                         tool=robot.tool)  # fmt: skip
    with pytest.raises(UnsupportedRobotError, match="spherical wrist"):
        bad.ikine_a(np.eye(4))


def test_elbow_branch_survives_wrist_over_joint_2(robot):
    """A smooth arm motion that takes the wrist centre over joint 2 (and behind it) keeps
    its elbow name: the branch changes only where |cos beta| = 1 (SPEC §2)."""
    t = np.linspace(0.0, 1.0, 200)
    q = np.zeros((200, 6))
    q[:, 1] = np.deg2rad(-40.0 + 120.0 * t)  # shoulder swings from leaning back to forward
    q[:, 2] = np.deg2rad(-40.0)  # fixed elbow angle: beta stays negative
    q[:, 4] = 0.6
    T = robot.fkine(q)
    frames = robot.fkine_all(q)
    x1 = frames[:, 0, :3, 0]
    h = np.einsum("ij,ij->i", (frames[:, 3, :3, 3] - frames[:, 1, :3, 3])[:, :2], x1[:, :2])
    assert h.min() < -0.1 and h.max() > 0.1  # the wrist centre crosses over joint 2
    sol = robot.ikine_a(T)
    k = configuration_index("front/up/noflip")
    assert np.all(np.abs(wrap_angle(sol.q[:, k] - q)).max(axis=1) < 1e-7)
    # the other elbow branch never matches this motion
    k = configuration_index("front/down/noflip")
    assert np.all(np.abs(wrap_angle(sol.q[:, k] - q)).max(axis=1) > 1e-3)
