"""Batches made of groups of frames from one subtask (for the consistency loss, Eq. 4).

The batch of global step s on rank r is a pure function of (seed, s, r): resuming at step s
replays exactly the batches a run without interruption would have drawn, and each rank draws
its own independent batches. Groups are drawn with probability proportional to their size, so
every frame is equally likely overall; a group shorter than K frames is sampled with
replacement. Each entry is ``(dataset index, sample seed)``.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence

import numpy as np

from rrs.core.errors import DatasetError


class GroupBatchSampler:
    """Batch sampler for ``torch.utils.data.DataLoader(batch_sampler=...)``.

    Args:
        groups: Dataset indices of each subtask (``RainDataset.subtask_groups()``).
        groups_per_batch: Groups per batch G.
        frames_per_group: Frames per group K.
        seed: Base seed.
        rank: This process's rank.
        start_step: First global step to draw.
        num_steps: Batches to draw.
    """

    def __init__(
        self,
        groups: Sequence[np.ndarray],
        *,
        groups_per_batch: int,
        frames_per_group: int,
        seed: int,
        rank: int = 0,
        start_step: int = 0,
        num_steps: int,
    ):
        self.groups = [np.asarray(g) for g in groups if len(g)]
        if not self.groups:
            raise DatasetError("the dataset has no frames to sample (no subtask groups)")
        sizes = np.array([len(g) for g in self.groups], dtype=np.float64)
        self.weights = sizes / sizes.sum()
        self.groups_per_batch = groups_per_batch
        self.frames_per_group = frames_per_group
        self.seed, self.rank = seed, rank
        self.start_step, self.num_steps = start_step, num_steps

    def __len__(self) -> int:
        return self.num_steps

    def batch(self, step: int) -> list[tuple[int, int]]:
        """The batch of global step ``step``: G*K ``(index, sample_seed)`` pairs."""
        rng = np.random.default_rng([self.seed, step, self.rank])
        k = self.frames_per_group
        chosen = rng.choice(len(self.groups), size=self.groups_per_batch, p=self.weights)
        out: list[tuple[int, int]] = []
        for g in chosen:
            members = self.groups[int(g)]
            picks = rng.choice(members, size=k, replace=len(members) < k)
            seeds = rng.integers(0, 2**31 - 1, size=k)
            out.extend((int(i), int(s)) for i, s in zip(picks, seeds, strict=True))
        return out

    def __iter__(self) -> Iterator[list[tuple[int, int]]]:
        for step in range(self.start_step, self.start_step + self.num_steps):
            yield self.batch(step)
