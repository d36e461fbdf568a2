import numpy as np
import pytest

from weldplace.cell.placement import PAPER_BOUNDS, Bounds, placement_pose
from weldplace.errors import InputError
from weldplace.geometry import rotx, roty, rotz


def test_placement_is_trans_then_zyx():
    P = np.array([1.2, -0.3, 0.4, 30.0, -20.0, 10.0])
    T = placement_pose(P)
    R = rotz(np.deg2rad(30)) @ roty(np.deg2rad(-20)) @ rotx(np.deg2rad(10))
    np.testing.assert_allclose(T[:3, :3], R, atol=1e-15)
    np.testing.assert_allclose(T[:3, 3], P[:3])  # the origin of the workpiece frame
    # a point in the workpiece frame maps as R·p + t
    np.testing.assert_allclose(T @ [0.1, 0.2, 0.3, 1.0], [*(R @ [0.1, 0.2, 0.3] + P[:3]), 1.0])


def test_paper_bounds_fix_y():
    assert PAPER_BOUNDS.fixed.tolist() == [False, True, False, False, False, False]
    b = PAPER_BOUNDS.with_fixed("B", -40.0).with_range("x", 1.0, 2.0)
    assert b.fixed.tolist() == [False, True, False, False, True, False]
    assert b.lo[0] == 1.0 and b.hi[4] == -40.0


@pytest.mark.parametrize(
    "lo, hi, message",
    [
        ((0, 0, 0, 0, 0), (1, 1, 1, 1, 1), "6 lower"),
        ((2, 0, 0, 0, 0, 0), (1,) * 6, "bounds of x"),
        ((0, 0, 0, 0, 0, float("nan")), (1,) * 6, "finite"),
    ],
)
def test_bad_bounds(lo, hi, message):
    with pytest.raises(InputError, match=message):
        Bounds(lo, hi)
