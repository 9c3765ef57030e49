"""Interruptions that a library swallowed, kept until the next commit point.

The handlers of :mod:`rrs.cli.signals` turn SIGINT and SIGTERM into
:class:`~rrs.core.errors.Interrupted`. Python ignores an exception raised while it runs an
at-fork hook, a ``__del__`` or a weakref callback (it prints "Exception ignored in ..."),
and lerobot forks its video encoders, so a Ctrl-C that lands there would be lost and the
command would finish and commit its output. The handler therefore also records the
interruption here, and :func:`raise_pending` raises it again where the toolkit checks:
after each result of :func:`dataset_tools.engine.run_ordered` and before an atomic output
is renamed into place (:func:`dataset_tools.output_paths.replace_dir`).

The record lives as long as the handlers are installed (:func:`forget` on the way out).
"""

from __future__ import annotations

from rrs.core.errors import Interrupted

#: ``(signum, name)`` of the interruption received, if any.
_received: list[tuple[int, str]] = []


def record(signum: int, name: str) -> None:
    """Note that signal ``signum`` (``name``, e.g. ``"SIGINT"``) arrived."""
    if not _received:
        _received.append((signum, name))


def raise_pending() -> None:
    """Raise :class:`Interrupted` if a signal arrived (once raised, it is forgotten)."""
    if _received:
        signum, name = _received.pop()
        raise Interrupted(signum, name)


def forget() -> None:
    """Drop the record (the signal handlers are being removed)."""
    _received.clear()
