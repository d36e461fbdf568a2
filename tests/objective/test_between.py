"""Feasibility between the seam points (issue #22, docs/model.md §15): the compiled check
against its plain reference, and a finer spacing never turning a feasible placement
infeasible — on the built-in and suite seams, at knife-edge placements found by bisecting
to the edge of feasibility."""

from functools import cache

import numpy as np
import pytest

from weldplace.objective import between, between_reference, layout
from weldplace.objective.best_known import best_known_table
from weldplace.objective.between import CURVE
from weldplace.objective.codes import Failure
from weldplace.objective.problem import Problem
from weldplace.objective.reference import reference_evaluate
from weldplace.robot.model import load_robot
from weldplace.seams import builtin
from weldplace.seams.suite import SUITE
from weldplace.tolerances import ANGLE_TOL

#: the default optimum without the check between the points (result.json precision): q2
#: at 89.998° of its 90° limit at point 1, where q2 moves 6° a step (the elbow folded)
KNIFE = np.array([1.5188279004235787, 0.0, 0.5876349056714718, 6.643494282768472,
                  -40.339069690183685, -23.41014147937166])  # fmt: skip
SEAMS = {
    "curved-panel": builtin.curved_panel,
    "straight": builtin.straight,
    "saddle": builtin.saddle,
    **SUITE,
}
SPACINGS = (0.005, 0.001, 0.00025)


@cache
def robot():
    return load_robot()


#: the seams whose generators give exact tangents: regenerated at a finer spacing they hold
#: the same poses at the same places (the others estimate tangents from neighbouring points,
#: one-sided at the ends: their end poses turn by half a step's turn with the spacing)
EXACT = ("curved-panel", "straight", "saddle")


@cache
def problem(name: str, spacing: float, check: bool = True, regenerate: bool = False) -> Problem:
    """The seam at 5 mm, resampled (`Seam.resample`: positions on the straight segments
    between its points), or regenerated at ``spacing``."""
    seam = SEAMS[name](spacing=spacing if regenerate else SPACINGS[0])
    if not regenerate and spacing != SPACINGS[0]:
        seam = seam.resample(spacing)
    return Problem(robot(), seam, check_between=check)


def feasible(name, spacing, P, check=True, regenerate=False) -> bool:
    return bool(problem(name, spacing, check, regenerate).evaluate(P).feasible[0])


def edge(pr: Problem, good: np.ndarray, bad: np.ndarray, steps: int = 40) -> np.ndarray:
    """The last feasible placement of ``pr`` on the line from ``good`` to ``bad``."""
    lo, hi = 0.0, 1.0
    for _ in range(steps):
        mid = 0.5 * (lo + hi)
        if pr.evaluate(good + mid * (bad - good)).feasible[0]:
            lo = mid
        else:
            hi = mid
    return good + lo * (bad - good)


@cache
def knife_edges(name: str, check: bool = True, count: int = 3) -> tuple:
    """Feasible placements at 5 mm on the edge of feasibility, near the seam's best known
    optimum (found without the check: itself a knife edge): where that is feasible, it and
    bisections from it towards random far placements; else bisections from feasible
    placements around it towards it."""
    pr = problem(name, SPACINGS[0], check)
    B = np.array(best_known_table()[name]["placement"])
    rng = np.random.default_rng(7)
    if pr.evaluate(B).feasible[0]:
        far = B + rng.normal(0, [0.3, 0.0, 0.3, 30, 30, 30], (count - 1, 6))
        return (B, *(edge(pr, B, f) for f in far))
    for scale in (1, 3, 10):
        X = B + scale * rng.normal(0, [0.01, 0.0, 0.01, 1, 1, 1], (1000, 6))
        good = X[pr.evaluate(X, keep_points=False).feasible][:count]
        if len(good):
            break
    return tuple(edge(pr, g, B) for g in good)


def test_envelope_against_reference():
    """The compiled envelope of a path of bounded curvature against sampling."""
    rng = np.random.default_rng(0)
    for a, b, K in rng.normal(0, 1, (200, 3)):
        K = abs(K)
        assert between.envelope(a, b, K) == pytest.approx(
            between_reference.envelope(a, b, K), abs=1e-6
        )
    assert between.envelope(0.0, 0.0, 1.0) == pytest.approx(1 / 8)  # the worst case
    assert between.envelope(0.0, 1.0, 1.0) == 1.0  # a step of K/2 or more: no overshoot


