"""Shared by the dashboard tests: where an object is in a camera, and how far the TCP is."""

from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np

from annotators.point_prompt import centroid
from examples import scene


def object_pixel(robot, view: str, name: str) -> tuple[int, int]:
    """(x, y) of a pixel inside ``name`` in the last observation of ``view``."""
    mask = robot.instances(view) == scene.INSTANCE_IDS[name]
    if mask.sum() < 4:
        raise AssertionError(f"{name} is hardly visible in {view} ({int(mask.sum())} px)")
    return centroid(mask)


def other_object(robot, target: str) -> str:
    """The object farthest from ``target`` (the one to click instead)."""
    sim, names = robot.sim, [o.name for o in scene.OBJECTS if o.name != target]
    here = sim.body_pos(target)[:2]
    return max(names, key=lambda n: float(np.linalg.norm(sim.body_pos(n)[:2] - here)))


def xy_distance(robot, name: str) -> float:
    """Horizontal distance of the TCP from the object, m."""
    return float(np.linalg.norm(robot.tcp_position()[:2] - robot.sim.body_pos(name)[:2]))


def iou(a: np.ndarray, b: np.ndarray) -> float:
    a, b = np.asarray(a) > 0.5, np.asarray(b) > 0.5
    return float((a & b).sum() / max((a | b).sum(), 1))


def down_camera(height: float = 1.0, size: int = 64, f: float = 64.0) -> dict:
    """A camera at (0.5, 0, height) looking straight down (OpenCV axes: x right, y down)."""
    t = np.eye(4)
    t[:3, :3] = np.diag([1.0, -1.0, -1.0])  # camera z is world -z
    t[:3, 3] = (0.5, 0.0, height)
    return {"fx": f, "fy": f, "cx": size / 2, "cy": size / 2, "mount": "base",
            "T_mount_cam": t.tolist(), "width": size, "height": size}


def wait_for(predicate: Callable[[], object], timeout: float = 60.0, what: str = "") -> object:
    """``predicate()``'s first truthy value, polled every 0.1 s for up to ``timeout`` s."""
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        got = predicate()
        if got:
            return got
        time.sleep(0.1)
    raise AssertionError(f"timed out waiting for {what}")
