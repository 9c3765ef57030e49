"""Images of retarget label sets: what ``rrs inspect-rrs`` draws for a few accepted ones.

Per label set, every camera side by side (the annotators' drawing: upscaled frame,
projected overlays with the ``meta/rain`` calibration) with the *retarget* target's mask
tinted, the synthesised approach (approach actions integrated from the EE pose at t), the
junction r_{k*}, the reused reference up to its interaction point, and the label set's plan;
the caption names the frame, the retarget subtask, the method and S_dist / S_align. The
sample takes one label set per action type in turn (seeded), so each kind is shown.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from annotators.drawing import (
    caption,
    draw_overlays,
    plan_overlays,
    retarget_overlays,
    tint_mask,
    upscale,
)
from annotators.frames import episode_frames
from dataset_tools import schema
from dataset_tools.integrity import check_dataset
from dataset_tools.local_dataset import LocalDataset
from dataset_tools.output_paths import atomic_output_dir, relocate
from rrs.augment import features as F
from rrs.core.actions import integrate_ee_delta
from rrs.core.errors import ConfigError, DatasetError


@dataclass
class InspectSetsSummary:
    """What ``rrs inspect-rrs`` wrote: one PNG per label set."""

    dataset: str
    out: str
    pngs: list[str] = field(default_factory=list)
    label_sets: list[str] = field(default_factory=list)

    def to_text(self) -> str:
        """A one-screen human summary."""
        lines = [f"inspected {len(self.pngs)} retarget label sets of {self.dataset} -> {self.out}"]
        lines += [f"  {Path(p).name}: {s}" for p, s in zip(self.pngs, self.label_sets, strict=True)]
        return "\n".join(lines)


def _image(
    view_rgb: NDArray[np.uint8],
    seg: NDArray[np.uint8] | None,
    target: int,
    calib: dict | None,
    overlays: list,
    ee: NDArray[np.float64],
    scale: int,
) -> NDArray[np.uint8]:
    img = view_rgb
    if seg is not None and target > 0:
        img = tint_mask(img, seg == target)
    img = upscale(img, scale)
    if calib is not None:
        img = draw_overlays(img, overlays, calib, (ee[:3], ee[3:]), scale=scale)
    return img


def inspect_label_sets(
    dataset: Path, out: Path, *, count: int = 3, seed: int = 0, scale: int = 4
) -> InspectSetsSummary:
    """Draw ``count`` accepted label sets of ``dataset`` into ``out`` (PNG files)."""

    from validators.label_sets import label_sets
    from validators.loading import load_view
    from validators.validate import replay_sample

    if count < 1 or not 1 <= scale <= 16:
        raise ConfigError(f"count={count} must be >= 1 and scale={scale} in 1..16")
    check_dataset(dataset, videos=False)  # the frames drawn are decoded anyway
    view = load_view(dataset)
    if not view.has_rrs or view.report is None:
        raise DatasetError(f"{dataset} has no retarget label sets; run rrs augment first")
    sample = replay_sample(list(label_sets(view)), count, seed)
    ds = LocalDataset.open(dataset, check=True)
    with atomic_output_dir(out, overwrite=True, inputs=[dataset]) as tmp:
        summary = _draw(view, ds, sample, tmp, scale)
    final = str(Path(out).absolute())
    summary.out, summary.pngs = final, [relocate(p, tmp, final) for p in summary.pngs]
    summary.dataset = str(dataset)
    return summary


def _draw(view: Any, ds: Any, sample: list[Any], out: Path, scale: int) -> InspectSetsSummary:
    from PIL import Image

    views = [k[len(schema.IMAGE_PREFIX) :] for k in ds.video_keys]
    summary = InspectSetsSummary("", str(out))
    c, space = view.columns, view.meta.action_space
    frames: dict[tuple[int, str], NDArray[np.uint8]] = {}
    for s in sample:
        rows = view.episode_rows(s.episode)
        ee = c[schema.EE_POSE][rows].astype(np.float64)
        approach, _ = integrate_ee_delta(ee[s.frame, :3], ee[s.frame, 3:], s.approach, space=space)
        ref = s.reference
        remainder = ee[s.junction_frame : ref.interaction_frame + 1, :3]
        plan = c[F.PLAN][s.row, s.slot].astype(np.float64)
        overlays = retarget_overlays(approach, ee[s.junction_frame, :3], remainder)
        overlays += plan_overlays(plan, ee[s.frame, :3])[1:]  # the plan's interaction point
        tiles = []
        for v in views:
            if (s.episode, v) not in frames:
                frames[(s.episode, v)] = episode_frames(ds, s.episode, v)
            rgb = frames[(s.episode, v)][s.frame]
            seg = view.segmentation.get(v)
            img = _image(
                rgb,
                seg[s.row] if seg is not None else None,
                ref.target_id,
                view.meta.cameras.get(v),
                overlays,
                ee[s.frame],
                scale,
            )
            tiles.append(caption(img, [v]))
        held = f" holding {s.held_object}" if s.held_object else ""
        text = (
            f"ep {s.episode} frame {s.frame} slot {s.slot}: retarget {ref.action_type} "
            f"{ref.target}{held} ({s.method})"
        )
        d, al = c[F.DISTANCE][s.row, s.slot], c[F.ALIGNMENT][s.row, s.slot]
        stats = (
            f"junction frame {s.junction_frame}, approach {len(s.approach)} steps, "
            f"S_dist {d:.2f}, S_align {al:.2f}"
        )
        png = out / f"rrs_ep{s.episode}_frame{s.frame:04d}_slot{s.slot}.png"
        Image.fromarray(caption(np.hstack(tiles), [text, stats])).save(png)
        summary.pngs.append(str(png))
        summary.label_sets.append(text)
    return summary
