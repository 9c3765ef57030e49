"""Episodes across worker processes, results in episode order whatever the worker count.

Each episode is an independent job (:func:`rrs.augment.episode.augment_episode`); a job
depends only on its inputs and the shared settings, so collecting the results in
submission order gives the same output for 1 or N workers. At most ``2 * workers`` jobs
are in flight, which bounds memory on large datasets. Workers are started with ``spawn``
(no inherited threads or GL contexts) and with one BLAS thread each.
"""

from __future__ import annotations

import multiprocessing
import os
from collections import deque
from collections.abc import Callable, Iterable, Iterator
from concurrent.futures import Future, ProcessPoolExecutor
from contextlib import contextmanager
from typing import TypeVar

from rrs.errors import ConfigError

J = TypeVar("J")
R = TypeVar("R")
S = TypeVar("S")

_THREAD_VARS = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")


@contextmanager
def _single_threaded_children() -> Iterator[None]:
    """Spawned children read these variables when numpy loads; the parent's are restored."""
    old = {k: os.environ.get(k) for k in _THREAD_VARS}
    os.environ.update({k: "1" for k in _THREAD_VARS})
    try:
        yield
    finally:
        for k, v in old.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v


def run_ordered(
    func: Callable[[J, S], R],
    jobs: Iterable[J],
    shared: S,
    *,
    workers: int,
    on_done: Callable[[R], None] | None = None,
) -> Iterator[R]:
    """``func(job, shared)`` for every job, yielded in job order.

    Args:
        func: A module-level function (picklable).
        jobs: The jobs, consumed lazily.
        shared: Settings passed with every job.
        workers: Processes; 1 runs in this process.
        on_done: Called with each result as it is yielded (progress).
    """
    if workers < 1:
        raise ConfigError(f"workers={workers}: must be at least 1")
    if workers == 1:
        for job in jobs:
            result = func(job, shared)
            if on_done is not None:
                on_done(result)
            yield result
        return
    ctx = multiprocessing.get_context("spawn")
    with _single_threaded_children(), ProcessPoolExecutor(workers, mp_context=ctx) as pool:
        pending: deque[Future[R]] = deque()
        it = iter(jobs)
        for job in it:
            pending.append(pool.submit(func, job, shared))
            if len(pending) >= 2 * workers:
                break
        try:
            while pending:
                result = pending.popleft().result()
                nxt = next(it, None)
                if nxt is not None:
                    pending.append(pool.submit(func, nxt, shared))
                if on_done is not None:
                    on_done(result)
                yield result
        finally:  # a failed job or an abandoned iteration: drop what has not started
            for f in pending:
                f.cancel()
