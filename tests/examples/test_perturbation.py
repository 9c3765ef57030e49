"""DART's perturbation: the Ornstein-Uhlenbeck process and the demonstrations it perturbs."""

from __future__ import annotations

import math

import numpy as np
import pytest

from examples.demo_data import DemoDataConfig
from examples.demo_rig import get_rig
from examples.demonstrator import Demonstrator, DemoStatus
from examples.perturbation import JointNoise, OrnsteinUhlenbeck
from examples.sim import TabletopSim
from examples.tasks import make_task, sample_layout
from rrs.core.errors import ConfigError
from rrs.core.robot import RobotModel

DT = 0.002  # s, the tabletop's physics step


def test_driven_process_has_the_stationary_std_and_the_autocorrelation() -> None:
    ou = OrnsteinUhlenbeck(JointNoise(sigma=0.03, tau=0.1), dim=7, dt=DT,
                           rng=np.random.default_rng(0))  # fmt: skip
    x = np.array([ou.step(1.0).copy() for _ in range(100_000)])[5_000:]  # 190 s after burn-in
    assert np.std(x) == pytest.approx(0.03, rel=0.04)
    lag = round(0.1 / DT)  # one tau: correlation exp(-1)
    rho = np.mean(x[:-lag] * x[lag:]) / np.mean(x * x)
    assert rho == pytest.approx(math.exp(-1.0), abs=0.04)


def test_undriven_process_decays_with_tau() -> None:
    ou = OrnsteinUhlenbeck(JointNoise(sigma=0.03, tau=0.3), dim=3, dt=DT,
                           rng=np.random.default_rng(1))  # fmt: skip
    ou.value = np.array([0.05, -0.02, 0.0])
    for _ in range(150):  # 0.3 s
        ou.step(0.0)
    np.testing.assert_allclose(ou.value, np.array([0.05, -0.02, 0.0]) * math.exp(-1.0),
                               rtol=1e-9)  # fmt: skip


@pytest.mark.parametrize(("sigma", "tau", "words"), [
    (-0.01, 0.3, "0..0.2 rad"), (0.5, 0.3, "0..0.2 rad"), (0.02, 0.0, "positive"),
    (float("nan"), 0.3, "0..0.2 rad"),
])  # fmt: skip
def test_bad_noise_options_are_refused(sigma: float, tau: float, words: str) -> None:
    with pytest.raises(ConfigError, match=words):
        JointNoise(sigma=sigma, tau=tau)


def test_demo_data_refuses_noise_it_cannot_label(tmp_path) -> None:
    with pytest.raises(ConfigError, match="--action-space joint"):
        DemoDataConfig(out=tmp_path / "d", joint_noise=0.02)  # EE deltas
    with pytest.raises(ConfigError, match="--robot panda"):
        DemoDataConfig(out=tmp_path / "d", robot="so101", joint_noise=0.02)
    with pytest.raises(ConfigError, match="--joint-noise"):
        DemoDataConfig(out=tmp_path / "d", action_space="joint", noisy_copies=3)


@pytest.fixture(scope="module")
def joint_demo() -> Demonstrator:
    sim = TabletopSim()
    yield Demonstrator(sim, render_size=None, action_space=get_rig("panda").action_space("joint"))
    sim.close()


def _tcp_error(robot: RobotModel, ep) -> np.ndarray:
    """Per frame, the measured TCP's distance (m) from the planned (labelled) one."""
    return np.array([np.linalg.norm(robot.fk(f.cmd_q)[0] - robot.fk(f.state[:7].astype(float))[0])
                     for f in ep.frames])  # fmt: skip


def test_perturbed_demo_labels_the_clean_plan_and_recovers_before_interacting(
    joint_demo: Demonstrator,
) -> None:
    rng = np.random.default_rng(np.random.SeedSequence([0, 0, 0]))
    task, layout = make_task("place_one", rng), sample_layout(rng)
    clean = joint_demo.run(task, layout)
    noise = OrnsteinUhlenbeck(JointNoise(sigma=0.03), dim=7, dt=DT, rng=np.random.default_rng(7))
    noisy = joint_demo.run(task, layout, noise=noise)
    assert clean.status is noisy.status is DemoStatus.SUCCESS, noisy.reason
    # The labels are the plan: the clean demonstration's targets, frame by frame (up to
    # 0.1 mrad: the release height is planned from where the block sits in the fingers).
    assert noisy.actions.shape == clean.actions.shape
    np.testing.assert_allclose(noisy.actions, clean.actions, atol=1e-4)
    robot = joint_demo.robot
    err_clean, err_noisy = _tcp_error(robot, clean), _tcp_error(robot, noisy)
    assert err_clean.max() < 0.002  # the controller tracks the plan within 2 mm
    assert err_noisy.max() > 0.02 and err_noisy.mean() > 5 * err_clean.mean()
    # Slow approaches let the offset decay: each interaction starts within 5 mm of the plan.
    for sub in noisy.subtasks:
        assert err_noisy[sub.interaction_frame] < 0.005


def test_an_ee_delta_demonstrator_refuses_noise() -> None:
    with TabletopSim() as sim:
        demo = Demonstrator(sim, render_size=None)
        noise = OrnsteinUhlenbeck(JointNoise(sigma=0.02), dim=7, dt=DT,
                                  rng=np.random.default_rng(0))  # fmt: skip
        rng = np.random.default_rng(0)
        with pytest.raises(ConfigError, match="joint-absolute"):
            demo.run(make_task("place_one", rng), sample_layout(rng), noise=noise)
