"""Ray as the engine: results in job order, a killed worker's task retried, same bytes as local."""

from __future__ import annotations

import os
import threading
import time
from collections.abc import Iterator
from pathlib import Path

import pytest
from test_determinism import tree

from dataset_tools.engine import Engine, run_ordered
from rrs.augment import AugmentConfig, augment
from rrs.core.errors import ConfigError

pytestmark = pytest.mark.slow

ray = pytest.importorskip("ray")
psutil = pytest.importorskip("psutil")


@pytest.fixture(scope="module")
def local_ray() -> Iterator[None]:
    """A local 2-CPU Ray instance for this module (what `--engine ray` starts by itself)."""
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False,
             _node_ip_address="127.0.0.1")  # fmt: skip
    yield
    ray.shutdown()


def test_results_come_back_in_job_order(local_ray: None) -> None:
    def _slow_square(job: int, delay: float) -> int:  # pickled by value: a local function
        time.sleep(delay * (job % 3))  # later jobs often finish first
        return job * job

    seen: list[int] = []
    out = list(run_ordered(_slow_square, range(12), 0.05, engine=Engine(kind="ray", workers=2),
                           on_done=seen.append))  # fmt: skip
    assert out == [j * j for j in range(12)]
    assert seen == out


def test_a_task_whose_worker_dies_is_retried(local_ray: None, tmp_path: Path) -> None:
    marker = tmp_path / "died-once"

    def die_once(job: int, flag: str) -> int:  # pickled by value: a local function
        if job == 3 and not os.path.exists(flag):
            open(flag, "w").close()
            os._exit(1)  # the worker process dies mid-task, as on a lost node
        return job + 100

    out = list(run_ordered(die_once, range(6), str(marker), engine=Engine(kind="ray")))
    assert marker.exists()  # the first attempt of job 3 really died
    assert out == [j + 100 for j in range(6)]


def test_no_retries_surfaces_the_lost_worker(local_ray: None, tmp_path: Path) -> None:
    def always_die(job: int, flag: str) -> int:
        os._exit(1)

    with pytest.raises(ray.exceptions.WorkerCrashedError):
        list(run_ordered(always_die, range(2), "", engine=Engine(kind="ray", max_retries=0)))


def _kill_first_augment_task(killed: list[int], stop: threading.Event) -> None:
    """SIGKILL the first Ray worker seen running ``augment_episode``."""
    while not stop.is_set():
        for proc in psutil.process_iter(["pid", "cmdline"]):
            if "augment_episode" in " ".join(proc.info["cmdline"] or ()):
                proc.kill()
                killed.append(proc.info["pid"])
                return
        time.sleep(0.01)


def test_augment_on_ray_equals_local_even_when_a_worker_is_killed(
    local_ray: None, labelled: Path, augmented: Path, tmp_path: Path
) -> None:
    killed: list[int] = []
    stop = threading.Event()
    killer = threading.Thread(target=_kill_first_augment_task, args=(killed, stop))
    killer.start()
    try:
        out = tmp_path / "on_ray"
        augment(AugmentConfig(src=labelled, out=out, engine="ray", workers=2, progress=False))
    finally:
        stop.set()
        killer.join()
    assert killed, "no augment task was seen running, so none was killed"
    assert tree(out) == tree(augmented)  # byte for byte the one-process output


def test_ray_address_needs_the_ray_engine() -> None:
    with pytest.raises(ConfigError, match="--engine ray"):
        Engine(kind="local", ray_address="auto")
    with pytest.raises(ConfigError, match="'local', 'ray'"):
        Engine(kind="dask")


def test_physics_replay_on_ray_and_on_workers_equals_one_process(
    local_ray: None, augmented: Path
) -> None:
    from examples.replay_scene import open_scene
    from validators.label_sets import label_sets
    from validators.loading import load_view
    from validators.validate import replay_sample, run_replay

    view = load_view(augmented)
    sample = replay_sample(list(label_sets(view)), 10, seed=0)

    def replay(engine: Engine) -> list[object]:
        return list(run_replay(view, sample, open_scene, False, engine, block=3))

    one = replay(Engine())
    assert len(one) == 10 and sum(o.success for o in one) >= 8  # type: ignore[attr-defined]
    assert replay(Engine(kind="ray", workers=2)) == one  # same outcomes, same order
    assert replay(Engine(workers=2)) == one


def test_annotate_on_ray_equals_local(local_ray: None, demo_dataset: Path, labelled: Path,
                                      tmp_path: Path) -> None:  # fmt: skip
    from annotators.annotate import AnnotateConfig, annotate

    out = tmp_path / "annotated_on_ray"
    annotate(AnnotateConfig(src=demo_dataset, out=out, registry="tabletop", progress=False,
                            engine=Engine(kind="ray", workers=2)))  # fmt: skip
    assert tree(out) == tree(labelled)  # byte for byte the one-process output


def test_demo_data_on_ray_and_on_two_workers_equals_one_process(
    local_ray: None, tmp_path: Path
) -> None:
    from examples.demo_data import DemoDataConfig, generate

    def demo(name: str, engine: Engine) -> dict[str, str]:
        out = tmp_path / name
        summary = generate(DemoDataConfig(out=out, episodes=2, seed=3, resolution=32,
                                          families=("place_one",), progress=False,
                                          engine=engine))  # fmt: skip
        assert summary.episodes == 2
        return tree(out)

    one = demo("one", Engine())
    assert any(k.startswith("videos/") for k in one) and "meta/rain/info.json" in one
    assert demo("ray", Engine(kind="ray", workers=2)) == one
    assert demo("two", Engine(workers=2)) == one
