"""``rrs annotate``: a LeRobot dataset -> a labelled RAIN dataset (docs/method.md).

Per episode: EE poses (:mod:`annotators.ee_pose`), gripper events and arm holds, subtasks
and hand state (:mod:`annotators.subtasks`, named by the task registry when one is given),
progress, plan and action-chunk labels (:mod:`annotators.labels`). Target masks for
cameras without simulator segmentation are tracked from seed boxes before the episodes
(:mod:`annotators.mask_stage`); a camera on the hand whose pose is known is masked from 3-D
with each episode's labels (:mod:`annotators.propagation_stage`). DST is written
(:mod:`dataset_tools.label_output`). Where SRC carries a subtask table, the segmented boundaries are
compared with it (:func:`annotators.report.compare_subtasks`).

Example::

    summary = annotate(AnnotateConfig(src=Path("demo"), out=Path("demo_labelled"),
                                      registry="tabletop"))
"""

from __future__ import annotations

import dataclasses
import time
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from tqdm import tqdm

from annotators.action_space import detect_action_space
from annotators.ee_pose import EEPoser, EESource, dataset_robot
from annotators.episode_job import AnnotateShared, EpisodeJob, annotate_episode
from annotators.frames import episode_frames
from annotators.gripper import GripperConfig
from annotators.gripper_range import GripperRange, observed_range
from annotators.labels import LabelParams
from annotators.mask_propagation import PropagationConfig
from annotators.mask_stage import (
    MaskMode,
    MaskResult,
    ViewMasks,
    build_masks,
    check_seeds,
    mask_confidence_meta,
    moving_views,
    naming_view,
    trust_text,
)
from annotators.masks import load_tracker
from annotators.motion import MotionConfig
from annotators.propagation_stage import (
    PropagatedView,
    PropagationPlan,
    plan_propagation,
    propagate_view,
)
from annotators.registry import TaskRegistry, load_registry
from annotators.report import AnnotateSummary, compare_subtasks
from annotators.seeds import BoxSeed, load_seeds
from annotators.signals import gripper_source
from annotators.source import EpisodeSpan, SourceDataset
from dataset_tools import schema
from dataset_tools.calibration import Calibration, load_calibration
from dataset_tools.engine import Engine, run_ordered
from dataset_tools.label_output import labelled_output
from dataset_tools.lerobot_io import check_output_path
from dataset_tools.rain_meta import (
    RainMeta,
    Subtask,
    has_rain_meta,
    read_rain_meta,
    write_rain_meta,
)
from rrs.core.errors import ConfigError, choice_error
from rrs.core.robots import RobotSpec

SUBTASK_SOURCES = ("auto", "events", "meta")


