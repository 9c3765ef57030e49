"""The dashboard's settings: what the Act page opens, and where the server listens."""

from __future__ import annotations

from dataclasses import dataclass, field

from rrs.core.errors import ConfigError, choice_error

#: ``--policy`` choices: a RAIN checkpoint, or the scripted mask-servo stand-in
#: (:mod:`examples.mask_servo`).
POLICIES: tuple[str, ...] = ("rain", "mask-servo")
ROBOTS: tuple[str, ...] = ("panda", "so101")
#: ``--click-masks`` choices: what makes a clicked object's mask.
CLICK_MASKS: tuple[str, ...] = ("opencv", "sam2")


@dataclass(frozen=True)
class ActConfig:
    """What the Act page runs.

    Attributes:
        checkpoint: Trained RAIN directory (``rrs train --out``); needed by ``--policy rain``.
        policy: ``rain`` (the checkpoint) or ``mask-servo`` (a scripted stand-in that moves
            the TCP toward its mask's object; for checking click-to-act).
        robot: The embedded scene: ``panda`` or ``so101``.
        seed: Layout and task seed (when no split is given).
        family: Task family of the seeded task (``place_one``, ``place_two``,
            ``drawer_store``).
        split: Evaluation split (``id``, ``object``, ``layout``, ``task`` or a JSON file):
            open one of its episodes instead (Panda).
        episode: Index of the split's episode.
        resolution: Camera image size, pixels.
        fps: Control rate the loop runs at most, Hz.
        click_masks: What makes a clicked object's mask: ``opencv`` (the clicked colour's
            region, followed frame to frame) or ``sam2`` (that region's box prompting SAM 2,
            frame by frame; needs ``sam2_path``).
        sam2_path: Local SAM 2 checkpoint directory (see annotators.masks_sam2).
        torch_threads: CPU threads of the policy's torch (set for the process when a RAIN
            checkpoint opens; 1 is fastest for rain-tiny on a small shared machine).
    """

    checkpoint: str | None = None
    policy: str = "rain"
    robot: str = "panda"
    seed: int = 0
    family: str = "place_one"
    split: str | None = None
    episode: int = 0
    resolution: int = 96
    fps: float = 20.0
    click_masks: str = "opencv"
    sam2_path: str | None = None
    torch_threads: int = 1

    def __post_init__(self) -> None:
        if self.policy not in POLICIES:
            raise choice_error("policy", self.policy, POLICIES)
        if self.robot not in ROBOTS:
            raise choice_error("robot", self.robot, ROBOTS)
        if not 32 <= self.resolution <= 480:
            raise ConfigError(f"resolution={self.resolution}: must be in 32..480 pixels")
        if not 0 < self.fps <= 60:
            raise ConfigError(f"fps={self.fps}: must be in (0, 60] Hz")
        if self.click_masks not in CLICK_MASKS:
            raise choice_error("click_masks", self.click_masks, CLICK_MASKS)
        if self.click_masks == "sam2" and not self.sam2_path:
            raise ConfigError("--click-masks sam2 needs --sam2-path DIR (a local SAM 2 "
                              "checkpoint, see annotators.masks_sam2)")  # fmt: skip
        if self.torch_threads < 1:
            raise ConfigError(f"torch_threads={self.torch_threads}: must be >= 1")
        if self.episode < 0:
            raise ConfigError(f"episode={self.episode}: must be >= 0")


@dataclass(frozen=True)
class DashboardConfig:
    """The server.

    Attributes:
        host: Interface to listen on (127.0.0.1: this machine only).
        port: TCP port (0: any free one).
        dataset: Dataset the Label page opens at start.
        registry: Task registry (preset or file) whose object names the Label page offers.
        act: What the Act page opens at start (``None``: nothing until the page opens it).
    """

    host: str = "127.0.0.1"
    port: int = 8765
    dataset: str | None = None
    registry: str = "tabletop"
    act: ActConfig | None = field(default=None)

    def __post_init__(self) -> None:
        if not 0 <= self.port <= 65535:
            raise ConfigError(f"port={self.port}: must be in 0..65535")
