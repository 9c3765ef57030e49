"""``rrs inspect``: look at an episode's labels before training.

Writes into ``out``:

- ``frame_<t>.png`` per selected frame: every camera side by side, the target mask
  (``label.segmentation.<view> == label.target_id``) tinted, the overlays projected with the
  ``meta/rain`` calibration (the EE pose from ``label.ee_pose`` places a wrist camera), and a
  caption with subtask, action type, target, hand state and progress labels;
- ``plan3d_<t>.png`` instead of a projection for cameras without calibration;
- ``episode_<e>.mp4``: every frame composed the same way;
- ``timeline_<e>.png``: subtasks, hand state, completion, S_dist, S_align.

Overlays come from named sources (:data:`OVERLAY_SOURCES`): ``plan`` draws the plan; a
retarget label set (``label.rrs.*``) is drawn with :func:`annotators.drawing.retarget_overlays`
through a source registered the same way.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from annotators.drawing import Overlay, caption, draw_overlays, plan_overlays, tint_mask, upscale
from annotators.frames import episode_frames
from annotators.plot3d import plot_plan_3d
from annotators.timeline import plot_timeline
from annotators.video import write_mp4
from dataset_tools import schema
from dataset_tools.integrity import check_dataset
from dataset_tools.local_dataset import LocalDataset
from dataset_tools.output_paths import atomic_output_dir, relocate
from dataset_tools.rain_meta import RainMeta, read_rain_meta
from dataset_tools.segmentation import read_segmentation, segmentation_views
from rrs.core.errors import ConfigError, DatasetError

Labels = dict[str, NDArray[Any]]


def plan_source(labels: Labels, t: int) -> list[Overlay]:
    """The plan of frame ``t`` from the EE position."""
    return plan_overlays(labels[schema.PLAN][t].reshape(-1, 3), labels[schema.EE_POSE][t, :3])


#: Overlay sources by name: (episode labels, frame) -> overlays.
OVERLAY_SOURCES: dict[str, Callable[[Labels, int], list[Overlay]]] = {"plan": plan_source}
_NEEDED = (
    schema.EE_POSE,
    schema.SUBTASK,
    schema.TARGET_ID,
    schema.ACTION_TYPE,
    schema.PLAN,
    schema.HAND_STATE,
    schema.COMPLETION,
    schema.DISTANCE,
    schema.ALIGNMENT,
)


@dataclass(frozen=True)
class InspectConfig:
    """Options of ``rrs inspect``.

    Attributes:
        dataset: An annotated dataset root.
        episode: Episode index.
        out: Output directory (created; files in it are replaced).
        frames: Episode-local frames to draw (``None``: start, interaction and end of each
            subtask).
        scale: Integer upscaling of the camera images.
        video: Also write the episode MP4.
        overlays: Names of :data:`OVERLAY_SOURCES` to draw.
    """

    dataset: Path
    episode: int
    out: Path
    frames: tuple[int, ...] | None = None
    scale: int = 4
    video: bool = True
    overlays: tuple[str, ...] = ("plan",)

    def __post_init__(self) -> None:
        if not 1 <= self.scale <= 16:
            raise ConfigError(f"scale={self.scale}: must be in 1..16")
        for name in self.overlays:
            if name not in OVERLAY_SOURCES:
                raise ConfigError(
                    f"overlay {name!r} is unknown; choose from {sorted(OVERLAY_SOURCES)}"
                )


@dataclass
class InspectSummary:
    """What ``rrs inspect`` wrote."""

    dataset: str
    episode: int
    out: str
    frames: list[int] = field(default_factory=list)
    pngs: list[str] = field(default_factory=list)
    video: str | None = None
    timeline: str = ""
    projected: dict[str, bool] = field(default_factory=dict)

    def to_text(self) -> str:
        """A one-screen human summary."""
        return "\n".join(
            [
                f"inspected episode {self.episode} of {self.dataset} -> {self.out}",
                f"  frames   : {self.frames}",
                f"  pngs     : {len(self.pngs)}; timeline {Path(self.timeline).name}; video "
                f"{Path(self.video).name if self.video else 'not written'}",
                "  cameras  : "
                + ", ".join(
                    f"{v} (plan {'projected' if p else 'in 3D'})" for v, p in self.projected.items()
                ),
            ]
        )


def _load(ds: Any, episode: int) -> tuple[Labels, int, int]:
    if not 0 <= episode < ds.total_episodes:
        raise ConfigError(f"episode {episode} is not in {ds.root} (0..{ds.total_episodes - 1})")
    missing = [k for k in _NEEDED if k not in ds.features]
    if missing:
        raise DatasetError(f"{ds.root}: label features {missing} are missing; run rrs annotate")
    row = ds.episode(episode)
    a, b = int(row["dataset_from_index"]), int(row["dataset_to_index"])
    labels = ds.episode_columns(episode, [k for k in ds.features if k in _NEEDED])
    for view in segmentation_views(ds.features):
        labels[f"{schema.SEGMENTATION_PREFIX}{view}"] = read_segmentation(
            ds.root, view, start=a, stop=b
        )
    return labels, a, b


def _frame(
    labels: Labels,
    t: int,
    rgb: dict[str, NDArray[np.uint8]],
    meta: RainMeta,
    cfg: InspectConfig,
    episode: int,
) -> NDArray[np.uint8]:
    ee = labels[schema.EE_POSE][t].astype(np.float64)
    target = int(labels[schema.TARGET_ID][t])
    overlays = [o for name in cfg.overlays for o in OVERLAY_SOURCES[name](labels, t)]
    tiles = []
    for view, frames in rgb.items():
        img = frames[t]
        seg = labels.get(f"{schema.SEGMENTATION_PREFIX}{view}")
        if seg is not None and target > 0:
            img = tint_mask(img, seg[t] == target)
        img = upscale(img, cfg.scale)
        if view in meta.cameras:
            img = draw_overlays(
                img, overlays, meta.cameras[view], (ee[:3], ee[3:]), scale=cfg.scale
            )
        tiles.append(caption(img, [view]))
    sub = int(labels[schema.SUBTASK][t])
    rows = [s for s in meta.episode_subtasks(episode) if s.index == sub]
    name = f"{rows[0].action_type} {rows[0].target}" if rows else "?"
    hand, y = int(labels[schema.HAND_STATE][t]), float(labels[schema.COMPLETION][t])
    d, al = float(labels[schema.DISTANCE][t]), float(labels[schema.ALIGNMENT][t])
    head = [
        f"ep {episode} frame {t}  subtask {sub}: {name} (id {target})",
        f"hand {hand}  y {y:.0f}  S_dist {d:.2f}  S_align {al:.2f}",
    ]
    return caption(np.hstack(tiles), head)


def inspect_episode(cfg: InspectConfig) -> InspectSummary:
    """Draw one episode's labels into ``cfg.out``; returns what was written.

    ``cfg.out`` appears complete or not at all; an earlier output of ours there is replaced.
    """
    check_dataset(cfg.dataset, videos=False)  # inspection decodes the frames it draws
    with atomic_output_dir(cfg.out, overwrite=True, inputs=[cfg.dataset]) as tmp:
        summary = _inspect_into(cfg, tmp)
    out = str(Path(cfg.out).absolute())
    return dataclasses.replace(
        summary,
        out=out,
        pngs=[relocate(p, tmp, out) for p in summary.pngs],
        timeline=relocate(summary.timeline, tmp, out),
        video=relocate(summary.video, tmp, out) if summary.video else summary.video,
    )


def _inspect_into(cfg: InspectConfig, out_dir: Path) -> InspectSummary:
    ds = LocalDataset.open(cfg.dataset, check=True)
    meta = read_rain_meta(cfg.dataset)
    labels, a, b = _load(ds, cfg.episode)
    n = b - a
    subtasks = meta.episode_subtasks(cfg.episode)
    frames = cfg.frames or tuple(
        sorted({f for s in subtasks for f in (s.start, s.interaction_frame, s.end)})
    )
    bad = [f for f in frames if not 0 <= f < n]
    if bad:
        raise ConfigError(f"frames {bad} are outside episode {cfg.episode} (0..{n - 1})")
    views = [k[len(schema.IMAGE_PREFIX) :] for k in ds.video_keys]
    rgb = {v: episode_frames(ds, cfg.episode, v) for v in views}
    summary = InspectSummary(
        dataset=str(cfg.dataset),
        episode=cfg.episode,
        out=str(out_dir),
        frames=list(frames),
        projected={v: v in meta.cameras for v in views},
    )
    for t in frames:
        png = out_dir / f"frame_{t:04d}.png"
        _save_png(png, _frame(labels, t, rgb, meta, cfg, cfg.episode))
        summary.pngs.append(str(png))
        if not all(summary.projected.values()):
            summary.pngs.append(
                str(plot_plan_3d(out_dir / f"plan3d_{t:04d}.png", labels=labels, t=t))
            )
    summary.timeline = str(
        plot_timeline(
            out_dir / f"timeline_{cfg.episode}.png",
            subtasks=subtasks,
            fps=float(ds.fps),
            series={
                "hand state": labels[schema.HAND_STATE],
                "completion": labels[schema.COMPLETION],
                "S_dist": labels[schema.DISTANCE],
                "S_align": labels[schema.ALIGNMENT],
            },
            title=f"{cfg.dataset} episode {cfg.episode}",
            action_types=meta.action_types,
        )
    )
    if cfg.video:
        video = [_frame(labels, t, rgb, meta, cfg, cfg.episode) for t in range(n)]
        summary.video = str(
            write_mp4(out_dir / f"episode_{cfg.episode}.mp4", video, fps=float(ds.fps))
        )
    return summary


def _save_png(path: Path, image: NDArray[np.uint8]) -> None:
    from PIL import Image

    Image.fromarray(image).save(path)
