"""The RAIN label-feature schema: names, dtypes, logical shapes, flattening.

This module is the single source of label feature names. lerobot 0.4.4's edit tools break
on 2-D features, so every multi-dimensional label is stored flat (one vector per frame) and
its logical shape is recorded in ``meta/rain/info.json`` under ``shapes``
(:func:`logical_shapes`). Segmentation maps are flat ``uint8`` vectors of H*W instance ids
(row-major, 0 background) with logical shape (H, W), never lerobot ``image`` features:
lerobot policies take every image feature as a camera input. Read them with
:func:`dataset_tools.segmentation.read_segmentation`.

Empty retarget slots hold :data:`EMPTY_SLOT` (-1, or -1.0) in every field, with
``label.rrs.valid`` 0; validity is read only from ``label.rrs.valid``.

Example::

    feats = frame_label_features(action_dim=7)
    info = {f.name: f.lerobot_info() for f in feats}       # for add_features / create
    plan = unflatten(flat_plan, PLAN_SHAPE)                 # (N, 8, 3)
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from rrs.core.errors import DatasetError

PREFIX = "label."
EE_POSE = "label.ee_pose"
SUBTASK = "label.subtask"
ACTION_TYPE = "label.action_type"
TARGET_ID = "label.target_id"
HAND_STATE = "label.hand_state"
COMPLETION = "label.completion"
DISTANCE = "label.distance"
ALIGNMENT = "label.alignment"
PLAN = "label.plan"
ACTION_CHUNK = "label.action_chunk"
ACTION_CHUNK_PAD = "label.action_chunk_pad"
SEGMENTATION_PREFIX = "label.segmentation."
OBJECT_MASKS_PREFIX = "label.object_masks."
SIM_STATE = "label.sim_state"
STAMP_NS = "label.stamp_ns"  # (1,) int64: the frame's time in an imported recording, ns
RRS_PREFIX = "label.rrs."
IMAGE_PREFIX = "observation.images."
STATE = "observation.state"
ACTION = "action"

#: The ``label.rrs.*`` features (:func:`rrs_label_features`), K slots per frame.
RRS_VALID = RRS_PREFIX + "valid"
RRS_ACTION_TYPE = RRS_PREFIX + "action_type"
RRS_TARGET_ID = RRS_PREFIX + "target_id"
RRS_REFERENCE = RRS_PREFIX + "reference_subtask"
RRS_CHUNK = RRS_PREFIX + "action_chunk"
RRS_CHUNK_PAD = RRS_PREFIX + "action_chunk_pad"
RRS_PLAN = RRS_PREFIX + "plan"
RRS_DISTANCE = RRS_PREFIX + "distance"
RRS_ALIGNMENT = RRS_PREFIX + "alignment"
RRS_JUNCTION_FRAME = RRS_PREFIX + "junction_frame"
RRS_JUNCTION_SCORE = RRS_PREFIX + "junction_score"
RRS_METHOD = RRS_PREFIX + "approach_method"
#: ``label.rrs.approach_method`` codes.
APPROACH_METHOD_CODES: dict[str, int] = {"rrs": 0, "linear": 1}

#: Paper defaults: plan waypoints N and action-chunk length H.
PLAN_POINTS = 8
CHUNK_SIZE = 16

#: The value of every field of an empty retarget slot (ints -1, floats -1.0); finite.
EMPTY_SLOT = -1

#: Instance ids a segmentation map can hold (uint8: 0 background, 1..255 objects).
SEGMENTATION_IDS = 256
#: Objects a ``label.object_masks.<view>`` map can hold (uint16: bit id-1 for object id).
OBJECT_MASK_BITS = 16


@dataclass(frozen=True)
class LabelFeature:
    """One label feature.

    Attributes:
        name: Feature key (``label.*``).
        dtype: lerobot dtype: ``float32``, ``int64``, ``uint8`` (segmentation) or ``uint16``.
        shape: Logical per-frame shape before flattening, e.g. (8, 3).
        doc: What the feature holds, with units.
    """

    name: str
    dtype: str
    shape: tuple[int, ...]
    doc: str = ""

    @property
    def size(self) -> int:
        """Number of stored values per frame (product of ``shape``)."""
        return int(np.prod(self.shape))

    @property
    def is_id_map(self) -> bool:
        """Whether the feature is a per-pixel map (segmentation or object masks)."""
        return is_id_map(self.name)

    def lerobot_info(self) -> dict[str, Any]:
        """The lerobot feature entry: always a flat vector of ``size`` values."""
        return {"dtype": self.dtype, "shape": (self.size,), "names": None}


def is_id_map(name: str) -> bool:
    """Whether ``name`` is a per-pixel map: ``label.segmentation.*`` or ``label.object_masks.*``."""
    return name.startswith((SEGMENTATION_PREFIX, OBJECT_MASKS_PREFIX))


def _f(name: str, dtype: str, shape: tuple[int, ...], doc: str) -> LabelFeature:
    return LabelFeature(name=name, dtype=dtype, shape=shape, doc=doc)


def frame_label_features(
    action_dim: int, *, chunk: int = CHUNK_SIZE, plan: int = PLAN_POINTS
) -> tuple[LabelFeature, ...]:
    """The per-frame labels ``rrs annotate`` adds (segmentation maps excluded).

    Args:
        action_dim: A, the size of the dataset's ``action`` feature.
        chunk: H, actions per chunk.
        plan: N, plan waypoints.
    """
    if action_dim < 1 or chunk < 1 or plan < 1:
        raise DatasetError(f"bad label sizes: action_dim={action_dim} chunk={chunk} plan={plan}")
    return (
        _f(EE_POSE, "float32", (7,), "EE position (m, base frame) + quaternion (x, y, z, w)"),
        _f(SUBTASK, "int64", (1,), "episode-local subtask index"),
        _f(ACTION_TYPE, "int64", (1,), "index into meta/rain action_types"),
        _f(TARGET_ID, "int64", (1,), "instance id of the subtask's target (0: none)"),
        _f(HAND_STATE, "int64", (1,), "0 empty, 1 holding"),
        _f(COMPLETION, "float32", (1,), "completion label y_t in {0, 1}"),
        _f(DISTANCE, "float32", (1,), "S_dist = exp(-alpha |p_ee - p_g|)"),
        _f(ALIGNMENT, "float32", (1,), "S_align = 0.5 (1 + (tr(R_ee^T R_g) - 1) / 2)"),
        _f(PLAN, "float32", (plan, 3), "plan waypoints (m, base frame)"),
        _f(ACTION_CHUNK, "float32", (chunk, action_dim), "actions t .. t+H-1"),
        _f(ACTION_CHUNK_PAD, "float32", (chunk,), "1 where the chunk runs past the episode"),
    )


def segmentation_feature(view: str, height: int, width: int) -> LabelFeature:
    """``label.segmentation.<view>``: instance ids per pixel (H, W) uint8, 0 background.

    Stored flat (H*W values per frame, row-major) in the data parquet files.
    """
    if height < 1 or width < 1:
        raise DatasetError(f"segmentation of {view!r}: bad size {height} x {width}")
    return _f(
        f"{SEGMENTATION_PREFIX}{view}",
        "uint8",
        (height, width),
        "instance id per pixel (uint8, row-major H*W), 0 background",
    )


def object_masks_feature(view: str, height: int, width: int) -> LabelFeature:
    """``label.object_masks.<view>``: (H, W) uint16, bit (id - 1) set where object id covers."""
    if height < 1 or width < 1:
        raise DatasetError(f"object masks of {view!r}: bad size {height} x {width}")
    return _f(
        f"{OBJECT_MASKS_PREFIX}{view}",
        "uint16",
        (height, width),
        "bit (id-1) set where object id covers the pixel (amodal, may overlap)",
    )


def rrs_label_features(
    action_dim: int, slots: int, *, chunk: int = CHUNK_SIZE, plan: int = PLAN_POINTS
) -> tuple[LabelFeature, ...]:
    """The K retarget label sets ``rrs augment`` adds (``label.rrs.*``), for its use.

    Args:
        action_dim: A, the size of the dataset's ``action`` feature.
        slots: K, retarget label sets per frame.
        chunk: H, actions per chunk.
        plan: N, plan waypoints.
    """
    k = slots
    r = RRS_PREFIX
    return (
        _f(r + "valid", "float32", (k,), "1 where slot k holds a label set, else 0"),
        _f(r + "action_type", "int64", (k,), "action type index of the reference subtask"),
        _f(r + "target_id", "int64", (k,), "instance id of the retarget target"),
        _f(r + "reference_subtask", "int64", (k,), "episode-local index of the reference"),
        _f(r + "action_chunk", "float32", (k, chunk, action_dim), "synthesised action chunk"),
        _f(
            r + "action_chunk_pad",
            "float32",
            (k, chunk),
            "1 where the retarget chunk runs past its synthesised trajectory",
        ),  # fmt: skip
        _f(r + "plan", "float32", (k, plan, 3), "synthesised plan waypoints (m)"),
        _f(r + "distance", "float32", (k,), "S_dist to the reference interaction pose"),
        _f(r + "alignment", "float32", (k,), "S_align to the reference interaction pose"),
        _f(r + "junction_frame", "int64", (k,), "reference frame of the junction k*"),
        _f(r + "junction_score", "float32", (k,), "junction score S_k* (Eq. 7)"),
        _f(r + "approach_method", "int64", (k,), "0 Hermite, 1 linear"),
    )


def logical_shapes(features: tuple[LabelFeature, ...]) -> dict[str, list[int]]:
    """``meta/rain`` ``shapes`` entries of ``features``."""
    return {f.name: list(f.shape) for f in features}


def flatten(values: NDArray[Any], feature: LabelFeature) -> NDArray[Any]:
    """(T, *shape) -> (T, size) in the feature's dtype; scalar features (T,) or (T, 1) -> (T,)."""
    arr = np.asarray(values)
    if arr.shape[1:] not in (feature.shape, (feature.size,)) and not (
        feature.size == 1 and arr.ndim == 1
    ):
        raise DatasetError(
            f"{feature.name}: values of shape {arr.shape[1:]} per frame, expected {feature.shape}"
        )
    dtype = np.dtype(feature.dtype)
    if dtype.kind == "u" and arr.size and (arr.min() < 0 or arr.max() > np.iinfo(dtype).max):
        raise DatasetError(
            f"{feature.name}: values {arr.min()}..{arr.max()} do not fit {feature.dtype}"
        )
    flat = arr.reshape(len(arr), feature.size).astype(dtype)
    return flat[:, 0] if feature.size == 1 else flat


def unflatten(values: NDArray[Any], shape: tuple[int, ...] | list[int]) -> NDArray[Any]:
    """(T, size) or (T,) stored values -> (T, *shape)."""
    arr = np.asarray(values)
    return arr.reshape(len(arr), *shape)
