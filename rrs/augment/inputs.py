"""The labelled source as ``rrs augment`` reads it: checked files, per-episode arrays.

Only the columns augment needs are read from ``data/*/*.parquet`` through the contract
layer's column reader (:mod:`dataset_tools.columns`; videos are never decoded):
``label.ee_pose``, ``label.hand_state``, ``label.subtask``, ``action``, and the
``label.segmentation.<view>`` id maps through the contract's
:func:`~dataset_tools.segmentation.iter_id_maps`. :func:`load_episodes` reads the small
per-frame columns of every episode (the settings need all of them); :func:`with_maps`
then streams the id maps episode by episode, so the maps of one episode at a time are in
memory. Every failure is a :class:`~rrs.core.errors.DatasetError` naming the file, feature or
episode.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from dataset_tools import schema
from dataset_tools.columns import read_columns
from dataset_tools.lerobot_info import read_lerobot_info
from dataset_tools.rain_meta import RainMeta, Subtask
from dataset_tools.segmentation import iter_id_maps
from rrs.core.errors import DatasetError

#: Labels augment reads; a source without them is annotated first.
REQUIRED_LABELS = (schema.EE_POSE, schema.SUBTASK, schema.HAND_STATE)


@dataclass(frozen=True)
class EpisodeData:
    """One episode's inputs.

    Attributes:
        episode: Episode index.
        row_start: Dataset row of its frame 0.
        ee: EE poses (T, 7): position (m) + quaternion (x, y, z, w), base frame.
        actions: Recorded actions (T, A), dataset convention.
        hand: Hand state (T,): 0 empty, 1 holding.
        subtask: ``label.subtask`` (T,).
        subtasks: Its rows of the subtask table, by index.
        segmentation: Per view, the (T, H, W) uint8 instance-id maps.
        object_masks: Per view that stores them, the (T, H, W) uint16 per-object mask bit
            fields (``label.object_masks.<view>``); empty when the dataset has none.
        joints: Arm joints of ``observation.state`` (T, n), URDF radians (joint-absolute
            datasets only; None otherwise).
    """

    episode: int
    row_start: int
    ee: NDArray[np.float64]
    actions: NDArray[np.float64]
    hand: NDArray[np.int64]
    subtask: NDArray[np.int64]
    subtasks: tuple[Subtask, ...]
    segmentation: tuple[NDArray[np.uint8], ...]
    object_masks: tuple[NDArray[np.uint16], ...] = ()
    joints: NDArray[np.float64] | None = None

    @property
    def length(self) -> int:
        """Number of frames T."""
        return len(self.ee)


def has_labels(root: Path) -> bool:
    """Whether the dataset carries the per-frame labels augment needs."""
    return all(k in read_lerobot_info(root).features for k in REQUIRED_LABELS)


def missing_labels(root: Path) -> list[str]:
    """The per-frame labels of ``rrs annotate`` a labelled dataset lacks (augment copies the
    source's labels into its output, and a policy trains on all of them)."""
    features = read_lerobot_info(root).features
    return [f.name for f in schema.frame_label_features(1) if f.name not in features]


def load_episodes(
    root: Path, meta: RainMeta, views: list[str], *, joints: Any = None
) -> list[EpisodeData]:
    """Every episode's inputs without the id maps (see :func:`with_maps`), in data order.

    Args:
        root: Dataset root.
        meta: Its ``meta/rain``.
        views: Camera views with segmentation.
        joints: A :class:`rrs.augment.joint_space.JointSpace` for a joint-absolute
            dataset (the arm joints are read from ``observation.state``), else None.
    """
    numeric = ["episode_index", schema.EE_POSE, schema.ACTION, schema.HAND_STATE, schema.SUBTASK]
    if joints is not None:
        numeric.append(schema.STATE)
    cols = read_columns(root, numeric, [])
    ep_col = cols["episode_index"].reshape(-1)
    starts = np.flatnonzero(np.r_[True, ep_col[1:] != ep_col[:-1]])
    stops = np.r_[starts[1:], len(ep_col)]
    out = []
    for a, b in zip(starts.tolist(), stops.tolist(), strict=True):
        ep = int(ep_col[a])
        rows = tuple(meta.episode_subtasks(ep))
        if not rows:
            raise DatasetError(f"{root}: episode {ep} has no rows in meta/rain/subtasks.json")
        for s in rows:
            meta.action_type_index(s.action_type)  # raises listing the vocabulary
        ee = cols[schema.EE_POSE][a:b].astype(np.float64)
        if not np.isfinite(ee).all():
            bad = int(np.flatnonzero(~np.isfinite(ee).all(axis=1))[0])
            raise DatasetError(f"{root}: episode {ep} frame {bad}: {schema.EE_POSE} is not finite")
        out.append(
            EpisodeData(
                episode=ep,
                row_start=a,
                ee=ee,
                actions=cols[schema.ACTION][a:b].astype(np.float64),
                hand=cols[schema.HAND_STATE][a:b].reshape(-1).astype(np.int64),
                subtask=cols[schema.SUBTASK][a:b].reshape(-1).astype(np.int64),
                subtasks=rows,
                segmentation=(),
                joints=None if joints is None else joints.state_joints(cols[schema.STATE][a:b]),
            )
        )
    if len({e.episode for e in out}) != len(out):
        raise DatasetError(f"{root}: rows of an episode are not contiguous in data/")
    return out


def with_maps(root: Path, episodes: list[EpisodeData], views: list[str]) -> Iterator[EpisodeData]:
    """``episodes`` (all of :func:`load_episodes`, in data order) with their id maps, streamed.

    Args:
        root: Dataset root.
        episodes: What :func:`load_episodes` returned.
        views: Camera views with segmentation.

    Yields:
        Each episode with ``segmentation`` and (where stored) ``object_masks`` filled.
    """
    seg = [f"{schema.SEGMENTATION_PREFIX}{v}" for v in views]
    bits = sorted(k for k in read_lerobot_info(root).features
                  if k.startswith(schema.OBJECT_MASKS_PREFIX))  # fmt: skip
    blocks = iter_id_maps(root, [*seg, *bits], [e.length for e in episodes])
    for ep, maps in zip(episodes, blocks, strict=True):
        for name, m in zip(seg, maps, strict=False):
            if m.dtype != np.uint8:
                raise DatasetError(f"{root}: {name} is {m.dtype}, expected uint8")
        yield dataclasses.replace(ep, segmentation=tuple(maps[: len(seg)]),
                                  object_masks=tuple(maps[len(seg) :]))  # fmt: skip
