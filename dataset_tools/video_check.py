"""The cheap video check of :mod:`dataset_tools.integrity`: container metadata plus the
last frame, with PyAV (no full decode).

For each video file the episode table refers to: the stream's frame rate matches
``meta/info.json``, the container holds at least the frames the episodes need (the
largest ``to_timestamp`` x fps), and the frame the last episode ends on decodes. A file
truncated after its header passes the first two and fails the third.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from dataset_tools.lerobot_info import LeRobotInfo
from dataset_tools.problems import Problem
from rrs.core._optional import require

_FPS_TOL = 1e-3


def _expected_frames(eps: list[dict[str, Any]], key: str, fps: float) -> dict[tuple[int, int], int]:
    need: dict[tuple[int, int], int] = {}
    for r in eps:
        f = (int(r[f"videos/{key}/chunk_index"]), int(r[f"videos/{key}/file_index"]))
        need[f] = max(need.get(f, 0), int(round(float(r[f"videos/{key}/to_timestamp"]) * fps)))
    return need


def _last_frame_time(container: Any, stream: Any, t_last: float) -> float | None:
    """Seek to ``t_last`` (s) and decode to the end; the time of the last frame decoded."""
    container.seek(int(t_last / float(stream.time_base)), stream=stream, backward=True)
    last = None
    for frame in container.decode(stream):
        if frame.pts is not None:
            last = float(frame.pts * stream.time_base)
    return last


def check_video(path: Path, rel: str, fps: float, frames: int) -> list[Problem]:
    """One file: its frame rate and that its frame ``frames - 1`` decodes."""
    av = require("av")
    try:
        with av.open(str(path)) as container:
            if not container.streams.video:
                return [Problem("videos", f"{rel}: no video stream")]
            stream = container.streams.video[0]
            rate = float(stream.average_rate or stream.guessed_rate or 0)
            if abs(rate - fps) > _FPS_TOL:
                return [
                    Problem(
                        "videos",
                        f"{rel}: the video runs at {rate:g} fps, meta/info.json says {fps:g}",
                    )
                ]
            count = int(stream.frames or 0)
            if count and count < frames:
                return [
                    Problem("videos", f"{rel}: {count} frames, the episode table needs {frames}")
                ]
            t_last = (frames - 1) / fps
            last = _last_frame_time(container, stream, t_last)
    except (av.error.FFmpegError, OSError, ValueError) as exc:
        return [Problem("videos", f"{rel}: cannot decode ({exc})")]
    if last is None or last < t_last - 0.5 / fps:
        got = "no frame" if last is None else f"frames up to {last:.3f} s"
        return [
            Problem(
                "videos",
                f"{rel}: decodes to {got}; the episode table needs frame "
                f"{frames - 1} at {t_last:.3f} s (truncated video?)",
            )
        ]
    return []


def check_videos(root: Path, info: LeRobotInfo, eps: list[dict[str, Any]]) -> list[Problem]:
    """Every video file of every camera (see the module docstring)."""
    fps, out = info.fps, []
    for key in info.video_keys:
        declared = info.features[key].info.get("video.fps")
        if declared is not None and abs(float(declared) - fps) > _FPS_TOL:
            out.append(
                Problem(
                    "videos",
                    f"meta/info.json: {key} says video.fps {declared}, the dataset fps is {fps:g}",
                )
            )
        for (chunk, file), frames in sorted(_expected_frames(eps, key, fps).items()):
            rel = info.video_file(key, chunk, file)
            if frames > 0:
                out += check_video(root / rel, rel, fps, frames)
    return out
