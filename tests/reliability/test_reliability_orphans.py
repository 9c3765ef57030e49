"""A command with ``--workers 2`` killed with SIGKILL leaves no process behind.

Each command runs as a real ``python -m rrs.cli`` process whose stdout and stderr are pipes
(as a script that runs ``rrs`` and reads its output would have them). Once both of its
worker processes are up (named :data:`~dataset_tools.worker_process.WORKER_NAME`), the test records
every child of the command (the workers and multiprocessing's resource tracker), kills the
command with SIGKILL and asserts that within 5 s every recorded process is gone and both
pipes have reached EOF, i.e. nothing else holds them. A worker that is up first is paused
(SIGSTOP) until the other one is: one worker can otherwise run a small dataset's every job
before the second has started, and the command ends first. A paused process still dies of
the SIGKILL its parent's death sends it.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

from dataset_tools.worker_process import WORKER_NAME

pytestmark = [pytest.mark.slow,
              pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")]

GONE_WITHIN_S = 5.0


def _stat(pid: int) -> tuple[str, int] | None:
    """(state, parent pid) of ``pid``, or None when it no longer exists."""
    try:
        text = Path(f"/proc/{pid}/stat").read_text()
    except (FileNotFoundError, ProcessLookupError):
        return None
    fields = text[text.rindex(")") + 2 :].split()  # after "pid (comm) "
    return fields[0], int(fields[1])


def _children(pid: int) -> list[int]:
    out = []
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit() and (st := _stat(int(entry.name))) and st[1] == pid:
            out.append(int(entry.name))
    return out


def _comm(pid: int) -> str:
    try:
        return Path(f"/proc/{pid}/comm").read_text().strip()
    except (FileNotFoundError, ProcessLookupError):
        return ""


def _alive(pid: int) -> bool:
    st = _stat(pid)
    return st is not None and st[0] != "Z"  # a zombie has exited; only its entry is left


def _drain(stream: object, done: threading.Event) -> None:
    while stream.read(65536):  # type: ignore[attr-defined]
        pass
    done.set()


def _kill_once_workers_are_up(argv: list[str]) -> None:
    env = {**os.environ, "MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl")}
    proc = subprocess.Popen([sys.executable, "-m", "rrs.cli", *argv, "--workers", "2"],
                            env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE)  # fmt: skip
    eof = {name: threading.Event() for name in ("stdout", "stderr")}
    for name, done in eof.items():
        threading.Thread(target=_drain, args=(getattr(proc, name), done), daemon=True).start()
    kids: list[int] = []
    try:
        deadline = time.monotonic() + 240
        while time.monotonic() < deadline and proc.poll() is None:
            kids = _children(proc.pid)
            workers = [k for k in kids if _comm(k) == WORKER_NAME]
            if len(workers) >= 2:
                break
            for k in workers:  # paused until the other is up: a quick run cannot end first
                os.kill(k, signal.SIGSTOP)
            time.sleep(0.02)
        assert proc.poll() is None, f"rrs {argv[0]} ended (exit {proc.returncode}) first"
        assert sum(_comm(k) == WORKER_NAME for k in kids) >= 2, "the workers never came up"
        proc.send_signal(signal.SIGKILL)
        proc.wait(timeout=10)
        killed = time.monotonic()
        while time.monotonic() - killed < GONE_WITHIN_S and any(map(_alive, kids)):
            time.sleep(0.05)
        left = {k: _comm(k) for k in kids if _alive(k)}
        assert not left, f"rrs {argv[0]}: still running {GONE_WITHIN_S} s after SIGKILL: {left}"
        rest = max(0.0, GONE_WITHIN_S - (time.monotonic() - killed))
        for name, done in eof.items():
            assert done.wait(rest), f"rrs {argv[0]}: {name} still open after SIGKILL"
    finally:  # a failed run leaves nothing behind either
        if proc.poll() is None:
            proc.kill()
        for k in {*kids, *_children(proc.pid)}:
            if _alive(k):
                os.kill(k, signal.SIGKILL)


def test_demo_data_workers_die_with_it(tmp_path: Path) -> None:
    _kill_once_workers_are_up(["demo-data", "--out", str(tmp_path / "demo"), "--episodes", "6",
                               "--resolution", "32", "--quiet"])  # fmt: skip


def test_annotate_workers_die_with_it(demo_dataset: Path, tmp_path: Path) -> None:
    _kill_once_workers_are_up(["annotate", str(demo_dataset), "--out", str(tmp_path / "lab"),
                               "--registry", "tabletop", "--quiet"])  # fmt: skip


def test_augment_workers_die_with_it(labelled: Path, tmp_path: Path) -> None:
    _kill_once_workers_are_up(["augment", str(labelled), "--out", str(tmp_path / "rrs"),
                               "--quiet"])  # fmt: skip


def test_validate_replay_workers_die_with_it(augmented: Path) -> None:
    _kill_once_workers_are_up(["validate", str(augmented), "--replay", "40", "--quiet"])
