"""What ``rrs train`` asks of the trainer: a preset plus overrides, and the run it starts."""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import TYPE_CHECKING, Any

from rain_model.configuration_rain import RainConfig
from rain_model.presets import get_preset

if TYPE_CHECKING:
    from rain_model.trainer import FitResult


@dataclass(frozen=True)
class TrainRequest:
    """Everything ``rrs train`` passes to the trainer; unset fields keep the preset's value.

    Attributes:
        dataset: Root of the labelled LeRobot dataset.
        output_dir: Run directory (``rrs train --out``).
        preset: ``rain-s``, ``rain-l`` or ``rain-tiny``.
        encoder_path: Local DINOv2 directory (required by ``rain-s``/``rain-l`` unless
            ``random_encoder``).
        clip_path: Local CLIP text directory; switches the action-type embedding to CLIP.
        random_encoder: Use a random-initialised encoder of the preset's size.
        target_geometry: Override the preset's ``model.target_geometry`` (the mask-geometry
            tokens beside TCE; False: the paper's TCE alone), or None to keep it.
        privileged_target: Give the model the true interaction point (the diagnostic
            ladder's upper bound; not deployable).
        stage1_steps: Steps of stage 1 (everything but the Progress Head).
        stage2_steps: Steps of stage 2 (the Progress Head on the frozen trunk).
        groups_per_batch: Subtask groups per batch (each ``frames_per_group`` frames).
        frames_per_group: Frames drawn per subtask group (the consistency loss compares them).
        lr: Peak learning rate of AdamW.
        rrs_probability: Probability of training on a retarget label set when a frame has one.
        num_workers: Data-loading processes.
        seed: Training seed.
        image_shift: Shift each view and its mask by up to this many pixels of the encoder's
            input during training (DrQ's random shift; 0: none).
        cache_frames: Decoded frames each data process keeps in memory (give at least the
            dataset's frames, or every batch decodes video again).
        device: ``cpu``, ``cuda`` or ``None`` (CUDA when available).
        resume: Continue the run in ``output_dir``.
        overwrite: Replace a non-empty ``output_dir``.
        quiet: No progress bar (``rrs train --quiet``).
    """

    dataset: str
    output_dir: str
    preset: str = "rain-s"
    encoder_path: str | None = None
    clip_path: str | None = None
    random_encoder: bool = False
    target_geometry: bool | None = None
    privileged_target: bool = False
    stage1_steps: int | None = None
    stage2_steps: int | None = None
    groups_per_batch: int | None = None
    frames_per_group: int | None = None
    lr: float | None = None
    rrs_probability: float | None = None
    num_workers: int | None = None
    seed: int | None = None
    image_shift: int | None = None
    cache_frames: int | None = None
    device: str | None = None
    resume: bool = False
    overwrite: bool = False
    quiet: bool = False

    def to_config(self) -> RainConfig:
        """The preset with this request's overrides applied (validated)."""
        cfg = get_preset(self.preset)
        names = (
            "stage1_steps",
            "stage2_steps",
            "groups_per_batch",
            "frames_per_group",
            "lr",
            "rrs_probability",
            "num_workers",
            "seed",
            "image_shift",
            "cache_frames",
        )
        train = {k: getattr(self, k) for k in names if getattr(self, k) is not None}
        enc: dict[str, Any] = {}
        if self.encoder_path is not None:
            enc["path"] = self.encoder_path
        if self.random_encoder:
            enc["pretrained"] = False
        model: dict[str, Any] = {}
        if enc:
            model["encoder"] = replace(cfg.model.encoder, **enc)
        if self.clip_path is not None:
            model |= {"clip_path": self.clip_path, "action_embedding": "clip"}
        if self.target_geometry is not None:
            model["target_geometry"] = self.target_geometry
        if self.privileged_target:
            model["privileged_target"] = True
        return cfg.replace(train=train, model=model)


def train(request: TrainRequest) -> FitResult:
    """Run :func:`rain_model.fit` for ``request`` and return its :class:`FitResult`."""
    from rain_model.trainer import fit

    return fit(
        request.dataset,
        request.to_config(),
        output_dir=request.output_dir,
        resume=request.resume,
        overwrite=request.overwrite,
        device=request.device,
        progress=not request.quiet,
    )
