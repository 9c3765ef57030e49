"""``rrs demo-data``: record scripted demonstrations of the tabletop into a LeRobot v3 dataset.

The arm is a :class:`examples.demo_rig.Rig`: the Franka Panda (default; EE-delta or
joint-absolute actions) or the SO-101 (joint-absolute actions as ``lerobot-record``
writes them).

Episode ``i`` is of family ``families[i % len(families)]``; its task and layout come from
``SeedSequence([seed, i, attempt])``, so the dataset depends only on the seed and a failed
attempt (judged by the simulator, discarded and counted) never shifts later episodes.
"""

from __future__ import annotations

import time
from collections import Counter
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from tqdm import tqdm

from dataset_tools import schema
from dataset_tools.lerobot_io import DatasetWriter, check_output_path
from dataset_tools.rain_meta import RAIN_DIR, RainMeta, Subtask, write_rain_meta
from examples import scene
from examples.cameras import camera_calibration
from examples.demo_rig import RIGS, Rig, get_rig
from examples.demonstrator import DemoStatus, Episode
from examples.sim import STATE_SPEC
from examples.tasks import make_task
from rrs.errors import ConfigError, RainError, choice_error

ROBOTS: tuple[str, ...] = tuple(RIGS)
ACTION_SPACES: tuple[str, ...] = ("ee_delta", "joint")


@dataclass(frozen=True)
class DemoDataConfig:
    """Options of ``rrs demo-data``.

    Attributes:
        out: Destination directory of the dataset.
        episodes: Number of successful episodes to write.
        seed: Seed of every task and layout draw.
        resolution: Square image size, pixels.
        families: Task families, used round-robin (empty: every family of the robot's scene).
        max_attempts: Attempts per episode before giving up.
        overwrite: Replace an existing ``out``.
        progress: Show a progress bar.
        robot: The arm (:data:`ROBOTS`).
        action_space: ``"ee_delta"`` (LIBERO convention) or ``"joint"`` (joint-absolute
            targets; state and action both named after the robot preset's joint and gripper
            features); ``None``: the robot's default (Panda EE-delta, SO-101 joint).
        like_recording: Write what a real recording has: no simulator segmentation, no
            subtask table, objects or cameras in ``meta/rain``; ``label.sim_state``, the
            scene and the action space stay so that physics replay works.
    """

    out: Path
    episodes: int = 10
    seed: int = 0
    resolution: int = 128
    families: tuple[str, ...] = ()
    max_attempts: int = 5
    overwrite: bool = False
    progress: bool = True
    robot: str = "panda"
    action_space: str | None = None
    like_recording: bool = False

    def __post_init__(self) -> None:
        if self.robot not in ROBOTS:
            raise choice_error("robot", self.robot, ROBOTS)
        if self.action_space is not None and self.action_space not in ACTION_SPACES:
            raise choice_error("action_space", self.action_space, ACTION_SPACES)
        if self.episodes < 1:
            raise ConfigError(f"episodes={self.episodes}: must be at least 1")
        if not 16 <= self.resolution <= 640:
            raise ConfigError(f"resolution={self.resolution}: must be in 16..640 pixels")
        if self.max_attempts < 1:
            raise ConfigError(f"max_attempts={self.max_attempts}: must be at least 1")
        rig = get_rig(self.robot)
        for fam in self.families:
            if fam not in rig.families:
                raise choice_error(f"family (--robot {self.robot})", fam, rig.families)
        rig.action_space(self.kind)  # refuses EE-delta for a joint-only arm

    @property
    def kind(self) -> str:
        """The recorded action space: ``"ee_delta"`` or ``"joint"``."""
        if self.action_space is not None:
            return self.action_space
        return "ee_delta" if get_rig(self.robot).ee_delta else "joint"


@dataclass
class DemoDataSummary:
    """What ``rrs demo-data`` did."""

    out: str
    fps: int = 20
    episodes: int = 0
    frames: int = 0
    attempts: int = 0
    discarded: dict[str, int] = field(default_factory=dict)
    per_family: dict[str, int] = field(default_factory=dict)
    seconds: dict[str, float] = field(default_factory=dict)

    def to_text(self) -> str:
        """A one-screen human summary."""
        sec = self.seconds
        lines = [
            f"demo dataset: {self.out}",
            f"  episodes written : {self.episodes} ({self.frames} frames at {self.fps} Hz)",
            f"  attempts         : {self.attempts} ({self.attempts - self.episodes} discarded"
            + (f": {self.discarded}" if self.discarded else "") + ")",
            f"  per family       : {self.per_family}",
            f"  time             : {sec.get('total', 0):.1f} s (physics+planning "
            f"{sec.get('physics', 0):.1f} s, rendering {sec.get('render', 0):.1f} s, "
            f"writing {sec.get('write', 0):.1f} s)",
        ]
        return "\n".join(lines)


def features(rig: Rig, resolution: int, state_size: int, *,
             joint: bool = False) -> dict[str, dict[str, Any]]:  # fmt: skip
    """The demo dataset's lerobot features (joint-absolute actions when ``joint``).

    Joint-absolute state and action are both named :attr:`Rig.joint_names` (for the
    SO-101 exactly what ``lerobot-record`` writes: ``shoulder_pan.pos`` ... ``gripper.pos``).
    Segmentation maps are :func:`segmentation_features`, given to the writer separately.
    """
    img = {"shape": (resolution, resolution, 3), "names": ["height", "width", "channels"]}
    feats: dict[str, dict[str, Any]] = {}
    for cam in rig.cameras:
        feats[f"observation.images.{cam}"] = {"dtype": "video", **img}
    names = rig.joint_names
    feats["observation.state"] = {"dtype": "float32", "shape": (len(names),), "names": names}
    feats["action"] = (
        {"dtype": "float32", "shape": (len(names),), "names": list(names)} if joint else
        {"dtype": "float32", "shape": (7,),
         "names": ["dx", "dy", "dz", "drx", "dry", "drz", "gripper"]}
    )  # fmt: skip
    feats["label.sim_state"] = {"dtype": "float64", "shape": (state_size,), "names": None}
    return feats


