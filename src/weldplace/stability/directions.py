"""The paper's four-feed-direction case (Section 3.3): S for ±x, ±y at one TCP."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from weldplace.errors import InputError
from weldplace.geometry import homogeneous, tool_rotation
from weldplace.robot.ik import DEFAULT_CONFIGURATION, configuration_index
from weldplace.robot.model import Robot
from weldplace.stability.indices import PAPER_FORCE, PoseIndices, WeldForce, pose_indices

#: TCP [m] in the base frame that reproduces the paper's four values (docs/model.md §4).
PAPER_TCP = (0.0, -2.0425, 0.7365)
#: The bench as the paper describes it: 2.1 m in −y, 0.7 m high.
BENCH_TCP = (0.0, -2.1, 0.7)
FEEDS = {
    "+x": (1.0, 0.0, 0.0),
    "-x": (-1.0, 0.0, 0.0),
    "+y": (0.0, 1.0, 0.0),
    "-y": (0.0, -1.0, 0.0),
}
#: Section 3.3 of the paper, at `PAPER_TCP` with `PAPER_FORCE`, no tilt.
PAPER_S = {"+x": 0.1886, "-x": 0.4832, "+y": 0.1908, "-y": 0.3124}
#: This model at `BENCH_TCP` (docs/model.md §4), for comparison.
BENCH_S = {"+x": 0.1844, "-x": 0.4676, "+y": 0.1855, "-y": 0.3011}


@dataclass(frozen=True)
class DirectionResult:
    feed: str
    q: np.ndarray  #: (6,) joint angles [rad]
    within_limits: bool
    indices: PoseIndices


def feed_directions(
    robot: Robot,
    tcp: tuple[float, float, float] = PAPER_TCP,
    tilt: float = 0.0,
    force: WeldForce = PAPER_FORCE,
    configuration: str = DEFAULT_CONFIGURATION,
) -> list[DirectionResult]:
    """S, L_e and L_a for the four feed directions at ``tcp`` [m], tool axis vertical down.

    ``tilt`` [rad] leans the spindle toward the feed (docs/model.md §5).
    """
    k = configuration_index(configuration)
    feeds = np.array(list(FEEDS.values()))
    R = tool_rotation(feeds, np.array([0.0, 0.0, 1.0]), tilt)
    T = homogeneous(R, np.broadcast_to(np.asarray(tcp, dtype=float), (4, 3)))
    sol = robot.ikine_a(T)
    if not np.all(sol.reachable[:, k]):
        raise InputError(
            f"TCP {tuple(tcp)} m is out of reach of {robot.name} in configuration {configuration}"
        )
    q = sol.q[:, k, :]
    ind = pose_indices(robot, q, force)
    return [
        DirectionResult(
            feed=name,
            q=q[i],
            within_limits=bool(sol.within_limits[i, k]),
            indices=PoseIndices(
                **{f: getattr(ind, f)[i] for f in PoseIndices.__dataclass_fields__}
            ),
        )
        for i, name in enumerate(FEEDS)
    ]
