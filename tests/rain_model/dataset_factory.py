"""Small labelled LeRobot v3 datasets written to disk for the rain_model tests.

Each episode has two subtasks (grasp the cube, then release onto the plate); each frame has an
``agentview`` camera with an instance-segmentation map and a ``wrist`` camera without one. The
label features, their dtypes, storage and logical shapes come from the product's schema
(:mod:`dataset_tools.schema`), so the fixture cannot disagree with it; K = 2 retarget slots,
slot 0 valid during the first subtask, slot 1 empty (the product's empty-slot values).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from dataset_tools import schema
from dataset_tools.lerobot_io import DatasetWriter
from dataset_tools.rain_meta import RainMeta, Subtask, write_rain_meta
from dataset_tools.schema import LabelFeature
from rrs.augment.features import empty_slots

H, N, A, S, K = 16, 8, 7, 8, 2
SIZE = 32
OBJECTS = {1: "cube", 2: "plate", 3: "bowl"}
CENTRES = {1: (8, 8), 2: (22, 20), 3: (8, 24)}  # pixel (row, col) of each object


def label_features(with_rrs: bool) -> tuple[LabelFeature, ...]:
    """The product's per-frame label features for this dataset (:mod:`dataset_tools.schema`)."""
    feats = schema.frame_label_features(A, chunk=H, plan=N)
    return feats + (schema.rrs_label_features(A, K, chunk=H, plan=N) if with_rrs else ())


def _features(labels: tuple[LabelFeature, ...]) -> dict[str, dict[str, Any]]:
    image = {"dtype": "image", "shape": (SIZE, SIZE, 3), "names": ["height", "width", "channel"]}
    return {
        schema.IMAGE_PREFIX + "agentview": image,
        schema.IMAGE_PREFIX + "wrist": image,
        schema.STATE: {"dtype": "float32", "shape": (S,), "names": None},
        schema.ACTION: {"dtype": "float32", "shape": (A,), "names": None},
        **{f.name: f.lerobot_info() for f in labels},
    }


def _stored(feature: LabelFeature, value: Any) -> Any:
    """One frame's logical value as the product stores it (a flat vector)."""
    flat = schema.flatten(np.asarray(value)[None], feature)
    return flat[0] if flat.ndim == 2 else flat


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
    seg_feature = schema.segmentation_feature("agentview", SIZE, SIZE)
    labels = label_features(with_rrs)
    by_name = {f.name: f for f in labels}
    rrs_feats = tuple(f for f in labels if f.name.startswith(schema.RRS_PREFIX))
    with DatasetWriter(root, fps=20, features=_features(labels), repo_id="local/rain_test",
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
                values: dict[str, Any] = {
                    schema.EE_POSE: np.concatenate([ee_arr[t], [0, 0, 0, 1]]),
                    schema.SUBTASK: i,
                    schema.ACTION_TYPE: at,
                    schema.TARGET_ID: oid,
                    schema.HAND_STATE: i,  # empty while grasping, holding the cube to release
                    schema.COMPLETION: float(k > frames_per_subtask - 2),
                    schema.DISTANCE: np.exp(-10 * d),
                    schema.ALIGNMENT: 0.5 + 0.5 * k / frames_per_subtask,
                    schema.PLAN: plan,
                    schema.ACTION_CHUNK: actions[idx],
                    schema.ACTION_CHUNK_PAD: (np.arange(t, t + H) >= T),
                }
                if with_rrs:
                    slots = {name: v[0] for name, v in empty_slots(1, rrs_feats).items()}
                    slots[schema.RRS_VALID][0] = float(i == 0)
                    if i == 0:
                        rgoal = _target_xyz(3)
                        rplan = [ee_arr[t] + (rgoal - ee_arr[t]) * (n + 1) / N for n in range(N)]
                        slots[schema.RRS_ACTION_TYPE][0] = 0
                        slots[schema.RRS_TARGET_ID][0] = 3
                        slots[schema.RRS_REFERENCE][0] = 0
                        slots[schema.RRS_CHUNK][0] = 0.0
                        slots[schema.RRS_CHUNK][0, :, :3] = (rgoal - ee_arr[t]) / H / 0.05
                        slots[schema.RRS_CHUNK_PAD][0] = 0.0
                        slots[schema.RRS_JUNCTION_FRAME][0] = 0
                        slots[schema.RRS_JUNCTION_SCORE][0] = 0.5
                        slots[schema.RRS_METHOD][0] = schema.APPROACH_METHOD_CODES["rrs"]
                        slots[schema.RRS_PLAN][0] = np.stack(rplan)
                        slots[schema.RRS_DISTANCE][0] = np.exp(
                            -10 * np.linalg.norm(rgoal - ee_arr[t])
                        )
                        slots[schema.RRS_ALIGNMENT][0] = 0.6
                    values |= slots
                frame = {
                    schema.IMAGE_PREFIX + "agentview": rgb,
                    schema.IMAGE_PREFIX + "wrist": wrist,
                    seg_feature.name: seg,
                    schema.STATE: state,
                    schema.ACTION: actions[t],
                    **{name: _stored(by_name[name], v) for name, v in values.items()},
                }
                frames.append(frame)
            ds.add_episode(frames, "put the cube on the plate")
        shapes = schema.logical_shapes((seg_feature, *labels))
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
