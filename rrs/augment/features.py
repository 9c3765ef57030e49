"""The ``label.rrs.*`` features ``rrs augment`` writes: K slots per frame.

The contract's features (:func:`dataset_tools.schema.rrs_label_features`); among them
``label.rrs.action_chunk_pad`` (K, H) is 1 where a retarget chunk runs past the end of its
synthesised trajectory (the reference subtask's end) and repeats the last action, like
``label.action_chunk_pad`` at an episode's end. Empty slots hold ``valid = 0``, target id 0,
-1 in the other integer fields and zeros in the float fields.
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

#: Value of each integer field in an empty slot.
EMPTY_INT: dict[str, int] = {
    ACTION_TYPE: -1,
    TARGET_ID: 0,
    REFERENCE: -1,
    JUNCTION_FRAME: -1,
    METHOD: -1,
}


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
    """Arrays (frames, *shape) for ``features`` filled with the empty-slot values."""
    out: dict[str, NDArray[Any]] = {}
    for f in features:
        fill = EMPTY_INT.get(f.name, 0)
        out[f.name] = np.full((frames, *f.shape), fill, dtype=np.dtype(f.dtype))
    return out