@dataclass(frozen=True)
class AnnotateConfig:
    """Options of ``rrs annotate``.

    Attributes:
        src: Source dataset root (never modified).
        out: Destination root.
        registry: Task registry file or preset name (:data:`annotators.registry.PRESETS`).
        boxes: File of mask seed boxes (added to the registry's).
        robot: The robot (``None``: ``meta/rain`` robot entry, else lerobot's ``robot_type``).
        action_space: ``"ee_delta"`` / ``"joint_absolute"``, or ``None``: recorded in
            ``meta/rain`` or detected from the ``action`` names
            (:func:`annotators.action_space.detect_action_space`).
        ee: Where EE poses come from.
        labels: Label sizes, alpha and completion window.
        gripper: Gripper-event thresholds.
        observe_gripper_range: Read the gripper's open..closed range from the follower's
            plateaus (:func:`annotators.gripper_range.observed_range`); False: the robot's.
        motion: Arm-hold thresholds.
        subtask_source: ``"events"`` (segment), ``"meta"`` (use SRC's subtask table) or
            ``"auto"``: the table when SRC records one with named targets and no registry
            is given (:func:`recorded_table`), else the events.
        mask_mode: See :class:`MaskMode`.
        mask_tracker: ``"opencv"``, ``"sam2"`` or ``"module:attr"`` of a plug-in tracker.
        sam2_path: Local SAM 2 checkpoint directory (``mask_tracker="sam2"``).
        naming_view: Tracked camera whose masks name unnamed targets (default: the one
            with the most seed boxes; use a fixed camera, not the wrist).
        cameras: Camera calibration file (:mod:`dataset_tools.calibration`), over
            ``meta/rain``'s cameras: a camera on the hand with a known pose is masked
            from 3-D (:mod:`annotators.mask_propagation`).
        propagation: How projected objects become masks in such a camera.
        overwrite: Replace an existing ``out``.
        progress: Show progress bars.
        engine: Where the episodes run (:class:`dataset_tools.engine.Engine`).
    """

    src: Path
    out: Path
    registry: str | None = None
    boxes: str | None = None
    robot: RobotSpec | None = None
    action_space: str | None = None
    ee: EESource = field(default_factory=EESource)
    labels: LabelParams = field(default_factory=LabelParams)
    gripper: GripperConfig = field(default_factory=GripperConfig)
    observe_gripper_range: bool = True
    motion: MotionConfig = field(default_factory=MotionConfig)
    subtask_source: str = "auto"
    mask_mode: MaskMode = MaskMode.AUTO
    mask_tracker: str = "opencv"
    sam2_path: str | None = None
    naming_view: str | None = None
    cameras: str | None = None
    propagation: PropagationConfig = field(default_factory=PropagationConfig)
    overwrite: bool = False
    progress: bool = True
    engine: Engine = field(default_factory=Engine)

    def __post_init__(self) -> None:
        if self.subtask_source not in SUBTASK_SOURCES:
            raise choice_error("subtask_source", self.subtask_source, SUBTASK_SOURCES)
        if Path(self.src).absolute() == Path(self.out).absolute():
            raise ConfigError(f"--out {self.out} is the source dataset; SRC is never modified")

    def inputs(self) -> list[Path]:
        """Every file and folder the run reads (the output must not overlap them)."""
        given = (self.registry, self.boxes, self.cameras)
        files = [Path(p) for p in given if p and Path(p).exists()]
        return [Path(self.src), *files]


def recorded_table(meta: RainMeta) -> bool:
    """Whether ``meta`` records a subtask table with named targets (``meta/rain/subtasks.json``,
    e.g. the demo generator's ground truth)."""
    rows = meta.subtasks
    return bool(rows) and all(r.target and r.target_id > 0 for r in rows)


def subtask_source(cfg: AnnotateConfig, meta: RainMeta) -> str:
    """``cfg.subtask_source`` with ``"auto"`` resolved: a recorded table names the targets
    unless a registry does; without either the targets of gripper events are unnamed."""
    if cfg.subtask_source != "auto":
        return cfg.subtask_source
    return "meta" if cfg.registry is None and recorded_table(meta) else "events"


class _Objects:
    """Object name -> id: fixed by meta/rain, or assigned in order of appearance."""

    def __init__(self, meta: RainMeta) -> None:
        self.ids = {name: oid for oid, name in sorted(meta.objects.items())}
        self.fixed = bool(self.ids)

    def add(self, names: list[str]) -> None:
        for name in names:
            if name and not self.fixed and name not in self.ids:
                self.ids[name] = max(self.ids.values(), default=0) + 1


def _assign_objects(objects: _Objects, registry: TaskRegistry | None,
                    spans: list[EpisodeSpan]) -> None:  # fmt: skip
    """Ids for every object the registry's rules name, in episode order (before the jobs)."""
    if registry is None:
        return  # rules from gripper events name no object
    for span in spans:
        rules = registry.resolve(span.task, episode=span.index)
        objects.add([n for r in rules for n in (r.target, r.held_object or "")])


def _propagation_plans(cfg: AnnotateConfig, src: SourceDataset, masks: MaskResult,
                       naming: ViewMasks | None, cameras: dict[str, dict[str, Any]],
                       moving: set[str], seeds: tuple[BoxSeed, ...], robot: RobotSpec | None,
                       table_z: float | None) -> list[PropagationPlan]:  # fmt: skip
    """Plans for the cameras on the hand (``moving``) the mask stage left without masks
    (their status says why when there is none)."""
    if not masks.tracked:
        return []
    left = [v for v in src.views
            if v in moving and v not in masks.tracked and not src.has_segmentation(v)]  # fmt: skip
    fixed = [naming.view] if naming is not None else []
    fixed += [v for v in masks.tracked if v not in fixed]
    plans, why = plan_propagation(left, cameras, fixed, list(seeds),
                                  ee_frame=robot.ee_frame if robot is not None else None,
                                  table_z=table_z)  # fmt: skip
    masks.status.update(why)
    return [dataclasses.replace(p, config=cfg.propagation) for p in plans]