def test_default_optimum_at_every_spacing():
    """The default optimum (a knife edge: q2 at 89.998° of 90°, where it moves 6° a step)
    stays feasible with the check, 5 mm → 0.25 mm."""
    for spacing in SPACINGS:
        assert feasible("curved-panel", spacing, KNIFE)
        assert feasible("curved-panel", spacing, KNIFE, regenerate=True)


def test_kernel_matches_reference():
    """Per point codes, joints and amounts of the compiled check equal the reference's on a
    41-point seam, at knife edges with and without the check (where it bites)."""
    pr = Problem(robot(), builtin.curved_panel(spacing=0.02))
    bare = Problem(robot(), pr.seam, check_between=False)
    rng = np.random.default_rng(3)
    far = KNIFE + rng.normal(0, [0.3, 0.0, 0.3, 30, 30, 30], (6, 6))
    X = [KNIFE, *(edge(bare, KNIFE, f) for f in far), *(edge(pr, KNIFE, f) for f in far[:2])]
    for P in X:
        ev = pr.evaluate(np.asarray(P))
        ref = reference_evaluate(pr, np.asarray(P))
        assert ev.feasible[0] == ref.feasible
        np.testing.assert_array_equal(ev.reason[0], ref.reason)
        np.testing.assert_array_equal(ev.reason_joint[0], ref.reason_joint)
        np.testing.assert_allclose(ev.reason_amount[0], ref.reason_amount, rtol=1e-6, atol=1e-9)
        assert ev.violation[0] == pytest.approx(ref.violation, rel=1e-6)
        assert ev.cell_violation[0] == pytest.approx(ref.cell_violation, rel=1e-6, abs=1e-9)


def test_a_joint_peaking_between_points():
    """q2 on a parabola whose top (0.001 rad past the limit) lies between points 2 and 3,
    every point 0.009 rad inside: a limit failure at the point nearer the top, with the
    excess the envelope says (compiled and reference alike); 0.02 rad lower, none."""
    pr = Problem(robot(), builtin.curved_panel(spacing=0.2))
    r = pr.robot
    psi = np.arctan2(-r.d[3], r.a[3])
    hi = r.qlim[1, 1]
    for lift, fails in ((0.001, True), (-0.019, False)):
        q = np.zeros((5, 6))
        q[:, 1] = hi + lift - 0.04 * (np.arange(5) - 1.5) ** 2
        q[:, 2] = -np.pi / 2 - r.offset[2] - psi  # β = −90°: far from the reach limits
        buf = np.zeros((layout.N_ROWS, 5))
        buf[layout.ROW_Q : layout.ROW_Q + 6] = q.T
        code, joint = np.zeros(5, np.int8), np.full(5, -1, np.int16)
        amount, excess = np.zeros(5), np.zeros(5)
        args = (r.qlim[:, 0].copy(), r.qlim[:, 1].copy(), r.offset[2] + psi)
        between.segment_limits(buf, *args, code, joint, amount, excess)
        why = (np.zeros(5, np.int8), np.full(5, -1, np.int8), np.zeros(5))
        ref_excess = np.zeros(5)
        between_reference.segment_limits(pr, q, np.ones(5, bool), why, ref_excess)
        np.testing.assert_array_equal(code, why[0])
        np.testing.assert_allclose(amount, why[2], atol=1e-9)
        assert bool(code.any()) == fails
        if fails:
            assert code[2] == Failure.LIMIT and joint[2] == 1  # a tie: the later end
            # K = 2 · 0.08, the envelope's top: hi + lift − 0.01 + K/8 above the chord
            assert amount[2] == pytest.approx(lift - 0.01 + 0.02, abs=1e-12)


