"""How many numba threads one call of the compiled kernel gets: the one rule.

Waking the kernel's parallel threads costs tens of microseconds a call, and on a loaded
machine far more (a thread that is descheduled holds the whole call up). Below
`SMALL_WORK` seam-point evaluations a call runs on one thread; at or above it, on every
thread numba was given (never more than the caller allowed: a study worker set to one
thread stays at one). Measured on the 2-core development machine under load
(benchmarks/bench_threads.py, docs/speed.md): 159 calls of 25 one-point placements took
2.5 s on 2 threads and 0.13 s on 1.

`Problem.evaluate` applies it to every kernel call, and `Problem.fitness` to the tolerance
box's check, so the optimizers, the positioner and the map all follow it; `threads_for` is
the context manager for any other caller.

numpy's BLAS gets one thread while a search runs (`one_blas_thread`, in
`optimize.base.Optimizer.minimize` and around NSGA-II): the optimizers' own linear algebra is
6×6 and a few hundred rows at most, and OpenBLAS's threads, once woken by such a product,
spin on the cores the kernel's threads need next (the default search 3.1–3.2 s with one,
3.5–4.1 s without, the same result; docs/speed.md).
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterator

import numba

#: Below this many seam-point evaluations (placements × points) in one call, one thread.
SMALL_WORK = 2_048


def threads_for(work: int, available: int | None = None) -> int:
    """Threads for a call of ``work`` point evaluations: 1 below `SMALL_WORK`, else
    ``available`` (default: numba's current setting)."""
    if work < 0:
        raise ValueError(f"work must be >= 0, got {work}")
    top = numba.get_num_threads() if available is None else available
    return 1 if work < SMALL_WORK else max(1, top)


@contextlib.contextmanager
def kernel_threads(work: int) -> Iterator[int]:
    """Run the block on `threads_for` ``(work)`` numba threads; restore the setting after."""
    before = numba.get_num_threads()
    n = threads_for(work, before)
    if n != before:
        numba.set_num_threads(n)
    try:
        yield n
    finally:
        if n != before:
            numba.set_num_threads(before)


@contextlib.contextmanager
def one_blas_thread() -> Iterator[None]:
    """Run the block with numpy's BLAS (OpenBLAS, MKL, …) on one thread; restore after."""
    from threadpoolctl import threadpool_limits  # here: not at every command's start

    with threadpool_limits(limits=1, user_api="blas"):
        yield