def _propagate(plan: PropagationPlan, src: SourceDataset, span: EpisodeSpan, res: Any,
               masks: MaskResult, objects: dict[str, int], into: PropagatedView,
               ) -> dict[str, Any]:  # fmt: skip
    """One episode of a propagated camera: its label columns (its confidence and anchors
    are added to ``into``)."""
    fixed = masks.tracked[plan.fixed_view]
    got, anchors = propagate_view(
        plan, span.index, ee=res.labels[schema.EE_POSE], subtasks=res.subtasks,
        fixed_masks=fixed.episode_masks(span.start, span.stop, objects),
        frames=episode_frames(src.dataset, span.index, plan.view),
        fixed_frames=lambda: episode_frames(src.dataset, span.index, plan.fixed_view),
        objects=objects)  # fmt: skip
    into.confidence.add(span.index, got.confidence)
    into.anchors[span.index] = anchors
    feats = plan.features(*src.image_size(plan.view), bits=got.bits is not None)
    return {f.name: v for f, v in zip(feats, (got.ids, got.bits), strict=False)}


def annotate(cfg: AnnotateConfig) -> AnnotateSummary:
    """Annotate ``cfg.src`` into ``cfg.out``; returns the summary."""
    t0 = time.perf_counter()
    check_output_path(cfg.out, overwrite=cfg.overwrite, inputs=cfg.inputs())
    registry = load_registry(cfg.registry) if cfg.registry else None
    seeds: tuple[BoxSeed, ...] = (registry.boxes if registry else ()) + (
        load_seeds(cfg.boxes) if cfg.boxes else ()
    )
    tracker = load_tracker(cfg.mask_tracker, sam2_path=cfg.sam2_path) if seeds else None
    calibration = load_calibration(cfg.cameras) if cfg.cameras else Calibration()
    src = SourceDataset(cfg.src)
    t_open = time.perf_counter()
    recorded = has_rain_meta(cfg.src)
    meta = read_rain_meta(cfg.src) if recorded else RainMeta()
    cameras = {**meta.cameras, **calibration.cameras}
    source = subtask_source(cfg, meta)
    robot = dataset_robot(cfg.robot, meta.robot, src.robot_type)
    EEPoser(cfg.ee, robot, src.state_names)  # a missing robot or joint fails here, once
    space = detect_action_space(
        given=cfg.action_space,
        recorded=meta.action_space if recorded else None,
        names=src.action_names,
        dim=src.action_dim,
        robot=robot,
    )
    truth = list(meta.subtasks)
    types = (
        list(registry.action_types)
        if registry and registry.action_types
        else list(meta.action_types)
    )
    objects = _Objects(meta)
    if registry is not None:
        registry.check_names(objects.ids if objects.fixed else (), types)
    grip = gripper_source(src, robot, space)
    values = None if grip.state is None else grip.state.gripper_values(src.columns[schema.STATE])
    if robot is not None and values is not None:
        seen = observed_range([values[s.start : s.stop] for s in src.episodes], robot)
        given = GripperRange(robot.gripper_open, robot.gripper_closed, "given", seen.seen)
        grip = dataclasses.replace(grip, range=seen if cfg.observe_gripper_range else given)
    rows: list[Subtask] = []
    summary = AnnotateSummary(src=str(cfg.src), out=str(Path(cfg.out).absolute()))
    summary.robot = robot.name if robot is not None else ""
    summary.action_space = space.kind
    summary.gripper = grip.range.describe() if grip.range is not None else ""
    t1 = time.perf_counter()
    objects.add([s.object for s in seeds])
    check_seeds(seeds, src, objects.ids)
    moving = moving_views(src.views, cameras)
    masks = build_masks(
        src,
        seeds,
        objects.ids,
        tracker,
        mode=cfg.mask_mode,
        tracker_name=cfg.mask_tracker,
        progress=cfg.progress,
        engine=cfg.engine,
        moving=moving,
    )
    summary.seconds["masks"] = time.perf_counter() - t1
    naming = naming_view(masks, seeds, cfg.naming_view)
    if source == "events":
        _assign_objects(objects, registry, src.episodes)
    plans = _propagation_plans(cfg, src, masks, naming, cameras, moving, seeds, robot,
                               calibration.table_z)  # fmt: skip
    with_bits = max(objects.ids.values(), default=0) <= 16
    propagated = {plan.view: PropagatedView() for plan in plans}
    shared = AnnotateShared(
        subtask_source=source, meta=meta, registry=registry,
        objects=dict(objects.ids), action_types=types, grip=grip, ee=cfg.ee, robot=robot,
        state_names=src.state_names, gripper=cfg.gripper, motion=cfg.motion, labels=cfg.labels,
    )  # fmt: skip
    features = schema.frame_label_features(
        src.action_dim, chunk=cfg.labels.chunk, plan=cfg.labels.plan
    )
    features += masks.features
    for plan in plans:
        features += plan.features(*src.image_size(plan.view), bits=with_bits)
    summary.masks = masks.status
    jobs = (  # unnamed targets are named from the naming camera's masks and frames
        EpisodeJob(span, src.episode_columns(span),
                   naming.episode_masks(span.start, span.stop, objects.ids) if naming else None,
                   episode_frames(src.dataset, span.index, naming.view) if naming else None)
        for span in src.episodes
    )  # fmt: skip
    bar = tqdm(total=len(src.episodes), desc="annotate", unit="ep", disable=not cfg.progress)
    t2, writing = time.perf_counter(), 0.0
    with labelled_output(src.root, Path(cfg.out), features=features,
                         overwrite=cfg.overwrite, inputs=cfg.inputs()) as stream:  # fmt: skip
        results = run_ordered(annotate_episode, jobs, shared, engine=cfg.engine,
                              on_done=lambda _: bar.update(1))  # fmt: skip
        for span, res in zip(src.episodes, results, strict=True):
            tracked = {k: v[span.start : span.stop] for k, v in masks.labels.items()}
            t = time.perf_counter()
            for plan in plans:
                tracked.update(_propagate(plan, src, span, res, masks, objects.ids,
                                          propagated[plan.view]))  # fmt: skip
            summary.seconds["masks"] += time.perf_counter() - t
            ep_labels = {**res.labels, **tracked}
            t = time.perf_counter()
            stream.add_episode(span.index, ep_labels)
            writing += time.perf_counter() - t
            rows.extend(res.subtasks)
            summary.trailing_frames += res.trailing
        bar.close()
        for plan in plans:
            got = masks.propagated[plan.view] = propagated[plan.view].confidence
            masks.status[plan.view] = propagated[plan.view].status(plan) + trust_text(
                got.objects, got.untrusted)
        confidence = mask_confidence_meta(masks)
        for view, record in propagated.items():
            confidence["mask_confidence"][view]["anchors"] = record.to_meta()
        out_meta = dataclasses.replace(
            meta,
            action_types=types,
            action_space=space,
            robot=robot.to_dict() if robot is not None else dict(meta.robot),
            cameras=cameras,
            objects={i: n for n, i in objects.ids.items()},
            shapes={**meta.shapes, **schema.logical_shapes(features)},
            label_params={**cfg.labels.to_meta(),
                          **({"gripper_range": grip.range.to_meta()} if grip.range else {}),
                          **confidence},
            subtasks=rows,
        )
        write_rain_meta(stream.root, out_meta)
        t = time.perf_counter()
    summary.seconds["open"] = t_open - t0
    summary.seconds["write"] = writing + time.perf_counter() - t  # streamed with the labels
    summary.seconds["labels"] = time.perf_counter() - t2 - summary.seconds["write"]
    spans = src.episodes
    summary.episodes, summary.frames, summary.subtasks = (
        len(spans),
        len(src.columns["action"]),
        len(rows),
    )
    summary.action_types = dict(Counter(r.action_type for r in rows))
    summary.unnamed_targets = sum(1 for r in rows if not r.target)
    summary.boundary = compare_subtasks(rows, truth) if source == "events" else None
    summary.seconds["total"] = time.perf_counter() - t0
    return summary