def _limit_buffers(rng, trials, n):
    """Joint paths that graze their limits between points, elbows near full stretch,
    unreachable points (some not finite) and points failing already, as
    `kernel.follow_joints` leaves them: ``(buf, code)`` per trial and the limits' and
    elbow's arguments of `between.segment_limits`."""
    r = robot()
    lo, hi = r.qlim[:, 0], r.qlim[:, 1]
    psi = np.arctan2(-r.d[3], r.a[3])
    beta0 = r.offset[2] + psi
    s = np.arange(n) - rng.uniform(0, n, (trials, 1, 1))
    top = np.where(rng.random((trials, 6, 1)) < 0.5, lo[:, None], hi[:, None])
    sign = np.where(top == hi[:, None], -1.0, 1.0)
    bend = 10.0 ** rng.uniform(-6, -2, (trials, 6, 1))
    lift = rng.normal(0, 1e-3, (trials, 6, 1))
    q = top + sign * (bend * s**2 - lift)  # each joint's parabola peaks near its limit
    beta = (
        rng.choice([0.0, np.pi], (trials, 1))
        + rng.normal(0, 3e-3, (trials, 1))
        + (rng.normal(0, 1e-4, (trials, 1)) * s[:, 0] ** 2)
    )
    q[:, 2] = np.where(rng.random((trials, 1)) < 0.5, beta - beta0, q[:, 2])
    buf = np.zeros((trials, layout.N_ROWS, n))
    buf[:, layout.ROW_Q : layout.ROW_Q + 6] = q
    code = np.zeros((trials, n), np.int8)
    gone = rng.random((trials, n)) < 0.05
    buf[:, layout.ROW_DEFICIT][gone] = 0.01
    code[gone] = Failure.UNREACHABLE
    nan = gone & (rng.random((trials, n)) < 0.3)
    buf[:, layout.ROW_Q + 1][nan] = np.nan
    code[~gone & (rng.random((trials, n)) < 0.05)] = Failure.LIMIT
    return buf, code, (lo.copy(), hi.copy(), beta0)


def test_the_screen_leaves_out_only_segments_that_mark_nothing():
    """`between.segment_limits` with its screen and without: the same codes, joints,
    amounts and excess, bit for bit, on paths that graze the limits and the reach between
    points (most of them marked), on flat segments whose envelope tops each joint's limit
    by the tolerance plus −1e-9 … 1e-8 rad, and on elbows passing through full stretch
    between points; at joints far from every limit the screen keeps no segment."""
    rng = np.random.default_rng(7)
    bufs, codes, args = _limit_buffers(rng, 600, 40)
    marked = 0
    for buf, code0 in zip(bufs, codes, strict=True):
        got = []
        for screen in (False, True):
            code, joint = code0.copy(), np.full(40, -1, np.int16)
            amount, excess = np.zeros(40), np.zeros(40)
            between.segment_limits(buf, *args, code, joint, amount, excess, screen)
            got.append((code, joint, amount, excess))
        for a, b in zip(*got, strict=True):
            np.testing.assert_array_equal(a, b)
        marked += int((got[0][0] != code0).any())
    assert marked > 300  # the limits are met between points in most trials
    _lo, hi, beta0 = args
    tight, hits = 0, 0
    for j in range(7):  # a flat segment 1 → 2 between neighbours 3δ lower: K = CURVE · 3δ
        for eps in np.linspace(-1e-9, 1e-8, 23):
            delta = 10.0 ** rng.uniform(-5, -2)
            buf = np.zeros((layout.N_ROWS, 4))
            path = np.array([-3.0, 0.0, 0.0, -3.0]) * delta
            top = CURVE * 3.0 * delta / 8.0  # the envelope's rise over the segment
            if j < 6:  # joint j's envelope tops its limit by the tolerance plus eps
                buf[layout.ROW_Q + j] = hi[j] - top + ANGLE_TOL + eps + path
            else:  # the elbow through full stretch (β through 0 or π): cos β's envelope
                # passes ±1 by about δ²/3 between points where it stays inside
                d = 10.0 ** rng.uniform(-5.5, -4.0)
                buf[layout.ROW_Q + 2] = (
                    rng.choice([0.0, np.pi]) + np.array([-2, -0.5, 0.5, 2]) * d - beta0
                )
            got = []
            for screen in (False, True):
                code, joint = np.zeros(4, np.int8), np.full(4, -1, np.int16)
                amount, excess = np.zeros(4), np.zeros(4)
                between.segment_limits(buf, *args, code, joint, amount, excess, screen)
                got.append((code, joint, amount, excess))
            for a, b in zip(*got, strict=True):
                np.testing.assert_array_equal(a, b)
            tight += 1
            hits += int(got[0][0].any())
    assert 0.2 * tight < hits < tight  # both sides of the edge
    wanted = np.ones(39, bool)
    between._screen(np.zeros_like(bufs[0]), *args, wanted)  # every joint at 0, β = beta0
    assert not wanted.any()


def test_seam_segments_against_the_keep_out():
    """A chord between two points outside the keep-out that cuts into it: the compiled
    depth against sampling, and the exact value."""
    pts = np.array([[1.1, -0.5, 0.5], [1.1, 0.5, 0.5], [1.3, 0.6, 0.5]])
    got = between.seam_keepout(pts, 1.2, 1.5)
    assert got == pytest.approx(1.2 - 1.1, abs=1e-12)
    assert got == pytest.approx(between_reference.seam_keepout(pts, 1.2, 1.5), abs=1e-9)
    high = pts + np.array([0.0, 0.0, 2.0])  # above the cylinder: nothing
    assert between.seam_keepout(high, 1.2, 1.5) == 0.0


