"""How the gripper is worked at the leader: by a script, or as a person does it.

The scripted demonstrators open fully, close in one go and open fully again. A person at an
SO-101 leader (as a public ``lerobot-record`` session shows) opens only part way,
closes in stages (part way, a pause of about a second with the arm still, then onto the
object), holds short of closed, opens only a little to release, and afterwards closes the
empty gripper. :data:`STYLES` holds both, per arm: the fractions are of the demonstrator's
own open..closed command, so the values are the arm's (an SO-101 opens to 36 of its
commanded 60; a Panda's fingers to 70 % of their width, which still clears every object).
"""

from __future__ import annotations

from dataclasses import dataclass

from rrs.core.errors import ConfigError, choice_error

__all__ = ["OPERATORS", "SCRIPT", "STYLES", "OperatorStyle", "operator_style"]


@dataclass(frozen=True)
class OperatorStyle:
    """How the leader's gripper is worked.

    Attributes:
        name: ``"script"`` or ``"person"``.
        open_fraction: How far it opens before a grasp (1: the full open command).
        release_fraction: How far it opens to release.
        stage_fraction: A first close stage of this fraction of the open..closed command,
            before the close onto the object (``None``: one close).
        stage_pause_s: The pause after the first stage, the arm still, s.
        close_after_release: Close the empty gripper once the hand has moved up and away.
    """

    name: str = "script"
    open_fraction: float = 1.0
    release_fraction: float = 1.0
    stage_fraction: float | None = None
    stage_pause_s: float = 0.0
    close_after_release: bool = False

    def __post_init__(self) -> None:
        fr = [self.open_fraction, self.release_fraction]
        if not all(0.0 < f <= 1.0 for f in fr):
            raise ConfigError(f"operator {self.name}: open and release fractions in (0, 1]")
        if self.stage_fraction is not None and not 0.0 < self.stage_fraction < self.open_fraction:
            raise ConfigError(f"operator {self.name}: stage_fraction in (0, open_fraction)")

    def command(self, fraction_open: float, open_cmd: float, closed_cmd: float) -> float:
        """The gripper command ``fraction_open`` of the way from ``closed_cmd`` to ``open_cmd``."""
        return closed_cmd + fraction_open * (open_cmd - closed_cmd)


OPERATORS: tuple[str, ...] = ("script", "person")
#: The scripted demonstrators' own way: open fully, one close, open fully.
SCRIPT = OperatorStyle()

#: Per arm, the styles by name.
STYLES: dict[str, dict[str, OperatorStyle]] = {
    "panda": {"script": SCRIPT,
              "person": OperatorStyle("person", open_fraction=0.7, release_fraction=0.7,
                                      stage_fraction=0.1, stage_pause_s=1.0,
                                      close_after_release=True)},
    "so101": {"script": SCRIPT,
              "person": OperatorStyle("person", open_fraction=0.6, release_fraction=0.45,
                                      stage_fraction=0.15, stage_pause_s=1.0,
                                      close_after_release=True)},
}  # fmt: skip


def operator_style(robot: str, name: str) -> OperatorStyle:
    """The style ``name`` of ``robot``'s leader."""
    if name not in OPERATORS:
        raise choice_error("operator", name, OPERATORS)
    return STYLES[robot][name]
