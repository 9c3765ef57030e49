"""``rrs view``: one episode as a rerun recording (``.rrd``), labels included.

lerobot's own viewer shows segmentation (if it were an image) as a near-black picture and
no ``label.*`` vector. This recording holds, on the timelines ``frame`` (episode-local
index) and ``time`` (s):

- ``cameras/<view>/rgb``: the camera images; ``cameras/<view>/segmentation``: the instance
  ids as a segmentation layer and ``cameras/<view>/target``: the current target's mask,
  both with the object names of ``meta/rain`` (one ``AnnotationContext`` at the root);
- ``cameras/<view>/plan`` and ``cameras/<view>/rrs``: the plan and the retarget label
  sets' approach curves projected with the recorded calibration (2-D line strips);
- ``world/ee``, ``world/plan``, ``world/rrs/plan``, ``world/rrs/approach``: the same in 3-D
  (robot base frame, m); an approach curve is the label set's EE-delta chunk integrated from
  the EE pose at t;
- ``progress/completion``, ``progress/distance``, ``progress/alignment``,
  ``progress/hand_state`` and ``subtasks/index``: scalar plots; ``subtasks``: one text entry
  at the start of each subtask span (type, target, frames, interaction frame);
- ``observation/state`` and ``action``: the recorded vectors as scalar plots.

Only what the dataset has is logged, so a plain ``lerobot-record`` dataset (no labels, no
``meta/rain``) gives images, state and action.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from annotators.frames import episode_frames
from dataset_tools import schema
from dataset_tools.cameras import project
from dataset_tools.lerobot_io import check_output_path
from dataset_tools.local_dataset import LocalDataset
from dataset_tools.output_paths import atomic_output_file
from dataset_tools.rain_meta import RainMeta, has_rain_meta, read_rain_meta
from dataset_tools.segmentation import read_segmentation, segmentation_views
from rrs.core._optional import require
from rrs.core.actions import integrate_ee_delta
from rrs.core.errors import ConfigError

_LABELS = (
    schema.EE_POSE, schema.SUBTASK, schema.TARGET_ID, schema.PLAN, schema.HAND_STATE,
    schema.COMPLETION, schema.DISTANCE, schema.ALIGNMENT, schema.RRS_VALID, schema.RRS_PLAN,
    schema.RRS_CHUNK, schema.STATE, schema.ACTION,
)  # fmt: skip
_SCALARS = {
    schema.COMPLETION: "progress/completion",
    schema.DISTANCE: "progress/distance",
    schema.ALIGNMENT: "progress/alignment",
    schema.HAND_STATE: "progress/hand_state",
    schema.SUBTASK: "subtasks/index",
    schema.STATE: "observation/state",
    schema.ACTION: "action",
}


@dataclass
class ViewSummary:
    """What ``rrs view`` wrote."""

    dataset: str
    episode: int
    out: str
    frames: int = 0
    entities: list[str] = field(default_factory=list)

    def to_text(self) -> str:
        """A one-screen human summary."""
        return "\n".join([
            f"rerun recording of {self.dataset} episode {self.episode} -> {self.out}",
            f"  frames   : {self.frames}",
            f"  entities : {len(self.entities)}: {', '.join(self.entities)}",
            f"  open it  : rerun {self.out}",
        ])  # fmt: skip


def _context(meta: RainMeta | None) -> Any:
    rr = require("rerun")
    infos = [rr.AnnotationInfo(id=0, label="background", color=(0, 0, 0, 0))]
    for i, name in sorted((meta.objects if meta else {}).items()):
        hue = (int(i) * 0.618) % 1.0
        rgb = tuple(int(255 * c) for c in _hsv(hue))
        infos.append(rr.AnnotationInfo(id=int(i), label=str(name), color=rgb))
    return rr.AnnotationContext(infos)


def _hsv(h: float) -> tuple[float, float, float]:
    k = (np.array([5.0, 3.0, 1.0]) + h * 6.0) % 6.0
    c = 1.0 - 0.8 * np.clip(np.minimum(k, 4.0 - k), 0.0, 1.0)
    return float(c[0]), float(c[1]), float(c[2])


def _strips(points: list[NDArray[np.float64]], calib: dict[str, Any] | None,
            ee: NDArray[np.float64]) -> list[NDArray[np.float64]]:  # fmt: skip
    """3-D strips, or their projections (only points in front of the camera) with ``calib``."""
    if calib is None:
        return points
    out = []
    for p in points:
        uv, front = project(p, calib, (ee[:3], ee[3:]))
        if front.sum() > 1:
            out.append(uv[front])
    return out


Strips = list[NDArray[np.float64]]


def _label_sets(labels: dict[str, NDArray[Any]], t: int, meta: RainMeta | None,
                chunk: int) -> tuple[Strips, Strips]:  # fmt: skip
    """Plans (with the EE position first) and approach curves of frame t's valid slots."""
    if schema.RRS_VALID not in labels:
        return [], []
    ee = labels[schema.EE_POSE][t].astype(np.float64)
    valid = np.flatnonzero(labels[schema.RRS_VALID][t] > 0.5)
    plans = labels[schema.RRS_PLAN][t].reshape(len(labels[schema.RRS_VALID][t]), -1, 3)
    plans_out = [np.vstack([ee[:3], plans[k]]) for k in valid]
    curves = []
    if meta is not None and meta.action_space.kind == "ee_delta":
        chunks = labels[schema.RRS_CHUNK][t].reshape(len(plans), chunk, -1)
        for k in valid:
            pos, _ = integrate_ee_delta(ee[:3], ee[3:], chunks[k], space=meta.action_space)
            curves.append(pos)
    return plans_out, curves


