"""A worker process's lifetime: it dies with its parent and holds none of its streams.

Every process the toolkit starts is bound to the process that started it, so that no
worker outlives a run, however the run ends (``SIGKILL``, the OOM killer, a closed
terminal included), and a caller reading the run's output through a pipe gets EOF when
the run is gone:

- the local pool of :mod:`dataset_tools.engine` starts each worker with
  :func:`init_worker`;
- ``rrs train``'s data-loading processes call it from their ``worker_init_fn``;
- child commands (``rrs ablate`` runs ``rrs`` steps) get :func:`bind_to_parent` as
  ``preexec_fn``.

A worker still starting up (importing) when its parent dies ends when it reaches
:func:`init_worker`.
"""

from __future__ import annotations

import ctypes
import os
import signal
import sys
import threading
import time

#: Linux ``prctl(2)`` options: the signal sent at the parent's death; the process name.
_PR_SET_PDEATHSIG, _PR_SET_NAME = 1, 15
#: The name ``ps`` and ``top`` show for a local worker process (Linux).
WORKER_NAME = "rrs-worker"
#: Seconds between two looks at the parent where the kernel cannot watch it (not Linux).
_POLL_S = 0.5


def bind_to_parent(parent_pid: int, *, name: str | None = None) -> None:
    """End this process when ``parent_pid`` dies, however it dies (``SIGKILL`` included).

    On Linux the kernel sends ``SIGKILL`` at the parent's death (``PR_SET_PDEATHSIG``) and
    ``name`` becomes the name ``ps`` shows; elsewhere a daemon thread polls the parent
    every :data:`_POLL_S`. A parent already gone when this is called ends the process at
    once. Used as a worker initializer and as ``preexec_fn`` of child commands.

    Args:
        parent_pid: The process whose death ends this one (``os.getppid()`` at the call).
        name: Process name to show (Linux, at most 15 bytes), or None to keep it.
    """
    if sys.platform.startswith("linux"):
        libc = ctypes.CDLL(None, use_errno=True)
        if libc.prctl(_PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0) != 0:
            raise OSError(ctypes.get_errno(), "prctl(PR_SET_PDEATHSIG) failed")
        if name is not None:
            libc.prctl(_PR_SET_NAME, name.encode()[:15], 0, 0, 0)
    else:
        threading.Thread(target=_watch_parent, args=(parent_pid,), daemon=True).start()
    if os.getppid() != parent_pid:  # it died before the kernel was told to watch it
        os._exit(1)


def _watch_parent(parent_pid: int) -> None:
    while os.getppid() == parent_pid:
        time.sleep(_POLL_S)
    os._exit(1)


def init_worker(parent_pid: int) -> None:
    """Initializer of every local worker process.

    Ctrl-C reaches the whole process group; the worker ignores it and the parent cleans
    up. The worker dies with its parent (:func:`bind_to_parent`), and holds none of the
    parent's standard streams: a caller reading the parent's stdout or stderr through a
    pipe gets EOF as soon as the parent is gone. Workers report through their results.

    Args:
        parent_pid: ``os.getpid()`` of the process that starts the pool.
    """
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    bind_to_parent(parent_pid, name=WORKER_NAME)
    devnull = os.open(os.devnull, os.O_RDWR)
    for fd in (0, 1, 2):
        os.dup2(devnull, fd)
    os.close(devnull)
