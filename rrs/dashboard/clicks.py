"""Click-to-act: a click on a camera image retargets the current subtask to the object there.

The click becomes a follower of the object (:meth:`rrs.dashboard.live.Live.follow`: the
OpenCV point prompt, or SAM 2 prompted with its box), and the live runner's current
subtask takes its masks from it from then on: the clicked camera gets the follower's mask
of each new observation, the other cameras none (RGB only, as ``rrs annotate`` leaves a
camera its tracker cannot follow). The simulator names the object under the mask, for the
page; the loop does not need the name.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from examples.robot_env import IMAGE_PREFIX
from examples.scene import INSTANCE_IDS
from rrs.core.errors import ConfigError
from rrs.dashboard.live import Live

_NAMES = {v: k for k, v in INSTANCE_IDS.items()}


@dataclass(frozen=True)
class Clicked:
    """What a click did.

    Attributes:
        subtask: Registry index retargeted.
        name: The simulator's name of the clicked object (``?`` if none).
        pixels: Size of its mask in the clicked camera.
    """

    subtask: int
    name: str
    pixels: int


def click_to_act(live: Live, view: str, x: int, y: int) -> Clicked:
    """Retarget the current subtask to the object at pixel (x, y) of camera ``view``."""
    if view not in live.robot.cameras:
        raise ConfigError(f"camera {view!r}: the robot's cameras are {list(live.robot.cameras)}")
    if live.runner.done:
        raise ConfigError("every subtask is done: press reset or previous, then click")
    index = live.runner.current_subtask
    if not live.env.raw or live.env.stale:
        live.env.observe()
    follower = live.follow(view, (x, y))  # raises on the background
    ids = live.robot.instances(view)[follower.mask]
    name = _NAMES.get(int(np.bincount(ids).argmax()), "?") if ids.size else "?"

    def masks(obs: Any) -> dict[str, np.ndarray]:
        return {view: follower.update(obs[IMAGE_PREFIX + view]).astype(np.float32)}

    live.runner.retarget(index, masks)
    live.runner.last_masks = masks(live.env.observe())
    return Clicked(index, name, int(follower.mask.sum()))
