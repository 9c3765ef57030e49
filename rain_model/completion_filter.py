"""What the switching rule reads: the Progress Head's completion, raw or filtered.

The paper's rule switches at ``switch_consecutive`` (2) evaluations in a row at or above
``switch_threshold`` (0.7). A head whose readings flicker (0.78, then under 0.7, then 0.95)
never gives two in a row. A causal filter of the readings since the subtask began steadies
the signal and keeps the rule as it is:

- ``"none"``: the raw readings (the paper's);
- ``"median3"``: the median of the last 3 readings (one outlier in three is ignored);
- ``"mean3"``: their mean.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from rrs.core.errors import choice_error

COMPLETION_FILTERS = ("none", "median3", "mean3")


def filtered(readings: Sequence[float], kind: str) -> list[float]:
    """The filtered value after each reading of one subtask (causal, same length)."""
    if kind not in COMPLETION_FILTERS:
        raise choice_error("deploy.completion_filter", kind, COMPLETION_FILTERS)
    if kind == "none":
        return [float(c) for c in readings]
    reduce = np.median if kind == "median3" else np.mean
    return [float(reduce(readings[max(0, i - 2) : i + 1])) for i in range(len(readings))]
