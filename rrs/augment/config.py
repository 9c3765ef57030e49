"""Options of ``rrs augment`` and the ``--shard I/N`` episode ranges."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TypeVar

from dataset_tools.engine import Engine
from rrs.augment.workspace import Workspace
from rrs.core.candidate_types import CandidateRules
from rrs.core.errors import ConfigError, choice_error
from rrs.core.retarget_types import RETARGET_PRESETS
from rrs.core.timing import SOLVERS, CartesianLimits

T = TypeVar("T")


@dataclass(frozen=True)
class ShardSpec:
    """Shard ``index`` of ``count``: a contiguous range of the episodes (0-based index)."""

    index: int
    count: int

    def __post_init__(self) -> None:
        if not (self.count >= 1 and 0 <= self.index < self.count):
            raise ConfigError(f"shard {self.index}/{self.count}: need N >= 1 and 0 <= I < N")

    @classmethod
    def parse(cls, text: str) -> ShardSpec:
        """``"I/N"`` -> the spec."""
        parts = text.split("/")
        if len(parts) != 2 or not all(p.strip().isdigit() for p in parts):
            raise ConfigError(f"--shard {text!r}: expected I/N with integers, e.g. 0/4")
        return cls(int(parts[0]), int(parts[1]))

    def select(self, items: Sequence[T]) -> list[T]:
        """This shard's contiguous part of ``items`` (sizes differ by at most one)."""
        n = len(items)
        return list(items[self.index * n // self.count : (self.index + 1) * n // self.count])

    @property
    def label(self) -> str:
        """``"I-of-N"``, used in directory names."""
        return f"{self.index}-of-{self.count}"


@dataclass(frozen=True)
class AugmentConfig:
    """Options of ``rrs augment``.

    Attributes:
        src: Source dataset, labelled by ``rrs annotate``; never modified.
        out: Destination; default the sibling ``<src>_<method>`` (a shard:
            ``<src>_<method>.shard-I-of-N``).
        method: Retarget preset: ``"rrs"`` (Hermite) or ``"linear"`` (ablation).
        max_candidates: K, label-set slots per frame.
        seed: Seed of the per-frame candidate order.
        workers: Worker processes (local), or the CPUs of a Ray instance this run starts.
        engine: ``"local"`` or ``"ray"`` (:mod:`dataset_tools.engine`); same bytes either way.
        ray_address: A running Ray cluster to join (``"auto"``); None starts one locally.
        shard: Process only this episode range and write a shard (merge with ``merge``).
        limits: Cartesian speed/acceleration limits; None: ``percentile`` of the speeds and
            accelerations of every episode of the source.
        percentile: Percentile of the data-derived limits.
        workspace: Box the approach must stay in; None: the demos' EE box + margin.
        workspace_margin: Margin of the default workspace, m.
        d_max: Junction proximity radius and score normaliser of Eq. 7, m; None: the
            workspace scale, the diagonal of the demos' EE box (every reference point the
            data can reach is admissible; the score still prefers near junctions).
        tangent_deg: Largest angle between the last approach step and the reference
            tangent at the junction for an RRS approach, degrees (acceptance gate).
        rules: Candidate rules (hand-state table, thresholds).
        timing_solver: TOPP-RA implementation (:data:`rrs.core.timing.SOLVERS`):
            ``"toppra"`` (the reference), ``"numba"`` (the same algorithm compiled; path
            velocities equal to toppra's up to rounding, the same verdicts) or ``"auto"``:
            numba where it is installed (it is a dependency), else toppra.
        overwrite: Replace an existing destination.
        progress: Show a progress bar.
    """

    src: Path
    out: Path | None = None
    method: str = "rrs"
    max_candidates: int = 4
    seed: int = 0
    workers: int = 1
    engine: str = "local"
    ray_address: str | None = None
    shard: ShardSpec | None = None
    limits: CartesianLimits | None = None
    percentile: float = 99.0
    workspace: Workspace | None = None
    workspace_margin: float = 0.05
    d_max: float | None = None
    tangent_deg: float = 15.0
    rules: CandidateRules = field(default_factory=CandidateRules)
    timing_solver: str = "auto"
    overwrite: bool = False
    progress: bool = True

    def __post_init__(self) -> None:
        if self.method not in RETARGET_PRESETS:
            raise choice_error("method", self.method, sorted(RETARGET_PRESETS))
        if not 1 <= self.max_candidates <= 64:
            raise ConfigError(f"max_candidates={self.max_candidates}: must be in 1..64")
        if self.timing_solver not in SOLVERS:
            raise choice_error("timing_solver", self.timing_solver, SOLVERS)
        self.engine_spec()  # validates engine, workers and ray_address
        if not 0 < self.percentile <= 100:
            raise ConfigError(f"percentile={self.percentile}: must be in (0, 100]")
        if not 0 < self.tangent_deg < 90:
            raise ConfigError(f"tangent_deg={self.tangent_deg}: must be in (0, 90) degrees")
        if self.d_max is not None and not self.d_max > 0:
            raise ConfigError(f"d_max={self.d_max}: must be > 0 m")
        if self.workspace_margin < 0:
            raise ConfigError(f"workspace_margin={self.workspace_margin}: must be >= 0 m")
        if self.out is not None and Path(self.out).absolute() == Path(self.src).absolute():
            raise ConfigError(f"--out {self.out} is the source dataset; SRC is never modified")

    def engine_spec(self) -> Engine:
        """Where the episode jobs run."""
        return Engine(kind=self.engine, workers=self.workers, ray_address=self.ray_address)

    def destination(self) -> Path:
        """Where the output goes."""
        if self.out is not None:
            return Path(self.out).absolute()
        src = Path(self.src).absolute()
        name = f"{src.name}_{self.method}"
        if self.shard is not None:
            name += f".shard-{self.shard.label}"
        return src.with_name(name)
