"""The options of ``rrs eval`` (:class:`EvalRequest`), apart from the evaluation code.

A plain dataclass with light imports, so ``rrs eval --help`` builds its options without
loading the simulator or torch (the lerobot ``configuration_*`` convention).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from examples.demo_rig import ACTION_SPACES
from rain_model.completion_filter import COMPLETION_FILTERS
from rrs.core.errors import ConfigError, choice_error

__all__ = ["EvalRequest"]


@dataclass(frozen=True)
class EvalRequest:
    """Options of ``rrs eval``.

    Attributes:
        checkpoints: ``RainPolicy.from_pretrained`` directories.
        splits: Split names (``"all"`` for every split) or JSON paths.
        variants: Row label per checkpoint (default: the directory names).
        render_size: Image size of the rollouts, pixels (the training data's resolution).
        max_episodes: Evaluate only the first episodes of each split.
        open_loop: Also compute open-loop errors on the demonstrated episodes.
        stride: Frame stride of the open-loop samples.
        device: Torch device of the policies.
        threads: Torch CPU threads (on a small shared CPU one is fastest for rain-tiny).
        progress: Show progress bars.
        probe: Also the retarget probe (:mod:`examples.evaluation.probe`) per split.
        closed_loop: Run the closed-loop rollouts (off: open-loop / probe figures only).
        oracle: Add an ``oracle`` row: ground-truth chunks and completion labels
            (:mod:`examples.evaluation.oracle`), the harness check.
        repeats: Closed-loop rollouts per episode, each with its own flow-noise seed
            (:meth:`Split.repeated`; the open-loop and probe figures use each episode once).
        oracle_action_space: The oracle's actions: ``"ee_delta"`` (LIBERO's) or ``"joint"``
            (joint-absolute targets, as ``rrs demo-data --action-space joint`` records).
        switching: Also the switch precision and recall of the Progress Head on the
            demonstrated episodes, for every completion filter
            (:mod:`examples.evaluation.switching`).
        completion_filter: What the rollouts' switching rule reads (``deploy.completion_filter``
            of the checkpoints is replaced), or None to keep the checkpoints'.
    """

    checkpoints: tuple[str, ...]
    splits: tuple[str, ...] = ("all",)
    variants: tuple[str, ...] = ()
    render_size: int = 64
    max_episodes: int | None = None
    open_loop: bool = False
    stride: int = 8
    device: str = "cpu"
    threads: int | None = 1
    progress: bool = True
    probe: bool = False
    closed_loop: bool = True
    oracle: bool = False
    oracle_action_space: str = "ee_delta"
    repeats: int = 1
    switching: bool = False
    completion_filter: str | None = None

    def __post_init__(self) -> None:
        if self.completion_filter is not None and self.completion_filter not in COMPLETION_FILTERS:
            raise choice_error("completion_filter", self.completion_filter, COMPLETION_FILTERS)
        if self.oracle_action_space not in ACTION_SPACES:
            raise choice_error("oracle_action_space", self.oracle_action_space, ACTION_SPACES)
        if not self.checkpoints and not self.oracle:
            raise ConfigError("give at least one checkpoint directory (or --oracle)")
        for c in self.checkpoints:
            if not (Path(c) / "config.json").is_file():
                raise ConfigError(f"{c} is not a RAIN checkpoint (no config.json)")
        if self.variants and len(self.variants) != len(self.checkpoints):
            raise ConfigError(f"{len(self.variants)} variant names for "
                              f"{len(self.checkpoints)} checkpoints")  # fmt: skip
        if self.repeats < 1:
            raise ConfigError(f"repeats={self.repeats}: must be at least 1")
        if self.max_episodes is not None and self.max_episodes < 1:
            raise ConfigError(f"max_episodes={self.max_episodes}: must be at least 1")
