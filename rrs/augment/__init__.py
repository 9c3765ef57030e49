"""The dataset-level RRS pipeline behind ``rrs augment`` (docs/method.md, docs/data-contract.md).

For every frame of a labelled LeRobot dataset: the candidate rules on the episode's
subtask table (:mod:`rrs.augment.frame_candidates`), then junction, approach, TOPP-RA
timing and action conversion (:func:`rrs.retarget_ee`) for up to K candidates, stored as
the ``label.rrs.*`` features (:mod:`rrs.augment.features`) with a report of every
candidate under ``meta/rain/`` (:mod:`dataset_tools.candidate_report`). Episodes run in worker
processes or Ray tasks (:mod:`dataset_tools.engine`), shards split the episodes across machines
(:mod:`rrs.augment.shards`).

Example::

    from rrs.augment import AugmentConfig, augment
    summary = augment(AugmentConfig(src=Path("demo_labelled"), method="rrs", workers=2))
    print(summary.to_text())
"""

from __future__ import annotations

from rrs.augment.config import AugmentConfig, ShardSpec
from rrs.augment.pipeline import augment
from rrs.augment.summary import AugmentSummary
from rrs.augment.workspace import Workspace

__all__ = ["AugmentConfig", "AugmentSummary", "ShardSpec", "Workspace", "augment"]
