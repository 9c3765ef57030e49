"""Configuration of the RAIN network, its training and its deployment (no torch here).

Three frozen dataclasses grouped in :class:`RainConfig`; :func:`get_preset` returns the named
presets ``rain-s`` and ``rain-l`` (the paper's Tab. 3) and ``rain-tiny`` (CPU, tests, demo).
Dataset-dependent fields of :class:`ModelConfig` (views, action types, state and action sizes,
the action space) start empty or at their defaults and are filled from the dataset by
``rain_model.fit``.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Any

from dataset_tools.rain_meta import ActionSpace
from rain_model._validate import check_positive, check_probability, check_range
from rain_model.completion_filter import COMPLETION_FILTERS
from rrs.core.errors import ConfigError, choice_error

ACTION_EMBEDDINGS = ("learned", "clip")
TIME_CONDITIONINGS = ("adaln_zero", "adaln_single")


@dataclass(frozen=True)
class EncoderConfig:
    """Frozen DINOv2 vision encoder (``transformers.Dinov2Model``).

    Attributes:
        path: Local directory of a DINOv2 checkpoint (``Dinov2Model.save_pretrained`` layout).
        pretrained: Whether weights must come from ``path``; ``False`` builds the architecture
            below with random weights (``rain-tiny``, benchmarks).
        hidden_size: Token width d of the encoder (ViT-S 384, ViT-L 1024).
        num_layers: Transformer layers of the encoder.
        num_heads: Attention heads of the encoder.
        patch_size: Patch side in pixels (14 for DINOv2).
        image_size: Side in pixels the camera images are resized to; the feature grid is
            ``image_size // patch_size`` on a side.
    """

    path: str | None = None
    pretrained: bool = True
    hidden_size: int = 384
    num_layers: int = 12
    num_heads: int = 6
    patch_size: int = 14
    image_size: int = 224

    def __post_init__(self) -> None:
        for name in ("hidden_size", "num_layers", "num_heads", "patch_size", "image_size"):
            check_positive(f"encoder.{name}", getattr(self, name))
        if self.hidden_size % self.num_heads:
            raise ConfigError(
                f"encoder.hidden_size={self.hidden_size} is not divisible by "
                f"encoder.num_heads={self.num_heads}"
            )
        if self.image_size % self.patch_size:
            raise ConfigError(
                f"encoder.image_size={self.image_size} is not a multiple of "
                f"encoder.patch_size={self.patch_size}"
            )

    @property
    def grid(self) -> int:
        """Feature-grid side h = w in tokens."""
        return self.image_size // self.patch_size


#: Observation key of the true interaction point (3,), m, that a ``privileged_target``
#: policy reads (the environment or the evaluation adds it).
PRIVILEGED_TARGET = "privileged.target_point"


@dataclass(frozen=True)
class ModelConfig:
    """TCE, PlanDiT and Progress Head sizes plus the dataset-dependent fields.

    Attributes:
        encoder: The frozen vision encoder.
        action_embedding: ``"learned"`` (an embedding table) or ``"clip"`` (frozen CLIP text
            embedding of the action-type word, then a learned projection).
        clip_path: Local directory of a CLIP text model and tokenizer; needed for ``"clip"``.
        clip_dim: Width of the CLIP text embedding (ViT-B/32 512, ViT-L/14 768).
        hidden_size: Width of TCE context and PlanDiT tokens.
        num_blocks: PlanDiT blocks.
        num_heads: Attention heads in TCE and PlanDiT.
        head_dim: Width per head; attention runs at ``num_heads * head_dim`` and projects back
            (1024 is not divisible by the paper's 12 heads).
        mlp_ratio: FFN expansion factor.
        time_conditioning: How the flow time enters PlanDiT: ``"adaln_zero"`` (a modulation
            layer per block, DiT) or ``"adaln_single"`` (one shared layer, PixArt-alpha).
        tarln_hidden: Channels of the spatial MLP that maps a mask to (gamma, beta).
        target_geometry: Append one token per view with the target mask's centroid, extent
            and spatial-softmax keypoints of the view's features to the TCE context
            (:mod:`rain_model.target_geometry`, an extension of the paper's TCE; False: the
            paper's TCE alone).
        keypoints: Spatial-softmax keypoints per view of ``target_geometry`` (0: none).
        privileged_target: Give the model the subtask's true interaction point (m, base
            frame) as one more context token: the upper bound of control in the diagnostic
            ladder (``docs/results/ladder.md``), not a deployable policy. Training reads it
            from the plan labels' last waypoint, evaluation from the simulator.
        chunk_size: Actions per chunk H.
        plan_size: Plan waypoints N.
        views: Camera names, in order (``observation.images.<view>``).
        mask_views: The views whose target masks the model reads; the others are RGB only:
            their masks are empty in training and at deployment, whatever the caller
            passes (a wrist camera nothing could mask). ``None``: every view.
        action_types: The action-type vocabulary (``label.action_type`` indexes into it).
        state_dim: Size of ``observation.state``.
        action_dim: Size of one action A.
        action_space: How the actions are executed (the dataset's ``meta/rain`` action
            space: EE-delta with its scales, or joint-absolute targets; gripper values).
    """

    encoder: EncoderConfig = field(default_factory=EncoderConfig)
    action_embedding: str = "learned"
    clip_path: str | None = None
    clip_dim: int = 512
    hidden_size: int = 768
    num_blocks: int = 12
    num_heads: int = 12
    head_dim: int = 64
    mlp_ratio: float = 4.0
    time_conditioning: str = "adaln_zero"
    tarln_hidden: int = 128
    target_geometry: bool = False
    keypoints: int = 8
    privileged_target: bool = False
    chunk_size: int = 16
    plan_size: int = 8
    views: tuple[str, ...] = ()
    mask_views: tuple[str, ...] | None = None
    action_types: tuple[str, ...] = ()
    state_dim: int = 0
    action_dim: int = 0
    action_space: ActionSpace = field(default_factory=ActionSpace)

    def __post_init__(self) -> None:
        if self.time_conditioning not in TIME_CONDITIONINGS:
            raise choice_error("model.time_conditioning", self.time_conditioning,
                               TIME_CONDITIONINGS)  # fmt: skip
        if self.action_embedding not in ACTION_EMBEDDINGS:
            raise choice_error("model.action_embedding", self.action_embedding, ACTION_EMBEDDINGS)
        for name in ("clip_dim", "hidden_size", "num_blocks", "num_heads", "head_dim"):
            check_positive(f"model.{name}", getattr(self, name))
        for name in ("tarln_hidden", "chunk_size", "plan_size"):
            check_positive(f"model.{name}", getattr(self, name))
        check_positive("model.mlp_ratio", self.mlp_ratio)
        check_range("model.keypoints", self.keypoints, 0, None)
        check_range("model.state_dim", self.state_dim, 0, None)
        check_range("model.action_dim", self.action_dim, 0, None)
        if len(set(self.views)) != len(self.views):
            raise ConfigError(f"model.views={self.views!r} repeats a view")
        if self.mask_views is not None and self.views and set(self.mask_views) - set(self.views):
            raise ConfigError(f"model.mask_views={self.mask_views!r} names views that are not "
                              f"in model.views={self.views!r}")  # fmt: skip

    @property
    def is_resolved(self) -> bool:
        """Whether the dataset-dependent fields are filled."""
        return bool(self.views and self.action_types and self.state_dim and self.action_dim)

    def check_resolved(self) -> None:
        """Raise :class:`ConfigError` naming the first dataset-dependent field still empty."""
        for name in ("views", "action_types", "state_dim", "action_dim"):
            if not getattr(self, name):
                raise ConfigError(
                    f"model.{name} is empty: it is filled from the dataset by rain_model.fit, "
                    "or set it explicitly to build a model without a dataset"
                )


@dataclass(frozen=True)
class TrainConfig:
    """Optimisation, loss weights and batching (paper defaults, docs/method.md).

    Attributes:
        lr: AdamW base learning rate.
        weight_decay: AdamW decoupled weight decay.
        warmup_steps: Linear warm-up steps of each stage, then cosine decay to 0.
        stage1_steps: Steps of stage 1 (everything but the Progress Head).
        stage2_steps: Steps of stage 2 (the Progress Head alone, frozen trunk).
        grad_clip: Global gradient-norm threshold.
        mixed_precision: bf16 autocast, applied on CUDA only.
        lambda_fm, lambda_cons, lambda_dist, lambda_align, lambda_comp: Loss weights (Eq. 3-6).
        groups_per_batch: Subtask groups per batch and per process.
        frames_per_group: K frames of one subtask per group (consistency loss, Eq. 4).
        rrs_probability: Probability of serving a valid ``label.rrs.*`` set instead.
        num_workers: DataLoader worker processes.
        seed: Seed of initialisation, sampling, noise and flow times.
        save_every: Checkpoint period in steps (and at the end of each stage).
        log_every: Loss-log period in steps.
        keep_last: Checkpoints kept on disk.
        cache_frames: Decoded frames each data process keeps in memory (0: none).
        image_shift: Random shift of each view and its mask during training, pixels of the
            encoder's input (:func:`rain_model.augment.random_shift`; 0: none, the paper's).
    """

    lr: float = 1e-4
    weight_decay: float = 0.01
    warmup_steps: int = 2000
    stage1_steps: int = 100_000
    stage2_steps: int = 10_000
    grad_clip: float = 1.0
    mixed_precision: bool = True
    lambda_fm: float = 1.0
    lambda_cons: float = 0.1
    lambda_dist: float = 0.3
    lambda_align: float = 0.3
    lambda_comp: float = 1.2
    groups_per_batch: int = 64
    frames_per_group: int = 4
    rrs_probability: float = 0.5
    num_workers: int = 4
    seed: int = 0
    save_every: int = 5000
    log_every: int = 50
    keep_last: int = 2
    cache_frames: int = 0
    image_shift: int = 0

    def __post_init__(self) -> None:
        for name in ("lr", "grad_clip", "groups_per_batch", "frames_per_group"):
            check_positive(f"train.{name}", getattr(self, name))
        for name in ("save_every", "log_every", "keep_last"):
            check_positive(f"train.{name}", getattr(self, name))
        for name in ("weight_decay", "warmup_steps", "stage1_steps", "stage2_steps"):
            check_range(f"train.{name}", getattr(self, name), 0, None)
        for name in ("num_workers", "seed", "cache_frames", "image_shift"):
            check_range(f"train.{name}", getattr(self, name), 0, None)
        for name in ("lambda_fm", "lambda_cons", "lambda_dist", "lambda_align", "lambda_comp"):
            check_range(f"train.{name}", getattr(self, name), 0, None)
        check_probability("train.rrs_probability", self.rrs_probability)

    @property
    def batch_size(self) -> int:
        """Frames per batch and per process."""
        return self.groups_per_batch * self.frames_per_group


@dataclass(frozen=True)
class DeployConfig:
    """Rollout defaults.

    Attributes:
        flow_steps: Euler steps of the flow ODE per chunk.
        execute_actions: Actions of each chunk executed before re-planning.
        switch_threshold: Completion probability that counts towards a subtask switch.
        switch_consecutive: Consecutive completion evaluations at or above the threshold to
            switch.
        progress_every: Control steps between Progress Head evaluations while a chunk
            executes (1: every step, as the paper's "two consecutive timesteps"; a value
            >= ``execute_actions`` judges completion only at chunk queries). With labels
            that are 1 only in the last ``completion_window`` seconds of a subtask, switching
            needs ``completion_window * fps >= switch_consecutive * progress_every``.
        completion_filter: What the rule reads (:mod:`rain_model.completion_filter`):
            ``"none"`` (the raw readings, the paper's), ``"median3"`` or ``"mean3"`` of
            the last 3 readings of the subtask.
    """

    flow_steps: int = 4
    execute_actions: int = 8
    switch_threshold: float = 0.7
    switch_consecutive: int = 2
    progress_every: int = 1
    completion_filter: str = "none"

    def __post_init__(self) -> None:
        for name in ("flow_steps", "execute_actions", "switch_consecutive", "progress_every"):
            check_positive(f"deploy.{name}", getattr(self, name))
        check_probability("deploy.switch_threshold", self.switch_threshold)
        if self.completion_filter not in COMPLETION_FILTERS:
            raise choice_error("deploy.completion_filter", self.completion_filter,
                               COMPLETION_FILTERS)  # fmt: skip


@dataclass(frozen=True)
class RainConfig:
    """Everything a RAIN run needs: model, training and deployment."""

    name: str = "custom"
    model: ModelConfig = field(default_factory=ModelConfig)
    train: TrainConfig = field(default_factory=TrainConfig)
    deploy: DeployConfig = field(default_factory=DeployConfig)

    def __post_init__(self) -> None:
        if self.deploy.execute_actions > self.model.chunk_size:
            raise ConfigError(
                f"deploy.execute_actions={self.deploy.execute_actions} exceeds "
                f"model.chunk_size={self.model.chunk_size}"
            )

    def to_dict(self) -> dict[str, Any]:
        """A JSON-ready dict (tuples become lists)."""
        return dataclasses.asdict(self)

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> RainConfig:
        """Inverse of :meth:`to_dict`; unknown keys raise :class:`ConfigError` naming them."""
        return _from_dict(cls, data, "")

    def replace(self, **sections: Any) -> RainConfig:
        """Copy with fields of sections replaced, e.g. ``replace(train={"lr": 3e-4})``."""
        changes = {}
        for name, value in sections.items():
            if isinstance(value, dict):
                changes[name] = dataclasses.replace(getattr(self, name), **value)
            else:
                changes[name] = value
        return dataclasses.replace(self, **changes)


def _from_dict(cls: Any, data: dict[str, Any], prefix: str) -> Any:
    fields = {f.name: f for f in dataclasses.fields(cls)}
    unknown = sorted(set(data) - set(fields))
    if unknown:
        raise ConfigError(f"unknown config field(s) {[prefix + u for u in unknown]}")
    kwargs: dict[str, Any] = {}
    for name, value in data.items():
        sub = _SECTIONS.get(name)
        if sub is not None and isinstance(value, dict):
            kwargs[name] = _from_dict(sub, value, f"{prefix}{name}.")
        elif isinstance(value, list):
            kwargs[name] = tuple(value)
        else:
            kwargs[name] = value
    return cls(**kwargs)


_SECTIONS: dict[str, type] = {
    "model": ModelConfig,
    "train": TrainConfig,
    "deploy": DeployConfig,
    "encoder": EncoderConfig,
    "action_space": ActionSpace,
}
