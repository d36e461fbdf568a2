import os
import time

import pytest

from weldplace.robot.model import load_robot


def _xdist_workers(config) -> int:
    """How many xdist workers this run starts (0: none, or xdist not loaded)."""
    n = getattr(config.option, "numprocesses", None)
    if n in ("auto", "logical"):
        return 2  # xdist resolves it later; more than one either way on a multi-core box
    return int(n or 0)


def warm_numba_cache() -> float:
    """Call every compiled (``@njit(cache=True)``) entry point of weldplace once on tiny
    inputs, so that numba's on-disk cache holds them; returns the seconds it took.

    The xdist controller does this before its workers start (`pytest_configure`): else both
    workers compile the same kernel at once (~3 min each, cold) and write the same cache
    files. With a warm cache it only loads them (a few seconds)."""
    import numpy as np

    from weldplace.cell.meshgrid import MeshGrid, capsule_clearance, distances
    from weldplace.objective.best_known import best_known_table, case_problem
    from weldplace.objective.spec import ProblemSpec
    from weldplace.positioner.ladder import explicit_dp, grid_dp, window_max
    from weldplace.robot.modes import natural_frequencies

    t0 = time.perf_counter()
    name = "straight"
    P = np.array([best_known_table()[name]["placement"]])
    P2 = np.vstack([P, P + np.array([0.05, 0.0, 0.02, 1.0, -1.0, 2.0]), np.zeros(6)])
    # the kernel (objective/kernel.py `evaluate_batch`, with cell/*, objective/between and
    # robot/exact_ik compiled into it), the lean and the per-point path
    spec = ProblemSpec(seam=name, spacing_mm=60.0)
    problem = spec.build()  # default: cell, collisions, between, tolerance (robust.py)
    problem.evaluate(P2)
    problem.fitness(P2)
    problem.robust_feasible(P2)
    case_problem(name, spacing=0.06).evaluate(P2)  # knife edge: no between, no tolerance
    # deflection, the other objective and the resonance constraint (robot/eigen.py)
    ProblemSpec(
        seam=name, spacing_mm=60.0, min_frequency_margin_pct=5.0, objective="deviation"
    ).build().fitness(P2)
    natural_frequencies(problem.robot, np.zeros((2, 6)))
    # positioner/ladder.py
    rng = np.random.default_rng(0)
    S, Q = rng.random((3, 4)), rng.normal(0, 0.2, (3, 4, 6))
    grid_dp(S, Q, np.arange(4), (2, 2), np.ones((2, 2), np.int64), 0.3)
    window_max(rng.random(4), (2, 2), (1, 1))
    explicit_dp(S, rng.uniform(-1, 1, (3, 4, 2)), Q, np.full((2, 2), 0.9), 0.5)
    # cell/meshgrid.py (a mesh obstacle's distance grid)
    values = rng.random((3, 3, 3))
    grid = MeshGrid(np.zeros(3), 0.1, values, 0.2)
    distances(grid, np.full((2, 3), 0.1))
    capsule_clearance(values, grid.origin, 0.1, 0.2, np.full(3, 0.05), np.full(3, 0.15), 0.01)
    return time.perf_counter() - t0


def pytest_configure(config):
    """Warm numba's cache in the xdist controller, before its workers start (not in a
    worker: those have ``workerinput``; not in a plain run: it compiles as it goes)."""
    if hasattr(config, "workerinput") or _xdist_workers(config) < 2:
        return
    if config.option.collectonly or os.environ.get("WELDPLACE_NO_WARMUP"):
        return
    config._weldplace_warmup_s = warm_numba_cache()


def pytest_report_header(config):
    s = getattr(config, "_weldplace_warmup_s", None)
    return None if s is None else f"numba cache warmed in the controller in {s:.1f} s"


@pytest.fixture(scope="session")
def robot():
    return load_robot("fsw-heavy")
