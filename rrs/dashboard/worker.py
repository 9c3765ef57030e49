"""One thread that owns a robot: it runs the jobs handed to it and, between them, a
periodic step.

The simulator's GL contexts belong to the thread that made them, and a real robot wants
one caller too, so everything that touches the robot runs here: :meth:`Worker.call` hands
a job over and waits for its result or its error (re-raised in the caller's thread). While
``period()`` gives a period (s), ``step()`` runs that often; ``after()`` runs after every
job and every step (the session renders its frames and state there), before a waiting
caller is answered.
"""

from __future__ import annotations

import queue
import threading
import time
from collections.abc import Callable
from concurrent.futures import Future
from typing import Any

Job = tuple[Callable[[], Any], "Future[Any]"]


class Worker:
    """The thread (see the module docstring)."""

    def __init__(self, *, step: Callable[[], None], period: Callable[[], float | None],
                 after: Callable[[], None], name: str = "rrs-worker") -> None:  # fmt: skip
        self._step, self._period, self._after = step, period, after
        self._jobs: queue.Queue[Job] = queue.Queue()
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name=name, daemon=True)
        self._thread.start()

    def submit(self, fn: Callable[[], Any]) -> Future[Any]:
        """Run ``fn`` in the thread; its future."""
        fut: Future[Any] = Future()
        self._jobs.put((fn, fut))
        return fut

    def call(self, fn: Callable[[], Any], timeout: float = 120.0) -> Any:
        """Run ``fn`` in the thread and wait for its result (its error is raised here)."""
        return self.submit(fn).result(timeout)

    def close(self, last: Callable[[], Any], timeout: float = 30.0) -> None:
        """Run ``last`` (after the jobs already handed over), then end the thread."""
        self.submit(last)
        self.submit(self._stop.set)
        self._thread.join(timeout)

    def _run(self) -> None:
        due = time.monotonic()
        while not self._stop.is_set():
            period = self._period()
            wait = 0.1 if period is None else max(0.0, due - time.monotonic())
            try:
                fn, fut = self._jobs.get(timeout=wait)
            except queue.Empty:
                pass
            else:
                self._job(fn, fut)
                continue
            if period is not None and time.monotonic() >= due:
                due = max(due + period, time.monotonic() - 0.5)
                self._step()
                self._after()

    def _job(self, fn: Callable[[], Any], fut: Future[Any]) -> None:
        try:
            result = fn()
        except BaseException as exc:  # handed to the caller, who reports it
            self._after()
            fut.set_exception(exc)
        else:
            self._after()  # before the caller reads what changed
            fut.set_result(result)
