"""The ``label.rrs.*`` features ``rrs augment`` writes: K slots per frame.

The contract's features (:func:`dataset_tools.schema.rrs_label_features`); among them
``label.rrs.action_chunk_pad`` (K, H) is 1 where a retarget chunk runs past the end of its
synthesised trajectory (the reference subtask's end) and repeats the last action, like
``label.action_chunk_pad`` at an episode's end. Empty slots hold ``valid = 0`` and
:data:`dataset_tools.schema.EMPTY_SLOT` (-1, or -1.0) in every other field.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from dataset_tools import schema
from dataset_tools.schema import LabelFeature

P = schema.RRS_PREFIX
VALID, ACTION_TYPE, TARGET_ID = schema.RRS_VALID, schema.RRS_ACTION_TYPE, schema.RRS_TARGET_ID
REFERENCE, CHUNK, CHUNK_PAD = schema.RRS_REFERENCE, schema.RRS_CHUNK, schema.RRS_CHUNK_PAD
PLAN, DISTANCE, ALIGNMENT = schema.RRS_PLAN, schema.RRS_DISTANCE, schema.RRS_ALIGNMENT
JUNCTION_FRAME, JUNCTION_SCORE = schema.RRS_JUNCTION_FRAME, schema.RRS_JUNCTION_SCORE
METHOD = schema.RRS_METHOD

#: ``label.rrs.approach_method`` codes.
METHOD_CODES: dict[str, int] = schema.APPROACH_METHOD_CODES


def augment_features(
    action_dim: int, slots: int, *, chunk: int = schema.CHUNK_SIZE, plan: int = schema.PLAN_POINTS
) -> tuple[LabelFeature, ...]:
    """Every feature ``rrs augment`` adds, in the order it writes them.

    Args:
        action_dim: A, the size of ``action``.
        slots: K, label sets per frame.
        chunk: H, actions per chunk.
        plan: N, plan waypoints.
    """
    return schema.rrs_label_features(action_dim, slots, chunk=chunk, plan=plan)


def empty_slots(frames: int, features: tuple[LabelFeature, ...]) -> dict[str, NDArray[Any]]:
    """Arrays (frames, *shape) for ``features``: ``valid`` 0, every other field -1."""
    out: dict[str, NDArray[Any]] = {}
    for f in features:
        fill = 0 if f.name == VALID else schema.EMPTY_SLOT
        out[f.name] = np.full((frames, *f.shape), fill, dtype=np.dtype(f.dtype))
    return out
