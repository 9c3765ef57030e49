"""A tiny, randomly initialised SAM 2 video checkpoint: the real classes, no download.

Tests and benchmarks use it to exercise :class:`annotators.masks_sam2.Sam2Tracker` wiring
(prompts, ids, memory, propagation, devices) where the real weights cannot be fetched. Its
masks mean nothing (its object-score head is biased to "present", so that every frame gets
a mask rather than SAM 2's "no object" logits of -1024); its architecture is SAM 2's (Hiera
backbone, FPN neck, prompt encoder, mask decoder, memory encoder and memory attention) at
widths the 64-channel memory path of transformers' implementation allows
(``fpn_hidden_size`` a multiple of 64, above it).
"""

from __future__ import annotations

from pathlib import Path

from rrs.core._optional import require
from rrs.core.errors import ConfigError


def save_tiny_checkpoint(out: str | Path, *, image_size: int = 64, seed: int = 0) -> Path:
    """Write a random SAM 2 video model and its processor to ``out``; returns ``out``.

    Args:
        out: Directory (created).
        image_size: Model input size, px (a multiple of 32; frames are resized to it).
        seed: Torch seed of the random weights.
    """
    if image_size % 32 or image_size < 32:
        raise ConfigError(f"image_size={image_size}: must be a multiple of 32")
    torch, tf = require("torch"), require("transformers")
    from transformers.models.sam2.image_processing_sam2_fast import Sam2ImageProcessorFast
    from transformers.models.sam2_video.video_processing_sam2_video import (
        Sam2VideoVideoProcessor,
    )

    s = image_size
    grid = [[s // 4, s // 4], [s // 8, s // 8], [s // 16, s // 16]]
    backbone = tf.Sam2HieraDetConfig(
        hidden_size=12, image_size=s, patch_stride=4, patch_kernel_size=7, patch_padding=3,
        blocks_per_stage=[1, 1, 1, 1], embed_dim_per_stage=[12, 24, 48, 96],
    )  # fmt: skip
    vision = tf.Sam2VisionConfig(
        backbone_config=backbone, backbone_channel_list=[96, 48, 24, 12],
        backbone_feature_sizes=grid, fpn_hidden_size=128,
    )  # fmt: skip
    config = tf.Sam2VideoConfig(
        vision_config=vision,
        prompt_encoder_config={"image_size": s, "patch_size": 16, "mask_input_channels": 8,
                               "hidden_size": 128},
        mask_decoder_config={"hidden_size": 128, "mlp_dim": 64, "num_attention_heads": 4,
                             "iou_head_hidden_dim": 32},
        image_size=s,
        memory_attention_hidden_size=128,
        memory_attention_num_layers=1,
        memory_attention_feed_forward_hidden_size=32,
        memory_attention_rope_feat_sizes=grid[-1],
        memory_encoder_hidden_size=128,
        mask_downsampler_embed_dim=128,
        memory_fuser_embed_dim=128,
    )  # fmt: skip
    torch.manual_seed(seed)
    model = tf.Sam2VideoModel(config).eval()
    with torch.no_grad():  # random object scores say "absent" about half the time: say present
        model.mask_decoder.pred_obj_score_head.proj_out.bias.fill_(10.0)
    processor = tf.Sam2VideoProcessor(
        image_processor=Sam2ImageProcessorFast(
            size={"height": s, "width": s}, mask_size={"height": s // 4, "width": s // 4}
        ),
        video_processor=Sam2VideoVideoProcessor(size={"height": s, "width": s}),
        target_size=s,
    )
    out = Path(out)
    model.save_pretrained(out)
    processor.save_pretrained(out)
    return out
