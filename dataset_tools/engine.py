"""Where per-episode jobs run: in this process, in local worker processes, or on Ray.

Every stage that works episode by episode (augment, annotate, physics replay, demo
generation) hands its jobs to :func:`run_ordered`. A job depends only on its inputs and the
shared settings, and the results come back in submission order whatever the engine, so the
single writer downstream produces the same bytes for 1 worker, N workers or a Ray cluster.

- ``local``: ``workers`` spawned processes (1 = this process), one BLAS thread each and
  software rendering in the worker's own thread.
- ``ray``: one Ray task per job; ``ray_address`` None starts a local instance with
  ``workers`` CPUs, ``"auto"`` or ``"ray://host:10001"`` joins an existing cluster (started
  with ``ray start``, KubeRay or a SLURM allocation). A task whose worker dies is retried
  (``max_retries``), and its result is the same, so the output is too.

At most ``2 x`` (workers or cluster CPUs) jobs are in flight, which bounds the driver's
memory on large datasets.

A local worker dies with the process that started it, however that one dies (``SIGKILL``
and the OOM killer included: :func:`bind_to_parent`), and holds none of its standard
streams, so a caller reading the command's output through a pipe gets EOF at its death.
Workers report only through their results (:mod:`dataset_tools.worker_process`).

Example::

    engine = Engine(kind="ray", workers=2)
    for result in run_ordered(augment_episode, episodes, settings, engine=engine):
        writer.add(result)
"""

from __future__ import annotations

import multiprocessing
import os
from collections import deque
from collections.abc import Callable, Generator, Iterable, Iterator
from concurrent.futures import ProcessPoolExecutor
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Any, TypeVar

from dataset_tools.worker_process import init_worker
from rrs.core import interrupts
from rrs.core._optional import require
from rrs.core.errors import ConfigError, choice_error

J = TypeVar("J")
R = TypeVar("R")
S = TypeVar("S")

ENGINES = ("local", "ray")
#: What each worker's environment pins: one BLAS thread, and Mesa's software renderer
#: (llvmpipe, MuJoCo's EGL on a CPU) drawing in the calling thread instead of a pool of
#: its own. Workers already fill the cores; with two of them, llvmpipe's threads cost a
#: demo dataset 22 % more render CPU (``benchmarks/bench_demo_data.py``).
_WORKER_ENV = {"OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1", "MKL_NUM_THREADS": "1",
               "LP_NUM_THREADS": "0"}  # fmt: skip


@dataclass(frozen=True)
class Engine:
    """How to run per-episode jobs.

    Attributes:
        kind: ``"local"`` or ``"ray"``.
        workers: Local worker processes (1 runs in this process); for a Ray instance this
            run starts itself, its CPU count.
        ray_address: None: start a local Ray instance; otherwise the address of a running
            cluster (``"auto"``, ``"ray://head:10001"``).
        max_retries: Ray retries of a task whose worker process died.
    """

    kind: str = "local"
    workers: int = 1
    ray_address: str | None = None
    max_retries: int = 3

    def __post_init__(self) -> None:
        if self.kind not in ENGINES:
            raise choice_error("engine", self.kind, ENGINES)
        if self.workers < 1:
            raise ConfigError(f"workers={self.workers}: must be at least 1")
        if self.ray_address is not None and self.kind != "ray":
            raise ConfigError("--ray-address needs --engine ray")
        if self.max_retries < 0:
            raise ConfigError(f"max_retries={self.max_retries}: must be >= 0")


class _Started:
    """What a worker-backed run yields once its first jobs are submitted."""


_STARTED = _Started()


