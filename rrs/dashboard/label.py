"""The Label page's session: a dataset's frames, seed boxes, tracked masks, the timeline.

A dataset opens through the annotator's own reader (:class:`annotators.source.SourceDataset`:
a folder that is not a LeRobot v3 dataset is refused with the reader's message). Each
episode's object names are the registry's targets for its task
(:meth:`annotators.registry.TaskRegistry.resolve`). Boxes are parsed by the reader
``rrs annotate`` uses (:func:`annotators.seeds.parse_seeds`) and saved as a ``boxes.yaml``
it reads as it is, beside a registry file with the same boxes; the dataset itself is
never written. Tracking runs the built-in OpenCV tracker (:mod:`annotators.masks_opencv`)
from every box of an episode's camera; the timeline is the dataset's subtask table
(``meta/rain``) when it has one.
"""

from __future__ import annotations

import threading
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from numpy.typing import NDArray

from annotators.frames import episode_frames
from annotators.registry import PRESETS, load_registry
from annotators.seeds import BoxSeed, parse_seeds
from annotators.source import SourceDataset
from dataset_tools.output_paths import atomic_write_text
from rrs.core.errors import ConfigError
from rrs.core.yaml_file import read_yaml
from rrs.dashboard.overlay import compose, jpeg


class LabelSession:
    """One open dataset and its boxes (HTTP handlers call it from worker threads)."""

    def __init__(self) -> None:
        self.src: SourceDataset | None = None
        self.registry_spec = "tabletop"
        self.boxes: list[BoxSeed] = []
        self.masks: dict[tuple[int, str, str], NDArray[np.bool_]] = {}
        self._frames: dict[tuple[int, str], NDArray[np.uint8]] = {}
        self._lock = threading.Lock()

    def open(self, path: str, registry: str = "tabletop") -> dict[str, Any]:
        """Open ``path`` (a LeRobot v3 dataset) with ``registry``'s names."""
        reg = load_registry(registry)  # raises naming the presets
        src = SourceDataset(path)  # raises: not a dataset, a feature missing, ...
        with self._lock:
            self.src, self.registry_spec, self._registry = src, registry, reg
            self.boxes = [b for b in reg.boxes]
            self.masks, self._frames = {}, {}
        return self.info()

    def _need(self) -> SourceDataset:
        if self.src is None:
            raise ConfigError("no dataset is open: open one first (a LeRobot v3 directory)")
        return self.src

    def names(self, episode: int) -> list[str]:
        """Object names of ``episode``: its task's targets and held objects, per registry."""
        span = self._span(episode)
        rules = self._registry.resolve(span.task, episode=episode)
        out: list[str] = []
        for r in rules:
            for n in (r.target, r.held_object):
                if n and n not in out:
                    out.append(n)
        return out

    def _span(self, episode: int) -> Any:
        src = self._need()
        for span in src.episodes:
            if span.index == episode:
                return span
        raise ConfigError(f"episode {episode}: the dataset has episodes "
                          f"{[s.index for s in src.episodes]}")  # fmt: skip

    def info(self) -> dict[str, Any]:
        """Episodes (index, task, length, names), cameras and image sizes, the boxes."""
        src = self._need()
        eps = [{"index": s.index, "task": s.task, "length": s.length, "names": self.names(s.index)}
               for s in src.episodes]  # fmt: skip
        sizes = {v: list(src.image_size(v)) for v in src.views}
        return {"root": str(src.root), "episodes": eps, "views": list(src.views),
                "sizes": sizes, "boxes": self.box_rows(),
                "registry": self.registry_spec}  # fmt: skip

    def frames(self, episode: int, view: str) -> NDArray[np.uint8]:
        """Decoded frames (T, H, W, 3) of one episode's camera (cached)."""
        src = self._need()
        if view not in src.views:
            raise ConfigError(f"camera {view!r}: the dataset's cameras are {list(src.views)}")
        self._span(episode)
        key = (episode, view)
        if key not in self._frames:
            self._frames[key] = episode_frames(src.dataset, episode, view)
        return self._frames[key]

    def frame_jpeg(self, episode: int, view: str, frame: int) -> bytes:
        """One frame, enlarged, the tracked masks of its episode and camera tinted."""
        frames = self.frames(episode, view)
        if not 0 <= frame < len(frames):
            raise ConfigError(f"frame {frame}: episode {episode} has frames 0..{len(frames) - 1}")
        masks = [m[frame] for (e, v, _), m in self.masks.items() if e == episode and v == view]
        union = np.any(masks, axis=0) if masks else None
        return jpeg(compose(frames[frame], union))

    def box_rows(self) -> list[dict[str, Any]]:
        """The boxes as ``boxes.yaml`` rows."""
        return [{"episode": b.episode, "view": b.view, "frame": b.frame, "object": b.object,
                 "box": list(b.box)} for b in self.boxes]  # fmt: skip

    def set_boxes(self, rows: Any) -> list[dict[str, Any]]:
        """Replace the boxes (rows as in ``boxes.yaml``; checked as annotate checks them)."""
        src = self._need()
        seeds = parse_seeds(rows, where="the Label page's boxes")
        for s in seeds:
            if s.view not in src.views:
                raise ConfigError(f"box of {s.object!r}: camera {s.view!r} is not one of "
                                  f"{list(src.views)}")  # fmt: skip
            h, w = src.image_size(s.view)
            s.check_inside(h, w, where="the Label page")
            names = self.names(s.episode)
            if names and s.object not in names:
                raise ConfigError(f"box object {s.object!r}: episode {s.episode}'s registry "
                                  f"names are {names}")  # fmt: skip
        self.boxes = list(seeds)
        return self.box_rows()

    def save(self, out: str) -> dict[str, str]:
        """Write ``<out>/boxes.yaml`` and ``<out>/registry.yaml`` (the registry with the
        boxes), each atomically; ``out`` must not lie inside the dataset, nor hold the
        registry file the page read."""
        src = self._need()
        d = Path(out).expanduser().resolve()
        if d == src.root.resolve() or src.root.resolve() in d.parents:
            raise ConfigError(f"save folder {d} is inside the dataset {src.root}: the dataset "
                              "is an input and is not written; pick another folder")  # fmt: skip
        if not self.boxes:
            raise ConfigError("no boxes to save: draw a box on an image first")
        spec = self.registry_spec
        boxes, registry = d / "boxes.yaml", d / "registry.yaml"
        if spec not in PRESETS and Path(spec).expanduser().resolve() in (boxes, registry):
            raise ConfigError(f"save folder {d} holds the registry file {spec} this page read; "
                              "it is an input and is not written; pick another folder")  # fmt: skip
        rows = self.box_rows()
        reg = dict(PRESETS[spec]) if spec in PRESETS else dict(read_yaml(spec))
        reg["boxes"] = rows
        d.mkdir(parents=True, exist_ok=True)
        atomic_write_text(boxes, yaml.safe_dump({"boxes": rows}, sort_keys=False))
        atomic_write_text(registry, yaml.safe_dump(reg, sort_keys=False))
        return {"boxes": str(boxes), "registry": str(registry)}

    def track(self, episode: int, view: str) -> dict[str, Any]:
        """Track every box of ``episode``'s ``view``; frames found per object."""
        from annotators.masks_opencv import OpenCVTracker

        seeds = [b for b in self.boxes if b.episode == episode and b.view == view]
        if not seeds:
            raise ConfigError(f"no box in episode {episode}'s {view} camera: draw one first")
        frames = self.frames(episode, view)
        found: dict[str, int] = {}
        for s in seeds:
            m = OpenCVTracker().track(frames, seed_frame=s.frame, box=s.box)
            self.masks[(episode, view, s.object)] = m
            found[s.object] = int(m.reshape(len(m), -1).any(axis=1).sum())
        return {"frames": len(frames), "found": found}

    def timeline(self, episode: int) -> list[dict[str, Any]]:
        """The episode's subtasks (``meta/rain``), or an empty list when it has none."""
        from dataset_tools.rain_meta import read_rain_meta

        src = self._need()
        self._span(episode)
        if not (src.root / "meta" / "rain" / "info.json").is_file():
            return []
        rows = read_rain_meta(src.root).episode_subtasks(episode)
        return [{"index": s.index, "action_type": s.action_type, "target": s.target,
                 "start": s.start, "end": s.end, "interaction": s.interaction_frame}
                for s in rows]  # fmt: skip
