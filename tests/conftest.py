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


def _placements(name: str):
    """Three placements for seam ``name``: its best known (feasible: every path runs), one
    near it and one far."""
    import numpy as np

    from weldplace.objective.best_known import best_known_table

    P = np.array([best_known_table()[name]["placement"]])
    return np.vstack([P, P + np.array([0.05, 0.0, 0.02, 1.0, -1.0, 2.0]), np.zeros(6)])


def _warm_kernel() -> float:
    """The kernel (objective/kernel.py `evaluate_batch`, with cell/*, objective/between and
    robot/exact_ik compiled into it) on the lean and the per-point path, the robust check
    (objective/robust.py: its vertex check shares callees with the kernel) and the
    resonance constraint (robot/eigen.py: compiled by `_warm_rest` while the kernel
    compiles, loaded here), on a short seam."""
    from weldplace.objective.best_known import case_problem
    from weldplace.objective.robust import vertex_cell_violation
    from weldplace.objective.spec import ProblemSpec

    t0 = time.perf_counter()
    name = "straight"
    P2 = _placements(name)
    problem = ProblemSpec(seam=name, spacing_mm=60.0).build()  # cell, between, tolerance
    problem.evaluate(P2)
    problem.fitness(P2)
    problem.robust_feasible(P2)
    case_problem(name, spacing=0.06).evaluate(P2)  # knife edge: no between, no tolerance
    spec = ProblemSpec(  # the other objective and the resonance constraint
        seam=name, spacing_mm=60.0, min_frequency_margin_pct=5.0, objective="deviation"
    )
    spec.build().fitness(P2)
    vertex_cell_violation(problem.kernel_input, P2, problem.tolerance)
    return time.perf_counter() - t0


def _warm_rest() -> float:
    """The compiled code outside the kernel: robot/eigen.py (its resonance constraint
    first: `_warm_kernel` loads it after ~4 min of compiling the kernel, cold),
    positioner/ladder.py, cell/meshbuild.py, cell/meshgrid.py and robust.py's joint
    allowance (no callee shared with the kernel)."""
    import numpy as np
    import trimesh

    from weldplace.cell.meshbuild import mesh_grid
    from weldplace.cell.meshgrid import capsule_clearance, distances
    from weldplace.objective.resonance import frequency_violation
    from weldplace.objective.robust import joint_allowance
    from weldplace.positioner.ladder import explicit_dp, grid_dp, window_max
    from weldplace.robot.eigen import generalized_eigvalsh
    from weldplace.robot.modes import natural_frequencies

    t0 = time.perf_counter()
    robot = load_robot("fsw-heavy")
    frequency_violation(robot, np.full((2, 3, 6), 0.3), np.ones(2, bool), 1000.0, 5.0)
    natural_frequencies(robot, np.zeros((2, 6)))
    generalized_eigvalsh(np.tile(2.0 * np.eye(6), (2, 1, 1)), np.tile(np.eye(6), (2, 1, 1)))
    q = np.full((2, 3, 6), 0.3)
    joint_allowance(robot, np.zeros((2, 6)), q, np.tile(np.eye(4), (3, 1, 1)), (1e-3, 0.1))
    rng = np.random.default_rng(0)
    S, Q = rng.random((3, 4)), rng.normal(0, 0.2, (3, 4, 6))
    grid_dp(S, Q, np.arange(4), (2, 2), np.ones((2, 2), np.int64), 0.3)
    window_max(rng.random(4), (2, 2), (1, 1))
    explicit_dp(S, rng.uniform(-1, 1, (3, 4, 2)), Q, np.full((2, 2), 0.9), 0.5)
    grid = mesh_grid(trimesh.creation.box(extents=(0.1, 0.1, 0.1)), 0.02)  # _band
    distances(grid, np.full((2, 3), 0.1))
    capsule_clearance(grid, np.full(3, 0.05), np.full(3, 0.15), 0.01)
    return time.perf_counter() - t0


def warm_numba_cache() -> tuple[float, float, float]:
    """Call every compiled (``@njit(cache=True)``) entry point of weldplace once on tiny
    inputs, so that numba's on-disk cache holds them: the kernel in one process, the rest
    in another (numba compiles on one core; they share no compiled callee of another
    signature, so no two processes write one function's cache index at once). Returns the
    seconds of the whole and of each part.

    The xdist controller does this before its workers start (`pytest_configure`): else both
    workers compile the same kernel at once (~3 min each, cold) and write the same cache
    files. With a warm cache it only loads them (a few seconds)."""
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor

    t0 = time.perf_counter()
    with ProcessPoolExecutor(2, mp_context=multiprocessing.get_context("spawn")) as pool:
        kernel, rest = pool.submit(_warm_kernel), pool.submit(_warm_rest)
        parts = kernel.result(), rest.result()
    return time.perf_counter() - t0, *parts


def pytest_configure(config):
    """Warm numba's cache in the xdist controller, before its workers start (not in a
    worker: those have ``workerinput``; not in a plain run: it compiles as it goes)."""
    if hasattr(config, "workerinput") or _xdist_workers(config) < 2:
        return
    if config.option.collectonly or os.environ.get("WELDPLACE_NO_WARMUP"):
        return
    try:
        config._weldplace_warmup_s = warm_numba_cache()
    except Exception as exc:  # only a head start: the tests compile what it missed
        config._weldplace_warmup_error = f"{type(exc).__name__}: {exc}"


def pytest_report_header(config):
    s = getattr(config, "_weldplace_warmup_s", None)
    if s is None:
        err = getattr(config, "_weldplace_warmup_error", None)
        return None if err is None else f"numba cache warm-up failed (the tests compile): {err}"
    return "numba cache warmed in {:.1f} s (kernel {:.1f} s, the rest {:.1f} s)".format(*s)


@pytest.fixture(scope="session")
def robot():
    return load_robot("fsw-heavy")
