"""A small SO-101 dataset written the way ``lerobot-record`` writes one.

``LeRobotDataset.create`` with robot_type ``so101_follower``, 30 fps, features named
``shoulder_pan.pos`` ... ``gripper.pos`` in degrees (``use_degrees``) and 0..100, the
leader arm as ``action`` leading the follower's ``observation.state`` by :data:`LAG`
frames, the follower's jaws stopping on a 22-unit-wide cube, a 0.07 encoder step while the
arm moves, one ``front`` camera, no segmentation and no ``meta/rain``. Kinematic only (no
physics): the follower is the leader delayed, clamped where the cube is.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from rrs.core.robots import PRESETS

LAG = 3
FPS = 30
FRAMES = 150
CUBE_WIDTH = 22.0  # gripper units where the jaws meet the cube
OPEN = 40.0  # how far the operator opens the gripper (of 0..100)
CUBE_BOX = (18, 36, 28, 46)  # x0, y0, x1, y1 in the 64 px front image
PLATE_BOX = (40, 34, 56, 48)
TASK = "put the red cube on the plate"
REGISTRY = """tasks:
  - task: "put the {obj} on the plate"
    subtasks:
      - {action_type: grasp, target: "{obj}"}
      - {action_type: release, target: plate}
"""
BOXES = f"""boxes:
  - {{episode: 0, view: front, frame: 0, object: red_cube, box: {list(CUBE_BOX)}}}
  - {{episode: 0, view: front, frame: 0, object: plate, box: {list(PLATE_BOX)}}}
"""

_Q = {  # leader waypoints, degrees
    "home": [0.0, -40.0, 50.0, 60.0, 0.0],
    "grasp": [25.0, 20.0, 10.0, 55.0, 30.0],
    "place": [-30.0, 10.0, 25.0, 45.0, -20.0],
    "retreat": [-10.0, -35.0, 45.0, 65.0, 0.0],
}


def _segment(t: np.ndarray, t0: int, t1: int) -> np.ndarray:
    s = np.clip((t - t0) / (t1 - t0), 0.0, 1.0)
    return 10 * s**3 - 15 * s**4 + 6 * s**5


def leader_arm() -> np.ndarray:
    """(FRAMES, 5) leader joints, degrees: home -> grasp -> place -> retreat."""
    t = np.arange(FRAMES)
    q = {k: np.asarray(v) for k, v in _Q.items()}
    arm = q["home"] + _segment(t, 0, 30)[:, None] * (q["grasp"] - q["home"])
    arm += _segment(t, 50, 85)[:, None] * (q["place"] - q["grasp"])
    arm += _segment(t, 105, 130)[:, None] * (q["retreat"] - q["place"])
    return arm


def leader_gripper() -> np.ndarray:
    """(FRAMES,) leader gripper: closes fully over 36..42, opens over 92..98."""
    t = np.arange(FRAMES)
    close = OPEN * (1 - np.clip((t - 36) / 6, 0, 1))
    return np.where(t < 92, close, OPEN * np.clip((t - 92) / 6, 0, 1))


@dataclass(frozen=True)
class Recording:
    """The dataset and the frames a correct annotation must find."""

    root: Path
    state: np.ndarray  # (FRAMES, 6) follower, as stored (float32)
    action: np.ndarray  # (FRAMES, 6) leader
    grasp_frame: int  # where the follower's jaws stop on the cube
    release_frame: int  # where the follower's jaws start opening


def _image(t: int) -> np.ndarray:
    img = np.full((64, 64, 3), 90, np.uint8)
    x0, y0, x1, y1 = PLATE_BOX
    img[y0:y1, x0:x1] = (40, 170, 60)
    x0, y0, x1, y1 = CUBE_BOX
    img[y0:y1, x0:x1] = (200, 30, 30)
    img[2:6, 2 + t % 50 : 6 + t % 50] = 255  # something that changes
    return img


def write_recording(root: Path, *, arm_scale: np.ndarray | None = None) -> Recording:
    """Write the dataset at ``root`` (must not exist).

    Args:
        root: Dataset root.
        arm_scale: Per-joint factor the arm joints (degrees) are divided by before writing
            (e.g. degrees per unit of lerobot's -100..100 range); ``None``: degrees.
    """
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    names = [*PRESETS["so101"].joint_features, "gripper.pos"]
    features = {
        "observation.state": {"dtype": "float32", "shape": (6,), "names": names},
        "action": {"dtype": "float32", "shape": (6,), "names": names},
        "observation.images.front": {"dtype": "video", "shape": (64, 64, 3),
                                     "names": ["height", "width", "channels"]},
    }  # fmt: skip
    leader = np.c_[leader_arm(), leader_gripper()]
    follower = np.r_[np.repeat(leader[:1], LAG, axis=0), leader[:-LAG]]
    holding = (np.arange(FRAMES) >= 36 + LAG) & (np.arange(FRAMES) < 92 + LAG + 4)
    follower[holding, 5] = np.maximum(follower[holding, 5], CUBE_WIDTH)
    follower[15:, 5] += 0.07  # one encoder step while the arm moves
    if arm_scale is not None:
        follower[:, :5] /= arm_scale
        leader[:, :5] /= arm_scale
    state = follower.astype(np.float32)
    ds = LeRobotDataset.create(repo_id="local/so101_recording", fps=FPS, features=features,
                               root=root, robot_type="so101_follower", use_videos=True,
                               video_backend="pyav")  # fmt: skip
    for t in range(FRAMES):
        ds.add_frame({"observation.state": state[t], "action": leader[t].astype(np.float32),
                      "observation.images.front": _image(t), "task": TASK})  # fmt: skip
    ds.save_episode()
    ds.finalize()
    g = state[:, 5].astype(np.float64)
    grasp = int(np.flatnonzero(g <= CUBE_WIDTH + 0.07 + 1e-4)[0])
    release = int(np.flatnonzero((np.arange(FRAMES) > grasp) & (np.diff(g, prepend=g[0]) > 1))[0])
    return Recording(root, state, leader.astype(np.float32), grasp, release)
