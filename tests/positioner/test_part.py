"""The moves between the seams of a part on a positioner (`positioner.part`)."""

import numpy as np

from weldplace.positioner.model import load_positioner
from weldplace.positioner.part import Transition, nearest_start


def test_nearest_start_shifts_whole_turns_towards_the_previous_end():
    pos = load_positioner("tilt-rotate")  # tilt ±90°, rotate ±360°
    qp = np.radians([[10.0, -224.5], [12.0, -200.0], [15.0, -150.0]])
    after = np.radians([-38.6, 191.7])
    got = nearest_start(qp, after, pos)
    # rotate: +360° brings −224.5° to 135.5° (56.2° from 191.7°; +720° leaves the limits)
    np.testing.assert_allclose(np.degrees(got[:, 1]), [135.5, 160.0, 210.0], atol=1e-12)
    np.testing.assert_allclose(got[:, 0], qp[:, 0])  # tilt: no other turn within ±90°
    # a path a turn would push past the limit stays: 300° + 360° > 360°, 300° − 360° = −60°
    near = nearest_start(np.radians([[0.0, 300.0], [0.0, 350.0]]), np.radians([0.0, 250.0]), pos)
    np.testing.assert_allclose(np.degrees(near[:, 1]), [300.0, 350.0], atol=1e-12)


def test_transition_time_is_the_slowest_axis_at_full_speed():
    pos = load_positioner("tilt-rotate")  # 10 °/s, 15 °/s
    t = Transition(1, np.radians([0.0, 0.0]), np.radians([20.0, 45.0]), pos.max_speed)
    assert t.duration_s == 3.0  # max(20 / 10, 45 / 15)
    assert t.record()["to_seam"] == 2
