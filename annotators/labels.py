"""All per-frame labels of one episode from its EE poses, subtasks and actions.

Returns arrays keyed by the :mod:`dataset_tools.schema` names, in logical shapes (T, ...);
flattening happens when the dataset is written.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from annotators.chunks import action_chunks
from annotators.plan import plan_waypoints
from annotators.progress import ProgressParams, completion, s_align, s_dist
from annotators.subtasks import Segmentation
from dataset_tools import schema
from rrs.core.errors import ConfigError, DatasetError


@dataclass(frozen=True)
class LabelParams:
    """Label sizes and progress parameters (recorded in ``meta/rain`` ``label_params``).

    Attributes:
        chunk: H, actions per chunk.
        plan: N, plan waypoints.
        progress: alpha and completion window.
    """

    chunk: int = schema.CHUNK_SIZE
    plan: int = schema.PLAN_POINTS
    progress: ProgressParams = field(default_factory=ProgressParams)

    def __post_init__(self) -> None:
        if self.chunk < 1 or self.plan < 1:
            raise ConfigError(f"chunk={self.chunk}, plan={self.plan}: must be >= 1")

    @classmethod
    def paper(cls) -> LabelParams:
        """The RAIN paper's sizes H = 16, N = 8 and alpha 10 1/m; completion window 0.45 s.

        The window is this toolkit's (see :mod:`annotators.progress`), not the paper's.
        """
        return cls()

    def to_meta(self) -> dict[str, Any]:
        """The ``label_params`` entry of ``meta/rain``."""
        p = asdict(self.progress)
        return {
            "H": self.chunk,
            "N": self.plan,
            "alpha": p["alpha"],
            "alpha_unit": "1/m",
            "completion_window": p["completion_window"],
            "completion_window_unit": "s",
        }


def episode_labels(
    ee: NDArray[np.float64],
    seg: Segmentation,
    actions: NDArray[Any],
    *,
    action_types: list[str],
    fps: float,
    params: LabelParams = LabelParams(),
) -> dict[str, NDArray[Any]]:
    """Per-frame labels of one episode.

    Args:
        ee: EE poses (T, 7): position (m) + quaternion (x, y, z, w), base frame.
        seg: The episode's subtasks and hand state.
        actions: The episode's actions (T, A).
        action_types: The action-type vocabulary ``label.action_type`` indexes into.
        fps: Frame rate, Hz.
        params: Sizes and progress parameters.
    """
    n = len(ee)
    out: dict[str, NDArray[Any]] = {
        schema.EE_POSE: ee.astype(np.float32),
        schema.SUBTASK: np.zeros(n, np.int64),
        schema.ACTION_TYPE: np.zeros(n, np.int64),
        schema.TARGET_ID: np.zeros(n, np.int64),
        schema.HAND_STATE: seg.hand_state.astype(np.int64),
        schema.COMPLETION: np.zeros(n, np.float32),
        schema.DISTANCE: np.zeros(n, np.float32),
        schema.ALIGNMENT: np.zeros(n, np.float32),
        schema.PLAN: np.zeros((n, params.plan, 3), np.float32),
    }
    covered = np.zeros(n, dtype=bool)
    for st in seg.subtasks:
        if st.action_type not in action_types:
            raise DatasetError(
                f"episode {st.episode}: action type {st.action_type!r} is not in "
                f"the vocabulary {action_types}"
            )
        f = np.arange(st.start, st.end + 1)
        covered[f] = True
        g = ee[st.interaction_frame]
        out[schema.SUBTASK][f] = st.index
        out[schema.ACTION_TYPE][f] = action_types.index(st.action_type)
        out[schema.TARGET_ID][f] = st.target_id
        out[schema.COMPLETION][f] = completion(f, st.end, fps, params.progress.completion_window)
        out[schema.DISTANCE][f] = s_dist(ee[f, :3], g[:3], params.progress.alpha)
        out[schema.ALIGNMENT][f] = s_align(ee[f, 3:], g[3:])
        out[schema.PLAN][f] = plan_waypoints(ee[:, :3], f, st.interaction_frame, points=params.plan)
    if not covered.all():
        raise DatasetError(
            f"episode {seg.subtasks[0].episode}: frames "
            f"{np.flatnonzero(~covered)[:5].tolist()}... belong to no subtask"
        )
    chunk, pad = action_chunks(actions, size=params.chunk)
    out[schema.ACTION_CHUNK], out[schema.ACTION_CHUNK_PAD] = chunk, pad
    return out
