"""Small labelled LeRobot v3 datasets written to disk for the rain_model tests.

Each episode has two subtasks (grasp the cube, then release onto the plate); each frame has an
``agentview`` camera with an instance-segmentation map and a ``wrist`` camera without one. The
labels follow the data contract (flattened, with logical shapes in ``meta/rain/``) and carry
K = 2 retarget slots, slot 0 valid during the first subtask.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from dataset_tools.lerobot_io import DatasetWriter
from dataset_tools.rain_meta import RainMeta, Subtask, write_rain_meta
from dataset_tools.schema import logical_shapes, segmentation_feature

H, N, A, S, K = 16, 8, 7, 8, 2
SIZE = 32
OBJECTS = {1: "cube", 2: "plate", 3: "bowl"}
CENTRES = {1: (8, 8), 2: (22, 20), 3: (8, 24)}  # pixel (row, col) of each object


def _features(with_rrs: bool) -> dict:
    f: dict = {
        "observation.images.agentview": {
            "dtype": "image",
            "shape": (SIZE, SIZE, 3),
            "names": ["height", "width", "channel"],
        },
        "observation.images.wrist": {
            "dtype": "image",
            "shape": (SIZE, SIZE, 3),
            "names": ["height", "width", "channel"],
        },
        "observation.state": {"dtype": "float32", "shape": (S,), "names": None},
        "action": {"dtype": "float32", "shape": (A,), "names": None},
        "label.subtask": {"dtype": "int64", "shape": (1,), "names": None},
        "label.action_type": {"dtype": "int64", "shape": (1,), "names": None},
        "label.target_id": {"dtype": "int64", "shape": (1,), "names": None},
        "label.completion": {"dtype": "float32", "shape": (1,), "names": None},
        "label.distance": {"dtype": "float32", "shape": (1,), "names": None},
        "label.alignment": {"dtype": "float32", "shape": (1,), "names": None},
        "label.plan": {"dtype": "float32", "shape": (N * 3,), "names": None},
        "label.action_chunk": {"dtype": "float32", "shape": (H * A,), "names": None},
        "label.action_chunk_pad": {"dtype": "float32", "shape": (H,), "names": None},
    }
    if with_rrs:
        f |= {
            "label.rrs.valid": {"dtype": "int64", "shape": (K,), "names": None},
            "label.rrs.action_type": {"dtype": "int64", "shape": (K,), "names": None},
            "label.rrs.target_id": {"dtype": "int64", "shape": (K,), "names": None},
            "label.rrs.action_chunk": {"dtype": "float32", "shape": (K * H * A,), "names": None},
            "label.rrs.plan": {"dtype": "float32", "shape": (K * N * 3,), "names": None},
            "label.rrs.distance": {"dtype": "float32", "shape": (K,), "names": None},
            "label.rrs.alignment": {"dtype": "float32", "shape": (K,), "names": None},
        }
    return f


def _scene(rng: np.random.Generator, ee_px: tuple[int, int]) -> tuple[np.ndarray, np.ndarray]:
    rgb = (rng.random((SIZE, SIZE, 3)) * 40).astype(np.uint8)
    seg = np.zeros((SIZE, SIZE), np.uint8)
    for oid, (r, c) in CENTRES.items():
        seg[r - 3 : r + 3, c - 3 : c + 3] = oid
        rgb[r - 3 : r + 3, c - 3 : c + 3] = (80 * oid) % 256
    r, c = ee_px
    rgb[max(r - 1, 0) : r + 2, max(c - 1, 0) : c + 2] = 255
    return rgb, seg


def _target_xyz(oid: int) -> np.ndarray:
    r, c = CENTRES[oid]
    return np.array([c / SIZE, r / SIZE, 0.1 * oid], np.float32)


def make_rain_dataset(
    root: Path,
    *,
    episodes: int = 2,
    frames_per_subtask: int = 8,
    with_rrs: bool = True,
    seed: int = 0,
) -> Path:
    """Write the dataset at ``root`` (must not exist) and return ``root``."""
    rng = np.random.default_rng(seed)
    seg_feature = segmentation_feature("agentview", SIZE, SIZE)
    with DatasetWriter(root, fps=20, features=_features(with_rrs), repo_id="local/rain_test",
                       id_maps=(seg_feature,)) as ds:  # fmt: skip
        plan_ = [(0, 1), (1, 2)]  # (action type index, target id) per subtask: grasp cube, release
        subtasks, T = [], 2 * frames_per_subtask
        for ep in range(episodes):
            start = np.array([0.2, 0.2, 0.3], np.float32) + 0.05 * ep
            ee = [start]
            for i, (_, oid) in enumerate(plan_):
                goal = _target_xyz(oid)
                for j in range(1, frames_per_subtask + 1):
                    ee.append(ee[-1] + (goal - ee[-1]) * j / frames_per_subtask)
                subtasks.append(
                    Subtask(
                        episode=ep,
                        index=i,
                        start=i * frames_per_subtask,
                        end=(i + 1) * frames_per_subtask - 1,
                        interaction_frame=(i + 1) * frames_per_subtask - 1,
                        action_type=("grasp", "release")[i],
                        target=OBJECTS[oid],
                        target_id=oid,
                        held_object="" if i == 0 else "cube",
                    )
                )
            ee_arr = np.stack(ee[1 : T + 1])
            actions = np.zeros((T, A), np.float32)
            actions[:-1, :3] = np.diff(ee_arr, axis=0) / 0.05
            actions[:, 6] = np.where(np.arange(T) >= frames_per_subtask, 1.0, -1.0)
            frames = []
            for t in range(T):
                i = t // frames_per_subtask
                at, oid = plan_[i]
                goal = _target_xyz(oid)
                idx = np.minimum(np.arange(t, t + H), T - 1)
                k = (t % frames_per_subtask) + 1
                plan = np.stack([ee_arr[t] + (goal - ee_arr[t]) * (n + 1) / N for n in range(N)])
                d = float(np.linalg.norm(goal - ee_arr[t]))
                ee_px = (
                    int(np.clip(ee_arr[t][1] * SIZE, 0, SIZE - 1)),
                    int(np.clip(ee_arr[t][0] * SIZE, 0, SIZE - 1)),
                )
                rgb, seg = _scene(rng, ee_px)
                wrist, _ = _scene(rng, (SIZE // 2, SIZE // 2))
                state = np.concatenate([ee_arr[t], [0, 0, 0, 1], [actions[t, 6]]]).astype(
                    np.float32
                )
                frame = {
                    "observation.images.agentview": rgb,
                    "observation.images.wrist": wrist,
                    "label.segmentation.agentview": seg,
                    "observation.state": state,
                    "action": actions[t],
                    "label.subtask": np.array([i]),
                    "label.action_type": np.array([at]),
                    "label.target_id": np.array([oid]),
                    "label.completion": np.array([float(k > frames_per_subtask - 2)], np.float32),
                    "label.distance": np.array([np.exp(-10 * d)], np.float32),
                    "label.alignment": np.array([0.5 + 0.5 * k / frames_per_subtask], np.float32),
                    "label.plan": plan.astype(np.float32).ravel(),
                    "label.action_chunk": actions[idx].ravel(),
                    "label.action_chunk_pad": (np.arange(t, t + H) >= T).astype(np.float32),
                }
                if with_rrs:
                    rgoal = _target_xyz(3)
                    rplan = np.stack(
                        [ee_arr[t] + (rgoal - ee_arr[t]) * (n + 1) / N for n in range(N)]
                    )
                    rchunk = np.zeros((K, H, A), np.float32)
                    rchunk[0, :, :3] = (rgoal - ee_arr[t]) / H / 0.05
                    frame |= {
                        "label.rrs.valid": np.array([int(i == 0), 0]),
                        "label.rrs.action_type": np.array([0, 0]),
                        "label.rrs.target_id": np.array([3, 0]),
                        "label.rrs.action_chunk": rchunk.ravel(),
                        "label.rrs.plan": np.stack([rplan, np.zeros((N, 3))])
                        .astype(np.float32)
                        .ravel(),
                        "label.rrs.distance": np.array(
                            [np.exp(-10 * np.linalg.norm(rgoal - ee_arr[t])), 0], np.float32
                        ),
                        "label.rrs.alignment": np.array([0.6, 0.0], np.float32),
                    }
                frames.append(frame)
            ds.add_episode(frames, "put the cube on the plate")
        shapes = {
            **logical_shapes((seg_feature,)),
            "label.plan": [N, 3],
            "label.action_chunk": [H, A],
            "label.rrs.action_chunk": [K, H, A],
            "label.rrs.plan": [K, N, 3],
        }
        write_rain_meta(
            ds.root,
            RainMeta(
                objects=dict(OBJECTS),
                shapes=shapes,
                subtasks=subtasks,
                label_params={"H": H, "N": N, "K": K, "alpha": 10.0},
            ),
        )
    return root
