"""SIGINT and SIGTERM as exceptions, so that interrupted writes clean up after themselves.

``timeout``, SLURM and ``docker stop`` send SIGTERM, whose default action kills Python
without running any ``finally``: the temporary sibling of an output folder would stay
behind. Inside :func:`interrupts_as_exceptions` both signals raise
:class:`~rrs.core.errors.Interrupted` in the main thread instead; a second signal during the
clean-up is ignored so the clean-up finishes. Each interruption is also recorded
(:mod:`rrs.core.interrupts`), so one that a library swallowed still stops the run at the
next check instead of letting it commit its output.
"""

from __future__ import annotations

import contextlib
import signal
import threading
from collections.abc import Iterator
from types import FrameType
from typing import Any

from rrs.core import interrupts
from rrs.core.errors import Interrupted

#: The signals turned into :class:`Interrupted`, with their exit codes 130 and 143.
SIGNALS = (signal.SIGINT, signal.SIGTERM)


def _raise(signum: int, frame: FrameType | None) -> None:
    for s in SIGNALS:  # let the clean-up on the way out finish
        signal.signal(s, signal.SIG_IGN)
    name = signal.Signals(signum).name
    interrupts.record(signum, name)  # raised again at the next check if this one is lost
    raise Interrupted(signum, name)


@contextlib.contextmanager
def interrupts_as_exceptions() -> Iterator[None]:
    """Within the block, SIGINT/SIGTERM raise :class:`Interrupted`; handlers restored after.

    Outside the main thread (where Python cannot install handlers) this does nothing.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous: dict[signal.Signals, Any] = {s: signal.getsignal(s) for s in SIGNALS}
    try:
        for s in SIGNALS:
            signal.signal(s, _raise)
        yield
    finally:
        for s, handler in previous.items():
            signal.signal(s, handler)
        interrupts.forget()
