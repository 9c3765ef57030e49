"""Action chunks: the next H actions of each frame, padded at the episode end.

``A_t = (a_t, ..., a_{t+H-1})``; indices past the episode's last frame repeat the last
action and carry pad flag 1 (docs/data-contract.md, conventions).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from dataset_tools.schema import CHUNK_SIZE


def action_chunks(
    actions: NDArray[Any],
    *,
    size: int = CHUNK_SIZE,
) -> tuple[NDArray[np.float32], NDArray[np.float32]]:
    """Chunks (T, H, A) and pad flags (T, H) of one episode's actions (T, A)."""
    a = np.asarray(actions, dtype=np.float32)
    n = len(a)
    idx = np.arange(n)[:, None] + np.arange(size)[None, :]
    pad = (idx >= n).astype(np.float32)
    return a[np.minimum(idx, n - 1)], pad
