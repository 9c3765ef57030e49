"""A real write process killed with SIGTERM, SIGINT and SIGKILL, then rerun.

SIGTERM and SIGINT: the process removes its temporary sibling, prints one line and exits
143 / 130 without a traceback. SIGKILL leaves the sibling (nothing can run); the rerun
removes it because its process is gone, leaves alone a live write of another host on
shared storage, and writes the dataset.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from dataset_tools.output_paths import MARKER, host_tag

pytestmark = pytest.mark.slow

ARGS = ["demo-data", "--episodes", "1", "--resolution", "32", "--families", "place_one", "--quiet"]


def _start(out: Path) -> subprocess.Popen[str]:
    env = {**os.environ, "MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl")}
    cmd = [sys.executable, "-m", "rrs.cli", *ARGS, "--out", str(out)]
    return subprocess.Popen(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def _temps(out: Path) -> list[Path]:
    return sorted(p for p in out.parent.iterdir() if p.name.startswith(f".{out.name}.tmp-"))


def _kill_mid_write(out: Path, sig: int) -> tuple[int, str, list[Path]]:
    proc = _start(out)
    deadline = time.monotonic() + 300
    while not _temps(out) and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.05)
    assert proc.poll() is None, f"finished before the signal: {proc.communicate()}"
    time.sleep(0.5)  # let it write into the temporary folder
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=120)
    return proc.returncode, err, _temps(out)


@pytest.mark.parametrize(("sig", "code"), [(signal.SIGTERM, 143), (signal.SIGINT, 130)])
def test_sigterm_and_sigint_clean_up(tmp_path: Path, sig: int, code: int) -> None:
    out = tmp_path / "demo"
    rc, err, left = _kill_mid_write(out, sig)
    assert rc == code, err
    assert "Traceback" not in err
    lines = [line for line in err.splitlines() if line.startswith("rrs ")]
    assert lines == [
        f"rrs demo-data: interrupted by {signal.Signals(sig).name}; temporary output removed"
    ], err
    assert left == [] and not out.exists()


def test_sigkill_leaves_a_sibling_the_rerun_removes(tmp_path: Path) -> None:
    out = tmp_path / "demo"
    rc, _, left = _kill_mid_write(out, signal.SIGKILL)
    assert rc == -signal.SIGKILL and not out.exists()
    assert len(left) == 1 and left[0].name.startswith(f".demo.tmp-{host_tag()}-")
    remote = tmp_path / f".demo.tmp-another-machine-{os.getpid()}"  # live elsewhere
    (remote / "data").mkdir(parents=True)
    proc = _start(out)
    _, err = proc.communicate(timeout=600)
    assert proc.returncode == 0, err
    assert not left[0].exists(), "the stale sibling of the killed run is still there"
    assert remote.exists(), "a write of another host was taken for stale"
    assert (out / "meta" / "info.json").is_file() and (out / MARKER).is_file()
