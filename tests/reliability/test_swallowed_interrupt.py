"""A Ctrl-C whose exception a library swallowed still stops the run before it commits.

Python ignores an exception raised in a ``__del__`` (or an at-fork hook, where lerobot's
encoder forks): the signal handler runs there, its :class:`Interrupted` is printed as
"Exception ignored" and dropped. The handler's record makes the next check raise it.
"""

from __future__ import annotations

import signal
from pathlib import Path

import pytest

from dataset_tools.engine import Engine, run_ordered
from dataset_tools.output_paths import atomic_output_dir, atomic_write_text
from rrs.cli.signals import interrupts_as_exceptions
from rrs.core import interrupts
from rrs.core.errors import Interrupted

#: pytest reports the exception Python dropped in ``__del__``: that drop is the point here.
pytestmark = pytest.mark.filterwarnings("ignore::pytest.PytestUnraisableExceptionWarning")


class _SwallowsASignal:
    """Receives SIGINT in ``__del__``, where Python ignores the handler's exception."""

    def __del__(self) -> None:
        signal.raise_signal(signal.SIGINT)


def _lose_a_sigint() -> None:
    obj = _SwallowsASignal()
    del obj  # "Exception ignored in ... __del__": Interrupted raised and dropped


def _square(job: int, _: None) -> int:
    return job * job


def test_a_swallowed_interrupt_stops_the_commit_of_an_atomic_output(tmp_path: Path) -> None:
    out = tmp_path / "out"
    with interrupts_as_exceptions():
        with pytest.raises(Interrupted) as got, atomic_output_dir(out) as tmp:
            (tmp / "data.txt").write_text("written")
            _lose_a_sigint()  # the block goes on as if nothing happened
        assert got.value.exit_code == 130
        interrupts.raise_pending()  # raised once, then forgotten
    assert not out.exists()
    assert list(tmp_path.iterdir()) == []  # the temporary sibling is gone too


def test_a_swallowed_interrupt_stops_a_file_write(tmp_path: Path) -> None:
    out = tmp_path / "a.json"
    with interrupts_as_exceptions():
        _lose_a_sigint()
        with pytest.raises(Interrupted):
            atomic_write_text(out, "{}")
    assert list(tmp_path.iterdir()) == []


def test_a_swallowed_interrupt_stops_the_run_at_its_next_result() -> None:
    with interrupts_as_exceptions():
        results = run_ordered(_square, range(5), None, engine=Engine())
        assert next(results) == 0
        _lose_a_sigint()
        with pytest.raises(Interrupted):
            next(results)


def test_nothing_is_pending_once_the_handlers_are_removed(tmp_path: Path) -> None:
    with interrupts_as_exceptions():
        interrupts.record(signal.SIGTERM, "SIGTERM")
    with atomic_output_dir(tmp_path / "out") as tmp:
        (tmp / "x").write_text("x")
    assert (tmp_path / "out" / "x").read_text() == "x"
