"""``rrs validate``: every check on one dataset, gathered in a :class:`ValidationReport`.

Schema and label checks run on any RAIN dataset; the label-set checks (report, rules,
chunks, trajectories) when it carries ``label.rrs.*``; physics replay of a sample of label
sets when asked (``replay`` > 0) and the dataset comes from the demo scene
(``label.sim_state`` and ``meta/rain/scene.xml``). The sample is stratified by action type
(round-robin over the types, seeded) so each type's success rate is measured.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from tqdm import tqdm

from dataset_tools import schema
from dataset_tools.columns import read_columns
from dataset_tools.engine import Engine, run_ordered
from dataset_tools.rain_meta import ActionSpace
from rrs.core.errors import ConfigError
from validators.input_checks import check_inputs
from validators.label_sets import (
    LabelSetRef,
    check_chunks,
    check_gripper,
    check_report,
    check_rules,
    check_trajectories,
    commanded_actions,
    label_sets,
)
from validators.labels import check_labels
from validators.loading import DatasetView, load_view
from validators.replay import Judge, ReplayOutcome, SceneOpener, replay_actions, success_table
from validators.report import CheckResult, CheckStatus, ValidationReport, tally
from validators.schema import check_schema, is_annotated
from validators.trajectory import TrajectoryTolerances


@dataclass(frozen=True)
class ValidateConfig:
    """Options of ``rrs validate``.

    Attributes:
        dataset: Dataset root.
        replay: Label sets to replay in physics (0: none).
        seed: Seed of the replay sample.
        min_replay_success: Replay success rate below which the check fails.
        tangent_deg: Largest junction tangent angle of a Hermite approach, degrees (None:
            the tolerance augment recorded).
        lerobot: Also check that lerobot loads the dataset.
        progress: Show a progress bar during the replay.
        engine: Where the replay blocks run (local processes or Ray); same report.
        scene: Opens the dataset's simulator for the replay (``rrs validate`` passes the
            demo scene's, :func:`examples.replay_scene.open_scene`); needed when
            ``replay`` > 0 and the dataset has ``label.sim_state``.
    """

    dataset: Path
    replay: int = 0
    seed: int = 0
    min_replay_success: float = 0.8
    tangent_deg: float | None = None
    lerobot: bool = True
    progress: bool = True
    scene: SceneOpener | None = None
    engine: Engine = Engine()

    def __post_init__(self) -> None:
        if (
            self.replay < 0
            or not 0 <= self.min_replay_success <= 1
            or (self.tangent_deg or 1.0) <= 0
        ):
            raise ConfigError(
                f"invalid validate options: replay={self.replay} >= 0, "
                f"min_replay_success={self.min_replay_success} in [0, 1], "
                f"tangent_deg={self.tangent_deg} > 0"
            )


def tolerances(view: DatasetView, cfg: ValidateConfig) -> TrajectoryTolerances:
    """Trajectory tolerances from the augment settings recorded in the report."""
    s = (view.report_doc or {})["settings"]
    checks = s.get("checks", {})
    tangent = cfg.tangent_deg if cfg.tangent_deg is not None else checks.get("tangent_deg", 15.0)
    defaults = TrajectoryTolerances(1.0, 1.0, 1.0, np.zeros(3), np.ones(3))
    return TrajectoryTolerances(
        speed=s["limits"]["speed"],
        acceleration=s["limits"]["acceleration"],
        fps=s["fps"],
        workspace_lo=np.asarray(s["workspace"]["lo"]),
        workspace_hi=np.asarray(s["workspace"]["hi"]),
        theta_max=s["junction"]["theta_max"],
        tangent=float(np.radians(tangent)),
        position=checks.get("position", defaults.position),
        relative=checks.get("relative", defaults.relative),
        min_distance=s["rules"]["min_distance"],
        min_step=checks.get("min_step", defaults.min_step),
    )


def replay_sample(sets: list[LabelSetRef], n: int, seed: int) -> list[LabelSetRef]:
    """``n`` label sets, round-robin over action types, each type in seeded random order."""
    rng = np.random.default_rng(seed)
    by_type: dict[str, list[LabelSetRef]] = {}
    for s in sets:
        by_type.setdefault(s.reference.action_type, []).append(s)
    queues = [[g[i] for i in rng.permutation(len(g))] for _, g in sorted(by_type.items())]
    out: list[LabelSetRef] = []
    while len(out) < n and any(queues):
        for q in queues:
            if q and len(out) < n:
                out.append(q.pop(0))
    return out


@dataclass(frozen=True)
class ReplayJob:
    """A block of label sets replayed in one simulator (one job of the engine).

    Attributes:
        root: Dataset root (the scene opener reads its scene).
        space: The dataset's action space.
        items: Per label set: simulator state at its frame (S,), actions (T, A), judge,
            label and approach method.
    """

    root: Path
    space: ActionSpace
    items: tuple[tuple[np.ndarray, np.ndarray, Judge, str, str], ...]


def replay_block(job: ReplayJob, scene: SceneOpener) -> list[ReplayOutcome]:
    """Replay every label set of ``job`` in one simulator opened with ``scene``."""
    with scene(job.root, job.space) as sim:
        return [
            replay_actions(sim, state, acts, judge, space=job.space, label=label, method=method)
            for state, acts, judge, label, method in job.items
        ]


def run_replay(
    view: DatasetView,
    sample: list[LabelSetRef],
    scene: SceneOpener,
    progress: bool,
    engine: Engine | None = None,
    block: int = 8,
) -> list[ReplayOutcome]:
    """Replay each label set of ``sample`` from its frame's simulator state.

    Label sets go to the engine in blocks of ``block`` (one simulator per block); the
    outcomes come back in sample order, so the report is the same for any engine.
    """
    states = read_columns(view.root, [schema.SIM_STATE], [])[schema.SIM_STATE]
    items = []
    for s in sample:  # what the label set commands: approach, reused reference, gripper held
        judge = Judge(s.reference.action_type, s.reference.target, s.held_object)
        items.append((states[s.row], commanded_actions(view, s), judge, s.label, s.method))
    space = view.meta.action_space
    jobs = [ReplayJob(view.root, space, tuple(items[i : i + block]))
            for i in range(0, len(items), block)]  # fmt: skip
    out: list[ReplayOutcome] = []
    with tqdm(total=len(items), desc="physics replay", unit="set", disable=not progress) as bar:
        for outcomes in run_ordered(replay_block, jobs, scene, engine=engine or Engine(),
                                    on_done=lambda r: bar.update(len(r))):  # fmt: skip
            out.extend(outcomes)
    return out


def _replay_check(
    view: DatasetView,
    sets: list[LabelSetRef],
    cfg: ValidateConfig,
    report: ValidationReport,
) -> CheckResult:
    if schema.SIM_STATE not in view.info.features:
        return CheckResult(
            "replay.success", CheckStatus.SKIP, "no label.sim_state: not a simulation dataset"
        )
    if cfg.scene is None:
        raise ConfigError(
            f"{view.root}: --replay needs a simulator: ValidateConfig(scene=...), e.g. "
            "examples.replay_scene.open_scene for the demo scene"
        )
    sample = replay_sample(sets, cfg.replay, cfg.seed)
    outcomes = run_replay(view, sample, cfg.scene, cfg.progress, cfg.engine)
    report.replay = success_table(outcomes)
    wins = sum(o.success for o in outcomes)
    rate = wins / len(outcomes) if outcomes else 0.0
    failed = [o.label for o in outcomes if not o.success]
    res = tally(
        "replay.success",
        failed,
        len(outcomes),
        what="replays",
        figures={"rate": rate},
        warn_only=rate >= cfg.min_replay_success,
    )
    detail = f"{wins}/{len(outcomes)} succeed ({100 * rate:.1f} %, minimum "
    detail += f"{100 * cfg.min_replay_success:.0f} %)" + (
        f"; failed: {res.details}" if failed else ""
    )
    return CheckResult(res.name, res.status, detail, res.checked, res.failed, res.figures)


def validate(cfg: ValidateConfig) -> ValidationReport:
    """Run every applicable check on ``cfg.dataset``."""
    t0 = time.perf_counter()
    report = ValidationReport(str(Path(cfg.dataset).absolute()))
    report.extend(check_inputs(cfg.dataset))
    if not report.ok:  # the other checks assume finite numbers and complete files
        skip = CheckResult("schema", CheckStatus.SKIP, "skipped: the input checks failed")
        report.extend([skip])
        report.seconds = time.perf_counter() - t0
        return report
    view = load_view(cfg.dataset)
    report.extend(check_schema(view, lerobot=cfg.lerobot))
    if not report.ok:  # the label checks read the stored shapes the schema checks vouch for
        skip = CheckResult("labels", CheckStatus.SKIP, "skipped: the schema checks failed")
        report.extend([skip])
        report.seconds = time.perf_counter() - t0
        return report
    if not is_annotated(view):
        note = "not annotated (a source dataset): `rrs annotate` adds the labels"
        report.extend([CheckResult("labels", CheckStatus.SKIP, note)])
        report.seconds = time.perf_counter() - t0
        return report
    report.extend(check_labels(view))
    if view.has_rrs and view.report is not None and view.report_doc is not None:
        sets = list(label_sets(view))
        settings = view.report_doc["settings"]
        report.extend(
            [
                check_report(view, sets),
                check_rules(view, sets, settings["rules"]),
                check_chunks(view, sets),
                check_gripper(view, sets),
            ]
        )
        if view.meta.action_space.kind == "joint_absolute":
            from validators.joint_sets import check_joint_sets

            report.extend(check_joint_sets(view, sets))
        else:
            report.extend(check_trajectories(view, sets, tolerances(view, cfg)))
        if cfg.replay > 0:
            report.extend([_replay_check(view, sets, cfg, report)])
    else:
        report.extend([tally("label_sets", [], 0, what="retarget label sets (label.rrs.*)")])
    report.seconds = time.perf_counter() - t0
    return report
