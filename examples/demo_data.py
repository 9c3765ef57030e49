"""``rrs demo-data``: record scripted demonstrations of the tabletop into a LeRobot v3 dataset.

The arm is a :class:`examples.demo_rig.Rig`: the Franka Panda (default; EE-delta or
joint-absolute actions) or the SO-101 (joint-absolute actions as ``lerobot-record``
writes them).

Episode ``i`` is of family ``families[i % len(families)]``; its task and layout come from
``SeedSequence([seed, i, attempt])``, so the dataset depends only on the seed and a failed
attempt (judged by the simulator, discarded and counted) never shifts later episodes.
With ``joint_noise`` the demonstrator's executed joint targets carry DART's perturbation
(:mod:`examples.perturbation`) while the labels stay the clean plan: corrective data for
behaviour cloning. ``noisy_copies`` K records every layout once clean and K times
perturbed (episode ``i`` is copy ``i % (K + 1)`` of layout ``i // (K + 1)``).
Episodes are jobs (:mod:`examples.demo_jobs`) on the engine: ``workers`` local processes
or Ray tasks record them in parallel, and the one writer stores them in episode order,
so the dataset is the same bytes for any engine.
"""

from __future__ import annotations

import time
from collections import Counter
from contextlib import closing
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from tqdm import tqdm

from dataset_tools import schema
from dataset_tools.engine import Engine, run_ordered
from dataset_tools.lerobot_io import DatasetWriter, check_output_path
from dataset_tools.rain_meta import RAIN_DIR, RainMeta, Subtask, write_rain_meta
from examples import scene
from examples.demo_jobs import DemoJobs, demo_episode, lend
from examples.demo_rig import ACTION_SPACES, RIGS, Rig, get_rig
from examples.demonstrator import Episode
from examples.operator import operator_style
from examples.perturbation import JointNoise
from examples.sim import STATE_SPEC
from rrs.core.errors import ConfigError, choice_error

ROBOTS: tuple[str, ...] = tuple(RIGS)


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
        joint_noise: Standard deviation (rad) of the perturbation of the executed joint
            targets (0: none). Joint-absolute actions on the Panda only.
        noise_tau: Its correlation time (s).
        noisy_copies: Perturbed copies after each clean layout; 0 with ``joint_noise``
            perturbs every episode.
        engine: Where the episode jobs run.
        operator: How the leader's gripper is worked: ``"script"`` (open fully, one close)
            or ``"person"`` (part-way opening, a staged close with a pause, a small release
            opening, the empty gripper closed afterwards; :mod:`examples.operator`).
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
    joint_noise: float = 0.0
    noise_tau: float = 0.3
    noisy_copies: int = 0
    engine: Engine = field(default_factory=Engine)
    operator: str = "script"

    def __post_init__(self) -> None:
        if self.robot not in ROBOTS:
            raise choice_error("robot", self.robot, ROBOTS)
        operator_style(self.robot, self.operator)  # refuses an unknown operator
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
        noise = self.noise  # checks sigma and tau
        if self.noisy_copies < 0:
            raise ConfigError(f"noisy_copies={self.noisy_copies}: must be 0 or more")
        if self.noisy_copies and not noise.enabled:
            raise ConfigError("noisy_copies needs joint_noise > 0 (--joint-noise RAD)")
        if noise.enabled and (self.robot != "panda" or self.kind != "joint"):
            raise ConfigError("joint_noise perturbs the Panda's joint-absolute demonstrations "
                              "only (--robot panda --action-space joint): EE-delta labels "
                              "would not point back to the plan")  # fmt: skip

    @property
    def noise(self) -> JointNoise:
        """The perturbation of the executed joint targets."""
        return JointNoise(sigma=self.joint_noise, tau=self.noise_tau)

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
    perturbed: int = 0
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
            *([f"  perturbed        : {self.perturbed} episodes (DART joint noise)"]
              if self.perturbed else []),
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