def write_recording(dataset: str | Path, episode: int, *, out: str | Path, overwrite: bool = False,
                    jpeg_quality: int | None = 90) -> ViewSummary:  # fmt: skip
    """Write episode ``episode`` of ``dataset`` as a rerun recording at ``out`` (``.rrd``).

    Args:
        dataset: A LeRobot dataset root (labels and ``meta/rain`` optional).
        episode: Episode index.
        out: The ``.rrd`` file to write (replaced only with ``overwrite``).
        overwrite: Replace an existing ``out``.
        jpeg_quality: JPEG quality of the logged camera images; ``None`` logs them raw.

    Raises:
        ConfigError: No such episode, or ``out`` exists without ``overwrite``.
    """
    rr = require("rerun")
    root = Path(dataset)
    out = check_output_path(out, overwrite=overwrite, inputs=[root], file=True)
    ds = LocalDataset.open(root, check=True)
    if not 0 <= episode < ds.total_episodes:
        raise ConfigError(f"episode {episode} is not in {root} (0..{ds.total_episodes - 1})")
    meta = read_rain_meta(root) if has_rain_meta(root) else None
    row = ds.episode(episode)
    a, b = int(row["dataset_from_index"]), int(row["dataset_to_index"])
    labels = ds.episode_columns(episode, [k for k in _LABELS if k in ds.features])
    views = [k[len(schema.IMAGE_PREFIX) :] for k in ds.camera_keys]
    seg_views = segmentation_views(ds.features)
    seg = {v: read_segmentation(root, v, start=a, stop=b) for v in seg_views}
    rgb = {v: episode_frames(ds, episode, v) for v in views}
    chunk = int((meta.label_params if meta else {}).get("H", schema.CHUNK_SIZE))
    summary = ViewSummary(dataset=str(root), episode=episode, out=str(out.absolute()), frames=b - a)
    logged: set[str] = set()

    def log(path: str, item: Any, *, static: bool = False) -> None:
        rec.log(path, item, static=static)
        logged.add(path)

    with atomic_output_file(out) as tmp:
        rec = rr.RecordingStream("rrs_view", recording_id=f"{root.name}-episode-{episode}")
        rec.save(tmp)
        log("/", _context(meta), static=True)
        log("world", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
        subtasks = {s.start: s for s in meta.episode_subtasks(episode)} if meta else {}
        for t in range(b - a):
            rec.set_time("frame", sequence=t)
            rec.set_time("time", duration=t / float(ds.fps))
            _log_frame(log, rr, labels, t, rgb, seg, meta, chunk, jpeg_quality)
            for key, path in _SCALARS.items():
                if key in labels:
                    log(path, rr.Scalars(np.asarray(labels[key][t], dtype=np.float64).reshape(-1)))
            if t in subtasks:
                s = subtasks[t]
                text = (f"subtask {s.index}: {s.action_type} {s.target} (frames {s.start}-"
                        f"{s.end}, interaction {s.interaction_frame})")  # fmt: skip
                log("subtasks", rr.TextLog(text))
        rec.disconnect()  # flushes the file sink
    summary.entities = sorted(logged)
    return summary


def _log_frame(log: Any, rr: Any, labels: dict[str, NDArray[Any]], t: int,
               rgb: dict[str, NDArray[np.uint8]], seg: dict[str, NDArray[np.uint8]],
               meta: RainMeta | None, chunk: int, jpeg_quality: int | None) -> None:  # fmt: skip
    """Images, masks and the 2-D / 3-D geometry of frame ``t``."""
    has_ee = schema.EE_POSE in labels
    ee = labels[schema.EE_POSE][t].astype(np.float64) if has_ee else None
    target = int(labels[schema.TARGET_ID][t]) if schema.TARGET_ID in labels else 0
    plan = [np.vstack([ee[:3], labels[schema.PLAN][t].reshape(-1, 3)])] if (
        ee is not None and schema.PLAN in labels) else []  # fmt: skip
    rrs_plans, curves = _label_sets(labels, t, meta, chunk) if ee is not None else ([], [])
    for view, frames in rgb.items():
        img = rr.Image(frames[t])
        log(f"cameras/{view}/rgb", img.compress(jpeg_quality) if jpeg_quality else img)
        if view in seg:
            ids = seg[view][t]
            log(f"cameras/{view}/segmentation", rr.SegmentationImage(ids))
            if schema.TARGET_ID in labels:
                mask = np.where(ids == target, ids, 0) if target > 0 else np.zeros_like(ids)
                log(f"cameras/{view}/target", rr.SegmentationImage(mask))
        calib = meta.cameras.get(view) if meta and ee is not None else None
        if calib is not None and ee is not None:
            log(f"cameras/{view}/plan", rr.LineStrips2D(_strips(plan, calib, ee)))
            log(f"cameras/{view}/rrs", rr.LineStrips2D(_strips(curves or rrs_plans, calib, ee)))
    if ee is not None:
        log("world/ee", rr.Points3D([ee[:3]]))
        log("world/plan", rr.LineStrips3D(plan))
        if schema.RRS_VALID in labels:
            log("world/rrs/plan", rr.LineStrips3D(rrs_plans))
            log("world/rrs/approach", rr.LineStrips3D(curves))
