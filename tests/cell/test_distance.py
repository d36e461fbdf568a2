"""The compiled segment distances (`cell.distance`) against dense sampling + a 1-D search."""

import numpy as np
import pytest

from weldplace.cell.distance import point_box, segment_box_apart, segment_cylinder
from weldplace.cell.distance import segment_box as _segment_box
from weldplace.objective.collision_reference import (
    box_signed_distance,
    cylinder_signed_distance,
    segment_min,
)

RNG = np.random.default_rng(15)
HALF = np.array([0.45, 0.3, 0.125])


def segment_box(a, b, h):
    return _segment_box(tuple(a), tuple(b), tuple(h), np.full(11, np.nan))  # scratch


def _segments(n, spread):
    return [(RNG.uniform(-spread, spread, 3), RNG.uniform(-spread, spread, 3)) for _ in range(n)]


@pytest.mark.parametrize("spread", [0.2, 0.6, 2.0])
def test_segment_box_matches_sampling(spread):
    """Inside, crossing and outside segments (negative, mixed and positive distances)."""
    seen = []
    for a, b in _segments(40, spread):
        ref = segment_min(lambda p: box_signed_distance(p, -HALF, HALF), a, b)
        assert segment_box(a, b, HALF) == pytest.approx(ref, abs=1e-9)
        seen.append(ref)
    assert min(seen) < 0.0 or spread > 1.0  # penetrating cases are among them
    assert max(seen) > 0.0 or spread < 0.3


def test_segment_box_apart_is_the_general_algorithm():
    """The mesh check's box bound (`segment_box_apart`: outside candidates only, no
    sorting, one square root) is `segment_box` to the bit where the segment is apart from
    the box, and 0 where it meets it: on segments near the box (grazing edges and faces)
    and far from it."""
    rng = np.random.default_rng(7)
    apart = 0
    for spread in (0.5, 0.8, 3.0):
        for _ in range(4000):
            a, b = rng.uniform(-spread, spread, 3), rng.uniform(-spread, spread, 3)
            full = segment_box(a, b, HALF)
            lower = segment_box_apart(tuple(a), tuple(b - a), tuple(HALF))
            apart += full > 0.0
            assert lower == (full if full > 0.0 else 0.0), (a, b)
    assert 3000 < apart < 12000  # both kinds among them


def test_segment_box_special_cases():
    h = HALF
    # parallel to a face, 0.1 above it: 0.1; an end inside: its depth; through the centre
    assert segment_box(np.array([-1.0, 0.0, 0.225]), np.array([1.0, 0.0, 0.225]), h) == (
        pytest.approx(0.1, abs=1e-12)
    )
    assert segment_box(np.array([0.0, 0.0, 0.1]), np.array([0.0, 0.0, 3.0]), h) == (
        pytest.approx(-0.025, abs=1e-12)
    )
    assert segment_box(np.array([-2.0, 0.0, 0.0]), np.array([2.0, 0.0, 0.0]), h) == (
        pytest.approx(-0.125, abs=1e-12)
    )
    # a point segment is the point's distance (both ends the same)
    p = np.array([0.6, 0.5, 0.3])
    assert segment_box(p, p.copy(), h) == pytest.approx(point_box(*p, *h), abs=1e-12)
    # nearest to an edge: the corner region
    d = segment_box(np.array([0.55, 0.4, -1.0]), np.array([0.55, 0.4, 1.0]), h)
    assert d == pytest.approx(np.hypot(0.1, 0.1), abs=1e-12)


@pytest.mark.parametrize("spread", [0.3, 1.5])
def test_segment_cylinder_matches_sampling(spread):
    r, H = 0.25, 0.8
    seen = []
    for a, b in _segments(30, spread):
        a[2] += 0.4
        b[2] += 0.4
        ref = segment_min(lambda p: cylinder_signed_distance(p, r, 0.0, H), a, b)
        assert segment_cylinder(tuple(a), tuple(b), r, H) == pytest.approx(ref, abs=1e-9)
        seen.append(ref)
    assert min(seen) < 0.0 < max(seen)


def test_fast_sincos_matches_libm():
    """The kernel's branch-free sin/cos (`cell.collision.fast_sincos`) over four turns each
    way, quadrant boundaries included."""
    from numba import njit

    from weldplace.cell.collision import fast_sincos

    @njit
    def both(x):
        s, c = np.empty_like(x), np.empty_like(x)
        for i in range(x.shape[0]):
            s[i], c[i] = fast_sincos(x[i])
        return s, c

    x = np.concatenate([RNG.uniform(-8 * np.pi, 8 * np.pi, 20000), np.arange(-16, 17) * np.pi / 4])
    s, c = both(x)
    np.testing.assert_allclose(s, np.sin(x), rtol=0, atol=4e-15)
    np.testing.assert_allclose(c, np.cos(x), rtol=0, atol=4e-15)