def _meta(cameras: dict[str, Any], rig: Rig, episodes: list[Episode], cfg: DemoDataConfig,
          copies: list[tuple[int, bool]]) -> RainMeta:  # fmt: skip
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
        cameras={} if real else cameras,
        extra={
            "source": "simulation",
            **({} if real else {
                "segmentation_storage": "flat uint8 instance ids (H*W, row-major) in data/"}),
            "sim_state_spec": str(STATE_SPEC).split(".")[-1],
            "generator": {"seed": cfg.seed, "resolution": res,
                          "families": list(cfg.families or rig.families),
                          "robot": cfg.robot, "action_space": cfg.kind,
                          "like_recording": real, "joint_noise": cfg.joint_noise,
                          "noise_tau": cfg.noise_tau, "noisy_copies": cfg.noisy_copies},
            "episodes": [{"episode": i, "family": ep.task.family,
                          "instruction": ep.task.instruction, "layout": asdict(ep.layout),
                          "copy": copy, "joint_noise": cfg.joint_noise if noisy else 0.0}
                         for i, (ep, (copy, noisy)) in enumerate(zip(episodes, copies,
                                                                    strict=True))],  # fmt: skip
        },
        subtasks=[] if real else subtasks,
    )


def generate(cfg: DemoDataConfig) -> DemoDataSummary:
    """Record ``cfg.episodes`` successful demonstrations into ``cfg.out``."""
    out = check_output_path(cfg.out, overwrite=cfg.overwrite)
    t0 = time.perf_counter()
    rig = get_rig(cfg.robot)
    jobs = DemoJobs(robot=cfg.robot, resolution=cfg.resolution, kind=cfg.kind, seed=cfg.seed,
                    families=tuple(cfg.families or rig.families),
                    max_attempts=cfg.max_attempts, noise=cfg.noise,
                    noisy_copies=cfg.noisy_copies, operator=cfg.operator,
                    segmentation=not cfg.like_recording)  # fmt: skip
    discarded: Counter[str] = Counter()
    busy = render = 0.0
    with rig.new_sim() as sim:
        summary = DemoDataSummary(out=str(out), fps=sim.fps)
        in_process = cfg.engine.kind == "local" and cfg.engine.workers == 1
        demo = rig.new_demonstrator(sim, cfg.resolution, rig.action_space(cfg.kind),
                                    operator_style(cfg.robot, cfg.operator),
                                    jobs.segmentation) if (
            in_process) else None  # fmt: skip
        state_size, seg = len(sim.get_state()), not cfg.like_recording
        feats = features(rig, cfg.resolution, state_size, joint=cfg.kind == "joint")
        written: list[Episode] = []
        copies: list[tuple[int, bool]] = []
        cameras: dict[str, Any] = {}
        bar = tqdm(total=cfg.episodes, desc="demo episodes", unit="ep", disable=not cfg.progress)
        # Worker processes start recording now, while lerobot's writer is imported.
        recorded = run_ordered(demo_episode, range(cfg.episodes), jobs, engine=cfg.engine,
                               start=True)  # fmt: skip
        with closing(recorded), DatasetWriter(
            out, fps=sim.fps, features=feats, repo_id=f"rain/{out.name}",
            robot_type=rig.robot_type, overwrite=cfg.overwrite,
            id_maps=segmentation_features(rig, cfg.resolution) if seg else (),
        ) as writer, lend(jobs, sim, demo):  # fmt: skip
            for got in recorded:
                summary.attempts += got.attempts
                discarded.update(got.discarded)
                busy, render = busy + got.seconds, render + got.render_s
                tw = time.perf_counter()
                writer.add_episode(_frames(got.episode, rig.cameras, seg),
                                   got.episode.task.instruction)  # fmt: skip
                summary.seconds["write"] = summary.seconds.get("write", 0.0) + (
                    time.perf_counter() - tw)
                written.append(got.episode)
                copies.append((got.copy, got.perturbed))
                cameras = got.cameras  # as the simulator stood after the last episode
                bar.update(1)
            write_rain_meta(writer.root, _meta(cameras, rig, written, cfg, copies))
            scene.export_scene(writer.root / RAIN_DIR, rig.scene_spec())
        bar.close()
    summary.episodes = len(written)
    summary.frames = sum(len(ep.frames) for ep in written)
    summary.discarded = dict(discarded)
    summary.per_family = dict(Counter(ep.task.family for ep in written))
    summary.perturbed = sum(noisy for _, noisy in copies)
    summary.seconds["total"] = time.perf_counter() - t0
    summary.seconds["render"] = render  # summed over the workers
    summary.seconds["physics"] = busy - render
    return summary
