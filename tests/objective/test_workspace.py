"""The workspace stability map against independent checks: the four-direction bench
(`feed_directions`), the plain per-pose reference, and the cell's reasons."""

import math

import numpy as np
import pytest

from weldplace.cell.obstacles import Box
from weldplace.errors import InputError, StudyError
from weldplace.objective.codes import Failure
from weldplace.objective.reference import reference_evaluate
from weldplace.objective.spec import ProblemSpec
from weldplace.objective.workspace import REASONS, map_problem, workspace_map
from weldplace.results.map import map_doc, map_text, read_map
from weldplace.robot.ik import CONFIGURATIONS
from weldplace.robot.model import load_robot
from weldplace.stability.directions import BENCH_S, BENCH_TCP, feed_directions
from weldplace.stability.indices import WeldForce
from weldplace.tolerances import CELL_TOL

CODE = {name: k for k, name in REASONS.items()}


def _bench_grid(spec, feed, plane="xy"):
    """A 3 × 3 grid whose centre cell is `BENCH_TCP` (u: x, v: y or z)."""
    x, y, z = BENCH_TCP
    v = (y - 0.1, y + 0.1) if plane == "xy" else (z - 0.1, z + 0.1)
    level = z if plane == "xy" else y
    return workspace_map(
        spec, plane=plane, level=level, feed=feed, u_range=(x - 0.1, x + 0.1), v_range=v, n=3
    )


@pytest.mark.parametrize(
    "feed, tilt, plane",
    [("+x", 0.0, "xy"), ("-y", 0.0, "xy"), ("-x", 7.5, "xy"), ("+y", 7.5, "xz")],
)
def test_bench_cell_equals_feed_directions(feed, tilt, plane):
    spec = ProblemSpec(tilt_deg=tilt)
    m = _bench_grid(spec, feed, plane)
    np.testing.assert_allclose(m.tcp(1, 1), BENCH_TCP, atol=1e-12)
    robot = load_robot(spec.robot)
    force = WeldForce(spec.F_d, spec.F_r, spec.F_l)
    S = {
        r.feed: float(r.indices.S)
        for r in feed_directions(robot, BENCH_TCP, math.radians(tilt), force, spec.configuration)
    }
    assert m.reason[1, 1] == CODE["ok"]
    assert m.S[1, 1] == pytest.approx(S[feed], rel=1e-9)
    assert m.bench["on_plane"] is True
    assert m.bench["S"] == pytest.approx(S, rel=1e-12)
    if tilt == 0.0:  # the SPEC's figures for this model at the bench
        assert m.bench["S"] == pytest.approx(BENCH_S, abs=1e-4)
    # neighbours differ: the grid really moves the TCP
    assert m.S[0, 1] != pytest.approx(m.S[1, 1], rel=1e-6)


def _reference_code(ref) -> int:
    """The map's reason from the plain reference, written out here independently."""
    if ref.feasible:
        return CODE["ok"]
    if np.any(ref.reason == Failure.UNREACHABLE):
        return CODE["unreachable"]
    if np.any(ref.reason == Failure.LIMIT):
        return CODE["joint limit"]
    if ref.cell_violation > CELL_TOL:
        return CODE["cell"]
    assert np.any(ref.reason == Failure.COLLISION)
    return CODE["collision"]


@pytest.mark.parametrize(
    "spec, plane, feed",
    [
        (ProblemSpec(), "xy", "+x"),
        (ProblemSpec(configuration="auto", tilt_deg=-10.0), "xz", "-y"),
        (
            ProblemSpec(obstacles=(Box("post", (0.4, 0.4, 3.0), (1.6, -1.2, 1.5)),)),
            "xy",
            "+y",
        ),
    ],
)
def test_random_cells_match_the_plain_reference(spec, plane, feed):
    m = workspace_map(spec, plane=plane, feed=feed, n=24)
    problem = map_problem(spec, feed)
    rng = np.random.default_rng(14)
    ok = np.argwhere(m.reason == CODE["ok"])
    bad = np.argwhere(m.reason != CODE["ok"])
    picks = [*ok[rng.choice(len(ok), 6, replace=False)], *bad[rng.choice(len(bad), 6, False)]]
    for i, j in picks:
        P = np.array([*m.tcp(i, j), 0.0, 0.0, 0.0])
        ref = reference_evaluate(problem, P)
        assert np.isfinite(m.S[i, j]) == ref.feasible, (i, j)
        assert m.reason[i, j] == _reference_code(ref), (i, j)
        assert m.configuration[i, j] == ref.configuration, (i, j)
        if ref.feasible:
            assert m.S[i, j] == pytest.approx(ref.S_P, rel=1e-9)


def test_reasons_of_the_cell():
    far = workspace_map(ProblemSpec(), u_range=(8.0, 9.0), v_range=(8.0, 9.0), n=2)
    assert np.all(far.reason == CODE["unreachable"]) and np.all(np.isnan(far.S))
    ranges = {"u_range": (0.5, 0.6), "v_range": (-0.05, 0.05), "n": 2}  # inside the keep-out
    keepout = workspace_map(ProblemSpec(), **ranges)
    assert np.all(keepout.reason == CODE["cell"]) and np.all(np.isnan(keepout.S))
    bare = workspace_map(ProblemSpec(cell=False), **ranges)
    assert np.all(bare.reason == CODE["ok"]) and np.all(np.isfinite(bare.S))
    floor = {"plane": "xz", "u_range": (-0.1, 0.1), "v_range": (-0.3, -0.2), "n": 2}
    below = workspace_map(ProblemSpec(), **floor)
    assert np.all(below.reason == CODE["cell"])
    assert np.all(workspace_map(ProblemSpec(cell=False), **floor).reason == CODE["ok"])