def segmentation_features(rig: Rig, resolution: int) -> tuple[schema.LabelFeature, ...]:
    """``label.segmentation.<camera>`` of every camera: flat uint8 instance ids."""
    return tuple(schema.segmentation_feature(c, resolution, resolution) for c in rig.cameras)


def _frames(ep: Episode, cameras: tuple[str, ...], segmentation: bool) -> list[dict[str, Any]]:
    rows = []
    for f, action in zip(ep.frames, ep.actions, strict=True):
        row: dict[str, Any] = {"observation.state": f.state, "action": action,
                               "label.sim_state": f.sim_state}  # fmt: skip
        for cam in cameras:
            row[f"observation.images.{cam}"] = f.rgb[cam]
            if segmentation:
                row[f"label.segmentation.{cam}"] = f.instances[cam]  # (H, W) uint8 ids
        rows.append(row)
    return rows


def _meta(sim: Any, rig: Rig, episodes: list[Episode], cfg: DemoDataConfig) -> RainMeta:
    subtasks = [
        Subtask(episode=i, index=j, start=s.start, end=s.end,
                interaction_frame=s.interaction_frame, action_type=s.spec.action_type,
                target=s.spec.target, target_id=scene.INSTANCE_IDS[s.spec.target],
                held_object=s.held_object)  # fmt: skip
        for i, ep in enumerate(episodes)
        for j, s in enumerate(ep.subtasks)
    ]
    res, real = cfg.resolution, cfg.like_recording
    return RainMeta(
        objects={} if real else {v: k for k, v in scene.INSTANCE_IDS.items()},
        action_space=rig.action_space(cfg.kind),
        robot=rig.robot.to_dict(),
        shapes={} if real else schema.logical_shapes(segmentation_features(rig, res)),
        cameras={} if real else camera_calibration(sim, res, rig.cameras, rig.ee_body),
        extra={
            "source": "simulation",
            **({} if real else {
                "segmentation_storage": "flat uint8 instance ids (H*W, row-major) in data/"}),
            "sim_state_spec": str(STATE_SPEC).split(".")[-1],
            "generator": {"seed": cfg.seed, "resolution": res,
                          "families": list(cfg.families or rig.families),
                          "robot": cfg.robot, "action_space": cfg.kind,
                          "like_recording": real},
            "episodes": [{"episode": i, "family": ep.task.family,
                          "instruction": ep.task.instruction, "layout": asdict(ep.layout)}
                         for i, ep in enumerate(episodes)],  # fmt: skip
        },
        subtasks=[] if real else subtasks,
    )


def generate(cfg: DemoDataConfig) -> DemoDataSummary:
    """Record ``cfg.episodes`` successful demonstrations into ``cfg.out``."""
    out = check_output_path(cfg.out, overwrite=cfg.overwrite)
    t0 = time.perf_counter()
    rig = get_rig(cfg.robot)
    families = cfg.families or rig.families
    discarded: Counter[str] = Counter()
    with rig.new_sim() as sim:
        summary = DemoDataSummary(out=str(out), fps=sim.fps)
        demo = rig.new_demonstrator(sim, cfg.resolution, rig.action_space(cfg.kind))
        state_size, seg = len(sim.get_state()), not cfg.like_recording
        feats = features(rig, cfg.resolution, state_size, joint=cfg.kind == "joint")
        written: list[Episode] = []
        bar = tqdm(total=cfg.episodes, desc="demo episodes", unit="ep", disable=not cfg.progress)
        with DatasetWriter(out, fps=sim.fps, features=feats,
                           repo_id=f"rain/{out.name}", robot_type=rig.robot_type,
                           overwrite=cfg.overwrite,
                           id_maps=segmentation_features(rig, cfg.resolution) if seg else (),
                           ) as writer:  # fmt: skip
            for i in range(cfg.episodes):
                fam = families[i % len(families)]
                for attempt in range(cfg.max_attempts):
                    rng = np.random.default_rng(np.random.SeedSequence([cfg.seed, i, attempt]))
                    task, layout = make_task(fam, rng), rig.sample_layout(rng)
                    ep = demo.run(task, layout)
                    summary.attempts += 1
                    if ep.status is DemoStatus.SUCCESS:
                        break
                    discarded[ep.status.value] += 1
                else:
                    raise RainError(f"episode {i} ({fam}): {cfg.max_attempts} attempts failed; "
                                    f"last: {ep.reason}")  # fmt: skip
                tw = time.perf_counter()
                writer.add_episode(_frames(ep, rig.cameras, seg), task.instruction)
                summary.seconds["write"] = summary.seconds.get("write", 0.0) + (
                    time.perf_counter() - tw)
                written.append(ep)
                bar.update(1)
            write_rain_meta(writer.root, _meta(sim, rig, written, cfg))
            scene.export_scene(writer.root / RAIN_DIR, rig.scene_spec())
        bar.close()
        summary.seconds["render"] = demo.render_seconds
    summary.episodes = len(written)
    summary.frames = sum(len(ep.frames) for ep in written)
    summary.discarded = dict(discarded)
    summary.per_family = dict(Counter(ep.task.family for ep in written))
    summary.seconds["total"] = time.perf_counter() - t0
    summary.seconds["physics"] = (summary.seconds["total"] - summary.seconds["render"]
                                  - summary.seconds.get("write", 0.0))  # fmt: skip
    return summary
