"""``rrs propose-boxes``: the seed-box file, proposed by a detector for the user to check.

For every chosen episode and camera, the frame ``frame`` is decoded and the detector
(:mod:`annotators.box_proposals`) is asked for every object the episode's registry subtasks
name (targets and held objects). The result is the ``boxes:`` file of
:mod:`annotators.seeds`, written atomically, with a header that says where it came from.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from annotators.box_proposals import load_detector, phrase_of
from annotators.frames import episode_frames
from annotators.registry import load_registry
from annotators.seeds import BoxSeed, load_seeds
from dataset_tools.local_dataset import LocalDataset
from dataset_tools.output_paths import atomic_write_text, check_no_overlap
from rrs.core._optional import require
from rrs.core.errors import ConfigError


@dataclass(frozen=True)
class ProposeConfig:
    """Options of ``rrs propose-boxes``.

    Attributes:
        dataset: The LeRobot dataset whose frames are read (never modified).
        registry: Task registry file or preset name: which objects each episode needs.
        out: The seed-box file to write (YAML).
        detector: ``"owlv2"`` or ``"module:attr"`` of a plug-in detector.
        detector_path: Local checkpoint directory of the detector (OWLv2).
        views: Cameras to propose boxes in (empty: every camera of the dataset).
        episodes: Episodes to propose boxes for (empty: every episode).
        frame: Episode-local frame the boxes are for.
        threshold: Lowest detector score kept; objects under it are listed, not written.
        device: Torch device of the detector.
        overwrite: Replace an existing ``out``.
    """

    dataset: Path
    registry: str
    out: Path
    detector: str = "owlv2"
    detector_path: str | None = None
    views: tuple[str, ...] = ()
    episodes: tuple[int, ...] = ()
    frame: int = 0
    threshold: float = 0.1
    device: str = "cpu"
    overwrite: bool = False

    def __post_init__(self) -> None:
        if self.frame < 0 or not 0.0 <= self.threshold <= 1.0:
            raise ConfigError(f"frame={self.frame} must be >= 0 and threshold="
                              f"{self.threshold} in [0, 1]")  # fmt: skip


@dataclass
class ProposeSummary:
    """What ``rrs propose-boxes`` wrote."""

    out: str
    boxes: int = 0
    missing: list[str] = field(default_factory=list)
    seconds: float = 0.0

    def to_text(self) -> str:
        """A one-screen summary."""
        lines = [f"rrs propose-boxes: {self.boxes} box(es) -> {self.out} ({self.seconds:.1f} s)"]
        if self.missing:
            lines.append("  under the threshold, not written (draw them): "
                         + ", ".join(self.missing))
        lines.append("  check the boxes before `rrs annotate --boxes` (they are proposals)")
        return "\n".join(lines)


def _targets(rules: Any) -> list[str]:
    names = [r.target for r in rules] + [r.held_object or "" for r in rules]
    return list(dict.fromkeys(n for n in names if n))


def propose_boxes(cfg: ProposeConfig) -> ProposeSummary:
    """Propose and write the seed boxes (see the module docstring).

    Raises:
        ConfigError: ``out`` exists (without ``overwrite``) or overlaps the dataset, an
            unknown view or episode, or a detector that cannot be loaded.
        DatasetError: An episode's task matches no registry task.
    """
    t0 = time.perf_counter()
    out = Path(cfg.out)
    check_no_overlap(out, [cfg.dataset])
    if out.exists() and not cfg.overwrite:
        raise ConfigError(f"--out {out} exists; pass --overwrite to replace it")
    registry = load_registry(cfg.registry)
    ds = LocalDataset.open(cfg.dataset, check=True)
    cams = [k.split(".", 2)[2] for k in ds.video_keys]
    if not cams:
        raise ConfigError(f"{cfg.dataset} has no video camera (observation.images.<view>)")
    views = list(cfg.views) or cams
    bad = [v for v in views if v not in cams]
    if bad:
        raise ConfigError(f"views {bad} are not cameras of {cfg.dataset}; it has {cams}")
    eps = list(cfg.episodes) or list(range(ds.total_episodes))
    if [e for e in eps if not 0 <= e < ds.total_episodes]:
        raise ConfigError(f"episodes {eps}: {cfg.dataset} has {ds.total_episodes}")
    detector = load_detector(cfg.detector, path=cfg.detector_path, device=cfg.device)
    rows, summary = [], ProposeSummary(out=str(out.absolute()))
    for e in eps:
        task = ds.episode(e)["tasks"][0]
        names = _targets(registry.resolve(str(task), episode=e))
        for view in views:
            image = episode_frames(ds, e, view, stop=cfg.frame + 1)[cfg.frame]
            for name, det in zip(names, detector.detect(image, [phrase_of(n) for n in names]),
                                 strict=True):  # fmt: skip
                if det.score < cfg.threshold:
                    summary.missing.append(f"episode {e} {view} {name} ({det.score:.2f})")
                    continue
                rows.append({"episode": e, "view": view, "frame": cfg.frame, "object": name,
                             "box": list(det.box)})  # fmt: skip
    yaml = require("yaml")
    header = (f"# seed boxes proposed by {cfg.detector} ({cfg.detector_path or 'plug-in'}), "
              f"score >= {cfg.threshold}, from {cfg.dataset}\n# check them, then: rrs annotate "
              f"{cfg.dataset} --boxes {out.name} ...\n")  # fmt: skip
    body = yaml.safe_dump({"boxes": rows}, sort_keys=False, default_flow_style=None)
    atomic_write_text(out, header + body)
    seeds: tuple[BoxSeed, ...] = load_seeds(out)  # what rrs annotate will read
    summary.boxes = len(seeds)
    summary.seconds = time.perf_counter() - t0
    return summary
