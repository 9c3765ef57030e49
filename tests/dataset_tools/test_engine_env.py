"""Local workers run with one BLAS thread and single-threaded software rendering."""

from __future__ import annotations

import os

import pytest

from dataset_tools.engine import Engine, run_ordered

PINNED = {"OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1", "LP_NUM_THREADS": "0"}


def _environment(job: int, names: tuple[str, ...]) -> dict[str, str | None]:
    return {k: os.environ.get(k) for k in names}


def test_workers_pin_blas_and_mesa_threads_and_the_parent_keeps_its_own(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    monkeypatch.setenv("LP_NUM_THREADS", "7")  # the user's own setting, for this process
    monkeypatch.delenv("OMP_NUM_THREADS", raising=False)
    seen = list(run_ordered(_environment, range(2), tuple(PINNED), engine=Engine(workers=2)))
    assert seen == [PINNED, PINNED]
    assert os.environ["LP_NUM_THREADS"] == "7" and "OMP_NUM_THREADS" not in os.environ
