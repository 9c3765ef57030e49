"""Local workers run with one BLAS thread and single-threaded software rendering, and can
start before the first result is asked for."""

from __future__ import annotations

import os
import time
from contextlib import closing
from pathlib import Path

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


def _touch(job: int, folder: str) -> int:
    (Path(folder) / f"{job}.started").touch()
    return job


@pytest.mark.parametrize("start", [True, False])
def test_start_runs_the_first_jobs_before_the_first_result_is_asked_for(
    tmp_path: Path, start: bool
) -> None:
    results = run_ordered(_touch, range(6), str(tmp_path), engine=Engine(workers=2), start=start)
    with closing(results):
        deadline = time.monotonic() + 60
        while start and len(list(tmp_path.glob("*.started"))) < 4 and time.monotonic() < deadline:
            time.sleep(0.05)
        time.sleep(0.2)
        started = sorted(int(p.stem.split(".")[0]) for p in tmp_path.glob("*.started"))
        # 2 x workers jobs are submitted ahead; without ``start`` nothing runs yet
        assert started == ([0, 1, 2, 3] if start else [])
        assert list(results) == list(range(6))


def test_closing_a_started_run_before_its_first_result_stops_its_workers(tmp_path: Path) -> None:
    results = run_ordered(_touch, range(50), str(tmp_path), engine=Engine(workers=2), start=True)
    results.close()
    assert len(list(tmp_path.glob("*.started"))) <= 4  # only the jobs submitted ahead ran
    with pytest.raises(StopIteration):
        next(results)
