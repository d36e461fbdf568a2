"""Weld seams: ordered tool poses in the workpiece frame (docs/model.md §5)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from weldplace.errors import SeamError
from weldplace.geometry import homogeneous, tool_rotation

#: Most seam points a problem takes. Memory is about `BYTES_PER_POINT` per point (seam
#: arrays, tool poses, the kernel's seam rows and one placement's per-point results).
MAX_POINTS = 3_000_000
BYTES_PER_POINT = 600


def check_size(n: int, what: str) -> None:
    """Refuse, before allocating anything, a seam of more than `MAX_POINTS` points."""
    if n > MAX_POINTS:
        raise SeamError(
            f"{what}: {n:,} points would need about {n * BYTES_PER_POINT / 2**30:.1f} GiB "
            f"(at most {MAX_POINTS:,} points, {MAX_POINTS * BYTES_PER_POINT / 2**30:.1f} GiB)",
            "use a coarser --spacing",
        )


@dataclass(frozen=True, eq=False)
class Seam:
    """An ordered weld path in the workpiece frame, rows in feed order.

    Attributes
    ----------
    name : str
    points : (n, 3) [m]
    normals : (n, 3)
        Unit outward surface normals.
    tangents : (n, 3)
        Unit feed tangents.
    tilt : float [rad]
        Tool tilt, the spindle top leaning toward the feed.
    fixture : (2, 3) [m] or None
        Lower and upper corner of the fixture box, axis-aligned in the workpiece frame.
    """

    name: str
    points: np.ndarray
    normals: np.ndarray
    tangents: np.ndarray
    tilt: float = 0.0
    fixture: np.ndarray | None = None

    def __post_init__(self) -> None:
        for name in ("points", "normals", "tangents", "fixture"):
            value = getattr(self, name)
            if value is not None:
                arr = np.array(value, dtype=float)
                arr.setflags(write=False)
                object.__setattr__(self, name, arr)

    @property
    def n(self) -> int:
        return len(self.points)

    @property
    def poses(self) -> np.ndarray:
        """Tool poses ``(n, 4, 4)`` in the workpiece frame (z = −n, x = feed, tilt)."""
        return homogeneous(tool_rotation(self.tangents, self.normals, self.tilt), self.points)

    @property
    def length(self) -> float:
        """Polyline length [m]."""
        return float(np.sum(np.linalg.norm(np.diff(self.points, axis=0), axis=1)))

    def with_tilt(self, tilt: float) -> Seam:
        """The same seam with another tool tilt [rad]."""
        return Seam(self.name, self.points, self.normals, self.tangents, tilt, self.fixture)

    def subsample(self, count: int) -> Seam:
        """Every k-th pose, ``count`` of them (ends kept): a coarse seam for a first search."""
        idx = np.unique(np.round(np.linspace(0, self.n - 1, max(2, count))).astype(int))
        pick = (self.points[idx], self.normals[idx], self.tangents[idx])
        return Seam(self.name, *pick, self.tilt, self.fixture)

    def resample(self, spacing: float) -> Seam:
        """Resample to ``spacing`` [m] along the arc length (ends kept, linear in between)."""
        if not spacing > 0.0:
            raise SeamError(f"seam {self.name}: spacing must be > 0 m, got {spacing}")
        s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(self.points, axis=0), axis=1))])
        count = max(round(s[-1] / spacing), 1) + 1
        check_size(count, f"seam {self.name} at {1e3 * spacing:g} mm spacing")
        t = np.linspace(0.0, s[-1], count)

        def interp(v: np.ndarray) -> np.ndarray:
            return np.stack([np.interp(t, s, v[:, k]) for k in range(3)], axis=1)

        def unit(v: np.ndarray) -> np.ndarray:
            return v / np.linalg.norm(v, axis=1, keepdims=True)

        return Seam(
            self.name,
            interp(self.points),
            unit(interp(self.normals)),
            unit(interp(self.tangents)),
            self.tilt,
            self.fixture,
        )


def make_seam(
    name: str,
    points: np.ndarray,
    normals: np.ndarray,
    tangents: np.ndarray | None = None,
    tilt: float = 0.0,
    fixture: np.ndarray | None = None,
    row_names: list[str] | None = None,
) -> Seam:
    """Validate raw seam data and build a `Seam`.

    Tangents default to the direction of travel (central differences of the points).
    ``row_names`` label the rows in error messages (e.g. "line 7 of seam.csv").

    Raises
    ------
    SeamError
        Naming the first bad row: NaN, repeated point, zero normal, normal parallel to
        the tangent, or fewer than 2 points.
    """
    points = np.asarray(points, dtype=float)
    normals = np.asarray(normals, dtype=float)
    n = len(points)
    label = row_names or [f"point {i + 1}" for i in range(n)]
    if n < 2:
        raise SeamError(f"seam {name}: need at least 2 points, got {n}")
    for arr, what in ((points, "position"), (normals, "normal")):
        bad = ~np.all(np.isfinite(arr), axis=1)
        if bad.any():
            raise SeamError(f"seam {name}: {label[int(np.argmax(bad))]}: {what} is not finite")
    step = np.linalg.norm(np.diff(points, axis=0), axis=1)
    if np.any(step < 1e-9):
        i = int(np.argmax(step < 1e-9)) + 1
        raise SeamError(
            f"seam {name}: {label[i]}: repeats the previous point (zero-length segment)"
        )
    nn = np.linalg.norm(normals, axis=1)
    if np.any(nn < 1e-12):
        raise SeamError(f"seam {name}: {label[int(np.argmax(nn < 1e-12))]}: normal is zero")
    normals = normals / nn[:, None]
    if tangents is None:
        tangents = np.gradient(points, axis=0)
    tangents = np.asarray(tangents, dtype=float)
    bad = ~np.all(np.isfinite(tangents), axis=1)
    if bad.any():
        raise SeamError(f"seam {name}: {label[int(np.argmax(bad))]}: tangent is not finite")
    tn = np.linalg.norm(tangents, axis=1)
    if np.any(tn < 1e-12):
        raise SeamError(f"seam {name}: {label[int(np.argmax(tn < 1e-12))]}: tangent is zero")
    tangents = tangents / tn[:, None]
    sin_angle = np.linalg.norm(np.cross(tangents, normals), axis=1)
    if np.any(sin_angle < 1e-6):
        i = int(np.argmax(sin_angle < 1e-6))
        raise SeamError(f"seam {name}: {label[i]}: normal is parallel to the feed tangent")
    return Seam(name, points, normals, tangents, tilt, fixture)
