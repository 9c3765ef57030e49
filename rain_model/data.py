"""Dataset adapter: RAIN training samples from a labelled LeRobot v3 dataset.

The features it reads are those of docs/data-contract.md.

A sample holds, per view, the RGB image and the target mask ``label.segmentation.<view> ==
target_id`` (all zeros for a view without segmentation), the state, the action type, the
16-step chunk with its padding flags, the 8 plan waypoints and the progress labels. With
probability ``rrs_probability`` a frame with a valid ``label.rrs.*`` slot serves that retarget
label set instead (its target, type, chunk, plan, S_dist, S_align; completion 0; no padding).
Samples are addressed as ``(index, seed)`` so the retarget draw is reproducible.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import torch
import torch.nn.functional as F
from torch import Tensor

from dataset_tools.integrity import check_dataset, check_files
from dataset_tools.rain_meta import RainMeta, read_rain_meta
from dataset_tools.segmentation import id_maps, map_shape, segmentation_views
from rain_model.data_stats import dataset_norm_stats
from rain_model.normalize import NormStats
from rrs.core._optional import require
from rrs.core.errors import DatasetError

IMAGE_PREFIX = "observation.images."
SEG_PREFIX = "label.segmentation."
REQUIRED = (
    "observation.state",
    "action",
    "label.subtask",
    "label.action_type",
    "label.target_id",
    "label.plan",
    "label.action_chunk",
    "label.completion",
    "label.distance",
    "label.alignment",
)
RRS_KEYS = (
    "label.rrs.valid",
    "label.rrs.action_type",
    "label.rrs.target_id",
    "label.rrs.action_chunk",
    "label.rrs.plan",
    "label.rrs.distance",
    "label.rrs.alignment",
)


def open_lerobot(root: str | Path) -> Any:
    """Open a local LeRobot v3 dataset with the pip-only ``pyav`` video backend (no download)."""
    root = Path(root)
    if not (root / "meta" / "info.json").is_file():
        raise DatasetError(f"{root} is not a LeRobot dataset (no meta/info.json)")
    check_files(root)  # lerobot would otherwise try the hub for a missing file
    mod = require("lerobot.datasets.lerobot_dataset")
    return mod.LeRobotDataset(f"local/{root.name}", root=root, video_backend="pyav")


def _is_pixels(key: str) -> bool:
    return key.startswith(IMAGE_PREFIX) or key.startswith(SEG_PREFIX)


def _to_u8(key: str, value: Any) -> Any:
    """Images in [0, 1] (and 3-channel segmentation) -> exact uint8 for the cache."""
    if _is_pixels(key) and isinstance(value, Tensor) and value.is_floating_point():
        return torch.round(value * 255).to(torch.uint8)
    return value


def _from_u8(key: str, value: Any) -> Any:
    """Inverse of :func:`_to_u8` for images; segmentation stays uint8 ids (see ``_mask``)."""
    if key.startswith(IMAGE_PREFIX) and isinstance(value, Tensor) and value.dtype == torch.uint8:
        return value.float() / 255
    return value


class RainDataset(torch.utils.data.Dataset):
    """RAIN samples over a ``LeRobotDataset``.

    Args:
        dataset: A dataset root or an opened ``LeRobotDataset``.
        views: Camera names to use, in order; all ``observation.images.*`` when ``None``.
        image_size: Side the images and masks are resized to (the encoder's input size).
        rrs_probability: Probability of serving a valid retarget label set.
        cache_frames: Decoded frames kept in memory (images as uint8, ~50 kB a frame at
            64 px, two views); 0 decodes every access. On a small dataset video decoding
            dominates a training step on CPU, and each frame is decoded many times.
    """

    def __init__(
        self,
        dataset: Any,
        *,
        views: tuple[str, ...] | None = None,
        image_size: int,
        rrs_probability: float = 0.0,
        cache_frames: int = 0,
    ):
        self.cache_frames = max(0, int(cache_frames))
        self._cache: dict[int, dict[str, Any]] = {}
        if isinstance(dataset, (str, Path)):
            check_dataset(dataset)
        self.lerobot = dataset if not isinstance(dataset, (str, Path)) else open_lerobot(dataset)
        self.root = Path(self.lerobot.root)
        self.meta: RainMeta = read_rain_meta(self.root)
        features = self.lerobot.features
        missing = [k for k in REQUIRED if k not in features]
        if missing:
            raise DatasetError(f"{self.root}: missing RAIN label feature(s) {missing}")
        found = tuple(k[len(IMAGE_PREFIX) :] for k in features if k.startswith(IMAGE_PREFIX))
        self.views = tuple(views) if views else found
        unknown = [v for v in self.views if v not in found]
        if not self.views or unknown:
            raise DatasetError(f"{self.root}: camera view(s) {unknown or 'none'}; found {found}")
        self.image_size = image_size
        self.rrs_probability = rrs_probability
        self.has_rrs = all(k in features for k in RRS_KEYS)
        self.state_dim = int(features["observation.state"]["shape"][0])
        self.action_dim = int(features["action"]["shape"][0])
        self.chunk_size = int(features["label.action_chunk"]["shape"][0]) // self.action_dim
        self.plan_size = int(features["label.plan"]["shape"][0]) // 3
        self._check_shapes(features)
        self.seg_shapes = {
            v: map_shape(self.root, SEG_PREFIX + v) for v in segmentation_views(features)
        }
        cols = self.lerobot.hf_dataset.select_columns(
            ["episode_index", "frame_index", "label.subtask"]
        ).with_format("numpy")
        self.episode = np.asarray(cols["episode_index"]).reshape(-1)
        self.frame = np.asarray(cols["frame_index"]).reshape(-1)
        self.subtask = np.asarray(cols["label.subtask"]).reshape(-1)

    def _check_shapes(self, features: dict[str, Any]) -> None:
        """Flattened sizes must match the logical shapes recorded in ``meta/rain/``."""
        expected = {
            "label.action_chunk": [self.chunk_size, self.action_dim],
            "label.plan": [self.plan_size, 3],
        }
        for key, shape in self.meta.shapes.items():
            if key in expected and list(shape) != expected[key]:
                raise DatasetError(
                    f"{self.root}: meta/rain shapes[{key!r}]={shape} but the "
                    f"feature holds {expected[key]}"
                )
            flat = key in features and features[key]["dtype"] not in ("image", "video")
            if flat and int(np.prod(shape)) != int(np.prod(features[key]["shape"])):
                raise DatasetError(
                    f"{self.root}: meta/rain shapes[{key!r}]={shape} does not "
                    f"match the feature's {features[key]['shape']} values"
                )

    def __len__(self) -> int:
        return len(self.episode)

    def subtask_groups(self) -> list[np.ndarray]:
        """Dataset indices of each (episode, subtask), in a fixed order."""
        keys = self.episode.astype(np.int64) * 1_000_003 + self.subtask.astype(np.int64)
        order = np.argsort(keys, kind="stable")
        _, starts = np.unique(keys[order], return_index=True)
        return np.split(order, starts[1:])

    def norm_stats(self) -> NormStats:
        """Normalisation statistics of state, action and plan."""
        return dataset_norm_stats(self.lerobot)

    def __getitem__(self, key: int | tuple[int, int]) -> dict[str, Tensor]:
        index, seed = (key, 0) if isinstance(key, (int, np.integer)) else key
        item = self._item(int(index))
        labels = self._original(item)
        if self.has_rrs and self.rrs_probability > 0:
            rng = np.random.default_rng(seed)
            valid = np.flatnonzero(item["label.rrs.valid"].numpy().reshape(-1) > 0.5)
            if valid.size and rng.random() < self.rrs_probability:
                labels = self._retarget(item, int(rng.choice(valid)))
        images = torch.stack([self._resize(item[IMAGE_PREFIX + v][:3]) for v in self.views])
        masks = torch.stack([self._mask(item, v, int(labels["target_id"])) for v in self.views])
        group = [
            int(item["episode_index"]),
            int(item["label.subtask"]),
            int(labels["target_id"]),
            int(labels["action_type"]),
        ]
        return {
            "images": images,
            "masks": masks,
            "state": item["observation.state"].float(),
            "frame_index": item["frame_index"].long().reshape(()),
            "group_key": torch.tensor(group, dtype=torch.long),
            **labels,
        }

    def _item(self, index: int) -> dict[str, Any]:
        """The lerobot item ``index``, from the decoded-frame cache when it holds it."""
        hit = self._cache.get(index)
        if hit is None:
            item = self.lerobot[index]
            if len(self._cache) >= self.cache_frames:
                return item
            hit = {k: _to_u8(k, v) for k, v in item.items()}
            self._cache[index] = hit
        return {k: _from_u8(k, v) for k, v in hit.items()}

    def _original(self, item: dict[str, Tensor]) -> dict[str, Tensor]:
        pad = item.get("label.action_chunk_pad", torch.zeros(self.chunk_size))
        return {
            "action_type": item["label.action_type"].long().reshape(()),
            "target_id": item["label.target_id"].long().reshape(()),
            "chunk": item["label.action_chunk"].float().view(self.chunk_size, self.action_dim),
            "chunk_pad": pad.float().reshape(self.chunk_size),
            "plan": item["label.plan"].float().view(self.plan_size, 3),
            "completion": item["label.completion"].float().reshape(()),
            "distance": item["label.distance"].float().reshape(()),
            "alignment": item["label.alignment"].float().reshape(()),
        }

    def _retarget(self, item: dict[str, Tensor], k: int) -> dict[str, Tensor]:
        h, a, n = self.chunk_size, self.action_dim, self.plan_size
        return {
            "action_type": item["label.rrs.action_type"].reshape(-1)[k].long(),
            "target_id": item["label.rrs.target_id"].reshape(-1)[k].long(),
            "chunk": item["label.rrs.action_chunk"].float().view(-1, h, a)[k],
            "chunk_pad": (
                item["label.rrs.action_chunk_pad"].float().view(-1, h)[k]
                if "label.rrs.action_chunk_pad" in item
                else torch.zeros(h)  # datasets from before the pad flags: unpadded
            ),
            "plan": item["label.rrs.plan"].float().view(-1, n, 3)[k],
            "completion": torch.tensor(0.0),
            "distance": item["label.rrs.distance"].float().reshape(-1)[k],
            "alignment": item["label.rrs.alignment"].float().reshape(-1)[k],
        }

    def _resize(self, image: Tensor) -> Tensor:
        size = (self.image_size, self.image_size)
        if image.shape[-2:] == size:
            return image.float()
        return F.interpolate(image[None].float(), size=size, mode="bilinear", antialias=True)[0]

    def _mask(self, item: dict[str, Tensor], view: str, target_id: int) -> Tensor:
        seg = item.get(SEG_PREFIX + view)
        size = (self.image_size, self.image_size)
        if seg is None or target_id <= 0:
            return torch.zeros(size)
        ids = id_maps(seg.reshape(1, -1).numpy(), self.seg_shapes[view], name=SEG_PREFIX + view)
        mask = torch.from_numpy(ids[0] == target_id).float()[None, None]
        return F.interpolate(mask, size=size, mode="area")[0, 0]
