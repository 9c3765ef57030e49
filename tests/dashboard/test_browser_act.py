"""The Act page in headless Chromium: it opens a loop, streams frames, lists the subtasks;
the override buttons move the subtask; a click on an object sends the TCP there.

The policy is the mask-servo stand-in (:mod:`examples.mask_servo`): a scripted predictor
that servos the TCP toward the object of its mask, since a briefly trained checkpoint
does not follow its mask; the robot is the embedded Panda scene behind lerobot's Robot.
"""

from __future__ import annotations

import pytest
from dashboard_helpers import object_pixel, other_object, wait_for, xy_distance

pytestmark = [pytest.mark.slow, pytest.mark.browser]


def _current(chrome) -> str:
    return chrome.execute_script("const li = document.querySelector('#subtasks li.current'); "
                                 "return li ? li.textContent : '';")


def _press(chrome, name: str) -> None:
    chrome.find_element("id", f"btn-{name}").click()


@pytest.fixture(scope="module")
def page(chrome, server):
    from selenium.webdriver.support.ui import Select

    chrome.get(server.url + "/act")
    Select(chrome.find_element("id", "policy")).select_by_visible_text("mask-servo")
    res = chrome.find_element("id", "resolution")
    res.clear()
    res.send_keys("64")
    chrome.find_element("id", "btn-open").click()
    wait_for(lambda: len(chrome.find_elements("css selector", "#subtasks li")) == 2,
             what="subtasks")
    yield chrome
    chrome.get("about:blank")  # closes the stream before the server stops


def test_the_page_streams_frames_and_lists_the_subtasks(page, server) -> None:
    items = [li.text for li in page.find_elements("css selector", "#subtasks li")]
    assert items == ["grasp \u2192 red_cube", "release \u2192 left_plate"]
    assert _current(page) == items[0]
    _press(page, "start")
    start = page.execute_script("return window.rrsAct.frames")
    # 21: a frame of the paused scene may have been on its way when start was pressed
    wait_for(lambda: page.execute_script("return window.rrsAct.frames") >= start + 21,
          what="21 streamed frames")  # fmt: skip
    fps = page.execute_script("return window.rrsAct.fps()")
    _press(page, "pause")
    src = page.find_element("id", "cam-agentview").get_attribute("src")
    natural = page.execute_script("return document.getElementById('cam-wrist').naturalWidth")
    assert src.startswith("blob:") and natural >= 64
    assert fps > 2.0  # the benchmark measures the rate on an idle machine
    assert server.app.state.act.state()["env_steps"] >= 20


def test_the_override_buttons_change_the_subtask(page) -> None:
    _press(page, "next")
    wait_for(lambda: _current(page).startswith("release"), what="the next subtask")
    _press(page, "previous")
    wait_for(lambda: _current(page).startswith("grasp"), what="the previous subtask")
    _press(page, "next")
    _press(page, "next")
    wait_for(lambda: not _current(page), what="every subtask done")
    assert len(page.find_elements("css selector", "#subtasks li.done")) == 2


def test_a_click_on_an_object_sends_the_tcp_to_it_not_to_the_target(page, server) -> None:
    from selenium.webdriver.common.action_chains import ActionChains

    act = server.app.state.act
    _press(page, "reset")
    wait_for(lambda: _current(page).startswith("grasp"), what="reset")
    live = act.live
    robot, target = live.robot, live.registry[0].target
    clicked = act.call(lambda: other_object(live.robot, target))
    x, y = act.call(lambda: object_pixel(live.robot, "agentview", clicked))
    img = page.find_element("id", "cam-agentview")
    w = img.size["width"]
    dx, dy = (x + 0.5) * w / 64 - w / 2, (y + 0.5) * w / 64 - w / 2  # from the centre
    ActionChains(page).move_to_element_with_offset(img, round(dx), round(dy)).click().perform()
    wait_for(lambda: f"clicked object ({clicked})" in _current(page), what="the retarget")
    before = act.call(lambda: xy_distance(live.robot, clicked))
    _press(page, "start")
    wait_for(lambda: act.state()["env_steps"] >= 40, what="40 steps")
    _press(page, "pause")
    near, far = act.call(lambda: (xy_distance(robot, clicked), xy_distance(robot, target)))
    assert near < 0.04 < far and near < before - 0.05, (before, near, far)


def test_a_click_on_the_background_is_answered_on_the_page(page) -> None:
    from selenium.webdriver.common.action_chains import ActionChains

    img = page.find_element("id", "cam-agentview")
    w = img.size["width"]
    ActionChains(page).move_to_element_with_offset(img, -w // 2 + 2, w // 2 - 3).click().perform()
    msg = wait_for(lambda: page.find_element("id", "message").text if "background" in
                page.find_element("id", "message").text else "", what="the message")  # fmt: skip
    assert "click on an object" in msg
    assert page.find_element("id", "message").get_attribute("class") == "error"