def test_obstacles_give_cell_or_collision():
    x, y, z = BENCH_TCP
    at_tcp = Box("at the tcp", (0.3, 0.3, 0.3), (x, y, z))
    above = Box("over the tool", (0.4, 0.4, 0.2), (x, y, z + 0.6))  # the spindle housing
    grid = {"u_range": (x - 0.02, x + 0.02), "v_range": (y - 0.02, y + 0.02), "n": 2}
    m = workspace_map(ProblemSpec(obstacles=(at_tcp,)), **grid)
    assert np.all(m.reason == CODE["cell"])
    m = workspace_map(ProblemSpec(obstacles=(above,)), **grid)
    assert np.all(m.reason == CODE["collision"])
    m = workspace_map(ProblemSpec(obstacles=(above,), collision=False), **grid)
    assert np.all(m.reason == CODE["ok"])


@pytest.mark.parametrize("plane", ["xy", "xz"])
def test_auto_is_the_best_fixed_configuration(plane):
    level = 0.0 if plane == "xz" else 1.2
    grid = {"plane": plane, "level": level, "n": 24}
    auto = workspace_map(ProblemSpec(configuration="auto"), **grid)
    each = np.stack([workspace_map(ProblemSpec(configuration=c), **grid).S for c in CONFIGURATIONS])
    fixed = each[CONFIGURATIONS.index(ProblemSpec().configuration)]
    ok = np.isfinite(fixed)
    assert ok.sum() > 50
    assert np.all(auto.S[ok] >= fixed[ok] * (1 - 1e-12))
    any_ok = np.isfinite(each).any(axis=0)
    np.testing.assert_array_equal(np.isfinite(auto.S), any_ok)
    np.testing.assert_allclose(auto.S[any_ok], np.nanmax(each[:, any_ok], axis=0), rtol=1e-9)
    k = auto.configuration[any_ok]
    np.testing.assert_allclose(each[k, *np.nonzero(any_ok)], auto.S[any_ok], rtol=1e-9)


@pytest.mark.parametrize("plane, tilt", [("xy", 0.0), ("xz", 30.0)])
def test_default_grid_covers_the_reach(plane, tilt):
    m = workspace_map(ProblemSpec(tilt_deg=tilt, cell=False), plane=plane, n=60)
    edge = np.concatenate([m.reason[0], m.reason[-1], m.reason[:, 0], m.reason[:, -1]])
    if plane == "xz":  # z starts at the floor, where the robot reaches
        edge = np.concatenate([m.reason[-1], m.reason[:, 0], m.reason[:, -1]])
        assert m.v[0] == 0.0
    assert np.all(edge == CODE["unreachable"])
    assert np.isfinite(m.S).mean() > 0.05  # and the grid is not mostly empty


def test_bad_arguments():
    spec = ProblemSpec()
    for kw, what in [
        ({"n": 1}, "grid"),
        ({"n": 1001}, "grid"),
        ({"plane": "yz"}, "plane"),
        ({"feed": "+z"}, "feed"),
        ({"level": math.nan}, "level"),
        ({"u_range": (1.0, 1.0)}, "u range"),
        ({"v_range": (0.0, math.inf)}, "v range"),
    ]:
        with pytest.raises(InputError, match=what):
            workspace_map(spec, **kw)


def test_map_json_round_trip_and_damage(tmp_path):
    m = workspace_map(ProblemSpec(obstacles=(Box("b", (0.4, 0.4, 0.4), (0.0, -1.5, 0.7)),)), n=30)
    path = tmp_path / "map.json"
    path.write_text(map_text(map_doc(m, "weldplace map")))
    back = read_map(path)
    assert (back.plane, back.level, back.feed, back.tilt_deg) == (m.plane, m.level, "+x", 0.0)
    np.testing.assert_array_equal(back.u, m.u)
    np.testing.assert_array_equal(back.v, m.v)
    np.testing.assert_allclose(back.S, m.S, rtol=5e-6)  # 6 significant digits
    np.testing.assert_array_equal(np.isnan(back.S), np.isnan(m.S))
    np.testing.assert_array_equal(back.reason, m.reason)
    np.testing.assert_array_equal(back.configuration, m.configuration)
    assert back.bench == m.bench and back.settings == m.settings
    a, b = back.summary(), m.summary()
    assert a["S_max_tcp_m"] == b["S_max_tcp_m"] and a["feasible_fraction"] == b["feasible_fraction"]
    assert a["S_max"] == pytest.approx(b["S_max"], rel=5e-6)
    text = path.read_text()
    for damaged, field in [
        (text[: len(text) // 2], "line"),
        (text.replace('"kind": "workspace_map"', '"kind": "run"'), "kind"),
        (text.replace('"S": [\n    [', '"S": [\n    [1,', 1), "S row 0"),
        (text.replace('"reason": [\n    [1', '"reason": [\n    [9', 1), "reason row 0"),
        (text.replace('"plane": "xy"', '"plane": "yz"'), "plane"),
        ("", "empty"),
        (text.replace('"tcp_m": [', '"tcp_m": [1e9, ', 1), "bench.tcp_m"),
        (text.replace('"on_plane": true', '"on_plane": 1', 1), "bench.on_plane"),
        (text.replace('"tilt_deg": 0.0', '"tilt_deg": 1e300', 1), "tilt_deg"),
    ]:
        path.write_text(damaged)
        with pytest.raises(StudyError, match=field) as exc:
            read_map(path)
        assert str(path) in str(exc.value) and "\n" not in str(exc.value)