@contextmanager
def _single_threaded_children() -> Iterator[None]:
    """Spawned children read these variables when numpy (or Mesa) loads; the parent's are
    restored."""
    old = {k: os.environ.get(k) for k in _WORKER_ENV}
    os.environ.update(_WORKER_ENV)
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
    engine: Engine = Engine(),
    on_done: Callable[[R], None] | None = None,
    start: bool = False,
) -> OrderedResults[R]:
    """``func(job, shared)`` for every job, yielded in job order.

    Args:
        func: A module-level function (picklable).
        jobs: The jobs, consumed lazily.
        shared: Settings passed with every job (sent once to a Ray cluster).
        engine: Where the jobs run.
        on_done: Called with each result as it is yielded (progress).
        start: Start the workers and submit the first jobs now, not at the first
            ``next()``, so they run while the caller prepares (opens its writer). The
            caller then closes the iterator (``contextlib.closing``) if it may leave before
            exhausting it. Jobs in this process (1 local worker) still run one per
            ``next()``.
    """
    if engine.kind == "ray":
        results: Generator[R | _Started, None, None] = _ray_ordered(func, jobs, shared,
                                                                     engine)  # fmt: skip
    elif engine.workers == 1:
        results = (func(job, shared) for job in jobs)
        start = False
    else:
        results = _pool_ordered(func, jobs, shared, engine.workers)
    if start:
        next(results)  # the workers are up and the first jobs submitted
    return OrderedResults(results, on_done)


class OrderedResults(Iterator[R]):
    """The results of :func:`run_ordered`; ``close()`` shuts its workers down, also before
    the first result."""

    def __init__(self, results: Generator[R | _Started, None, None],
                 on_done: Callable[[R], None] | None) -> None:  # fmt: skip
        self._results, self._on_done = results, on_done

    def __next__(self) -> R:
        result = next(self._results)
        while isinstance(result, _Started):
            result = next(self._results)
        interrupts.raise_pending()  # a signal whose exception a library swallowed
        if self._on_done is not None:
            self._on_done(result)
        return result

    def close(self) -> None:
        self._results.close()


def _bounded(submit: Callable[[J], Any], get: Callable[[Any], R], jobs: Iterable[J],
             in_flight: int, cancel: Callable[[Any], None],
             ) -> Generator[R | _Started, None, None]:  # fmt: skip
    """Submit ahead by ``in_flight`` jobs, yield :data:`_STARTED`, then the results in
    submission order."""
    pending: deque[Any] = deque()
    it = iter(jobs)
    try:
        for job in it:
            pending.append(submit(job))
            if len(pending) >= in_flight:
                break
        yield _STARTED
        while pending:
            result = get(pending.popleft())
            nxt = next(it, None)
            if nxt is not None:
                pending.append(submit(nxt))
            yield result
    finally:  # a failed job or an abandoned iteration: drop what has not run
        for handle in pending:
            cancel(handle)


def _pool_ordered(func: Callable[[J, S], R], jobs: Iterable[J], shared: S,
                  workers: int) -> Generator[R | _Started, None, None]:  # fmt: skip
    ctx = multiprocessing.get_context("spawn")  # no inherited threads or GL contexts
    with _single_threaded_children(), ProcessPoolExecutor(
        workers, mp_context=ctx, initializer=init_worker, initargs=(os.getpid(),)
    ) as pool:
        yield from _bounded(lambda job: pool.submit(func, job, shared),
                            lambda f: f.result(), jobs, 2 * workers,
                            lambda f: f.cancel())  # fmt: skip


def _ray_ordered(func: Callable[[J, S], R], jobs: Iterable[J], shared: S,
                 engine: Engine) -> Generator[R | _Started, None, None]:  # fmt: skip
    ray = require("ray")
    if not ray.is_initialized():
        env = {"env_vars": dict(_WORKER_ENV)}
        if engine.ray_address is None:  # a local instance, talking over loopback only
            ray.init(num_cpus=engine.workers, include_dashboard=False, log_to_driver=False,
                     runtime_env=env, _node_ip_address="127.0.0.1")  # fmt: skip
        else:
            ray.init(address=engine.ray_address, log_to_driver=False, runtime_env=env)
    cpus = max(1, int(ray.cluster_resources().get("CPU", engine.workers)))
    task = ray.remote(num_cpus=1, max_retries=engine.max_retries)(func)
    shared_ref = ray.put(shared)
    yield from _bounded(lambda job: task.remote(job, shared_ref), ray.get, jobs, 2 * cpus,
                        lambda ref: ray.cancel(ref))  # fmt: skip
