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


@pytest.mark.parametrize(
    "value, unit, text",
    [
        (1.783e-11, "m", "0"),  # a placement at the floor printed "z = 1.783e-11 m"
        (-1e-12, "m", "0"),  # never "-0"
        (-0.0, "°", "0"),
        (4e-5, "m", "0"),  # below 0.1 mm
        (6e-5, "m", "0.0001"),
        (1.6641753802089314, "m", "1.664"),
        (0.5503855183507103, "m", "0.5504"),
        (-29.649920890282623, "°", "-29.65"),
        (-0.004, "°", "0"),
        (179.996, "°", "180"),
    ],
)
def test_placement_values_are_shown_to_their_precision(value, unit, text):
    from weldplace.cell.placement import shown

    assert shown(value, unit) == text