def test_the_need_bound_is_never_below_the_needs():
    """`between.need_bound`, the broad phase's first cut, against the cut of the needs
    themselves (`between.needs`): never below, on capsule paths that walk, curve and zigzag
    (where the bound is reached: each step ±s in every coordinate), with points not fine."""
    rng = np.random.default_rng(11)
    k, n, margin = 3, 30, 0.02
    tight = 0.0
    for trial in range(400):
        step = 10.0 ** rng.uniform(-4, -1)
        if trial % 4 == 0:  # zigzag: every coordinate of both ends ±step in turn
            ends = np.cumsum(step * (-1.0) ** np.arange(n) * np.ones((k, 6, 1)), axis=2)
        else:
            ends = np.cumsum(rng.normal(0, step, (k, 6, n)), axis=2)
            ends += rng.normal(0, step, (k, 6, 1)) * (np.arange(n) - n / 2) ** 2 / n
        ok = rng.random(n) > (0.0 if trial % 2 else 0.2)
        ends[:, :, ~ok] = rng.normal(0, 100.0, (k, 6, (~ok).sum()))  # garbage where not fine
        cut = between.needs(ends, ok, margin, np.empty((4, k, n)))
        bound = between.need_bound(ends, ok, margin)
        assert np.all(bound >= cut), trial
        tight = max(tight, float(np.max((cut - margin) / (bound - margin))))
    assert tight > 0.99  # the zigzags reach it


def test_the_keep_out_screen_changes_no_depth():
    """`between.seam_keepout` with its screen and without, bit for bit, on seams of coarse
    and fine steps that pass near, into and above the keep-out cylinder; chords cut into
    it beyond their points in most of them."""
    rng = np.random.default_rng(3)
    cut = 0
    for _ in range(3000):
        n = int(rng.integers(2, 40))
        radius, height = rng.uniform(0.2, 1.0), rng.uniform(0.5, 1.5)
        if rng.random() < 0.5:  # a random walk, anywhere
            start = rng.uniform(-1.5, 1.5, 3) * [1, 1, 0.8] + [0, 0, 0.7]
            steps = rng.normal(0, 10.0 ** rng.uniform(-3, -0.5), (n, 3))
            pts = start + np.cumsum(steps, axis=0)
        else:  # a chord past or through the axis, its ends outside the radius
            n = int(rng.integers(2, 6)) if rng.random() < 0.5 else n
            a, b = rng.uniform(0, 2 * np.pi, 2)
            way = np.array([[np.cos(a), np.sin(a)], [np.cos(b), np.sin(b)]])
            ends = radius * rng.uniform(1.0, 5.0 if rng.random() < 0.5 else 1.3, (2, 1)) * way
            t = np.linspace(0, 1, n)
            z = rng.uniform(-0.2, height + 0.2, 2)
            pts = np.column_stack(
                [ends[0] + t[:, None] * (ends[1] - ends[0]), z[0] + t * (z[1] - z[0])]
            )
        plain = between.seam_keepout(pts, radius, height, False)
        assert between.seam_keepout(pts, radius, height) == plain
        cut += plain > 0.0
    assert cut > 600


@pytest.mark.parametrize("name", list(SEAMS))
def test_finer_spacing_never_infeasible(name):
    """5 mm → 1 mm → 0.25 mm at knife-edge placements of the check: the 5 mm seam
    resampled, and for seams with exact tangents regenerated."""
    edges = knife_edges(name)
    assert len(edges) >= 1  # the test sees placements
    for P in edges:
        for spacing in SPACINGS:
            assert feasible(name, spacing, P), (name, P.tolist(), spacing)
            if name in EXACT:
                assert feasible(name, spacing, P, regenerate=True), (name, P.tolist(), spacing)


def test_without_the_check_a_finer_spacing_fails():
    """What the check prevents: knife edges found at the points only, on the built-in
    seams, that a finer spacing turns infeasible."""
    broken = 0
    for name in ("curved-panel", "straight", "saddle"):
        for P in knife_edges(name, check=False):
            broken += not feasible(name, SPACINGS[-1], P, check=False, regenerate=True)
    assert broken >= 1
