"""The Act session server-side: bad input answered, overrides, click-to-act on the simulator.

The policy is the mask-servo stand-in (:mod:`examples.mask_servo`): a scripted predictor that
moves the TCP toward the object of the mask it is given, since a briefly trained checkpoint
does not follow its mask. A RAIN checkpoint is opened in tests/evaluation/test_dashboard_rain.py.
"""

from __future__ import annotations

import time

import numpy as np
import pytest
from dashboard_helpers import iou, object_pixel, other_object, xy_distance

from annotators.point_prompt import PromptError
from examples import scene
from rrs.core.errors import ConfigError
from rrs.dashboard.act import ActSession
from rrs.dashboard.config import ActConfig
from rrs.dashboard.headless import run_headless

pytestmark = pytest.mark.slow  # renders

SERVO = ActConfig(policy="mask-servo", resolution=64, fps=60)


@pytest.fixture(scope="module")
def session():
    s = ActSession()
    yield s
    s.close()


def _wait_steps(session: ActSession, steps: int, timeout: float = 60) -> dict:
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        state = session.state()
        if state.get("env_steps", 0) >= steps:
            return state
        time.sleep(0.05)
    raise AssertionError(f"the loop did not reach {steps} steps: {session.state()}")


def test_bad_input_gets_a_message_and_the_session_goes_on(session: ActSession) -> None:
    with pytest.raises(ConfigError, match="nothing is open"):
        session.command("start")
    with pytest.raises(ConfigError, match="checkpoint /no/such/run: no such directory"):
        session.open(ActConfig(checkpoint="/no/such/run"))
    assert session.state()["error"] and "no such directory" in session.state()["message"]
    with pytest.raises(ConfigError, match="command 'jump'"):
        session.command("jump")
    session.open(SERVO)
    state = session.state()
    assert state["opened"] and not state["error"] and len(state["subtasks"]) == 2
    with pytest.raises(PromptError, match="background"):
        session.click("agentview", 1, 62)
    assert "background" in session.state()["message"]


def test_buttons_move_the_subtask_and_reset_goes_home(session: ActSession) -> None:
    session.open(SERVO)
    assert session.state()["current"] == 0
    session.command("next")
    assert session.state()["current"] == 1
    session.command("next")
    assert session.state()["done"]
    with pytest.raises(ConfigError, match="every subtask is done"):
        session.command("start")
    session.command("previous")
    assert session.state()["current"] == 1
    tcp0 = session.state()["tcp"]
    session.command("start")
    _wait_steps(session, 12)
    session.command("pause")
    assert session.state()["tcp"] != tcp0
    session.command("reset")
    state = session.state()
    assert state["current"] == 0 and state["env_steps"] == 0
    np.testing.assert_allclose(state["tcp"], tcp0, atol=2e-3)


def test_a_click_retargets_the_current_subtask_and_the_tcp_goes_there(session: ActSession) -> None:
    session.open(SERVO)
    live = session.live
    robot, target = live.robot, live.registry[0].target
    clicked = session.call(lambda: other_object(live.robot, target))
    x, y = session.call(lambda: object_pixel(live.robot, "agentview", clicked))
    got = session.click("agentview", x, y)
    assert got["object"] == clicked
    masks = session.call(lambda: dict(live.runner.last_masks))
    truth = session.call(lambda: live.robot.instances("agentview").copy())
    assert iou(masks["agentview"], truth == scene.INSTANCE_IDS[clicked]) > 0.6
    assert not (masks["agentview"] > 0)[truth == scene.INSTANCE_IDS[target]].any()
    before = session.call(lambda: (xy_distance(robot, clicked), xy_distance(robot, target)))
    session.command("start")
    state = _wait_steps(session, 40)
    session.command("pause")
    assert state["subtasks"][0]["retargeted"] and state["subtasks"][0]["clicked"] == clicked
    near, far = session.call(lambda: (xy_distance(robot, clicked), xy_distance(robot, target)))
    assert near < 0.04 < far, (before, near, far)
    assert near < before[0] - 0.05


def test_rrs_run_headless_follows_a_click() -> None:
    from examples.sim_robot import SimRobot, SimRobotConfig
    from rrs.dashboard.live import _episode

    layout, registry, _ = _episode(SERVO)
    robot = SimRobot(SimRobotConfig(robot="panda", resolution=64))
    robot.connect()
    try:
        robot.reset(layout)
        robot.get_observation()
        name = other_object(robot, registry[0].target)
        x, y = object_pixel(robot, "agentview", name)
        goal = robot.sim.body_pos(name)[:2]
    finally:
        robot.disconnect()
    summary = run_headless(SERVO, steps=40, click=("agentview", x, y))
    assert summary.env_steps == 40 and summary.subtasks_completed == 0
    assert np.linalg.norm(np.array(summary.tcp[:2]) - goal) < 0.04
