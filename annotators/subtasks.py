"""Subtask segmentation of one episode from gripper events and registry rules, and hand state.

A close that ends with an object held is a grasp; the next open is a release (their
interaction frames are the event frames). Each subtask ends with the last frame of the arm's
hold that follows its interaction and the next one starts on the frame after
(docs/data-contract.md). A task registry supplies the ordered subtasks with their targets
and the rules for boundaries gripper events cannot see (:mod:`annotators.registry`); without
one, every grasp and release event becomes a subtask with an unnamed target. Frames after
the last subtask's end are attached to it (counted as ``trailing``).

Hand state is 1 from a grasp's interaction frame up to (excluding) the next release's.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from annotators.gripper import EventKind, GripperEvent
from annotators.motion import hold_end, motion_stop
from annotators.registry import SubtaskRule
from annotators.sim_joint import crossing
from dataset_tools.rain_meta import Subtask
from rrs.core.errors import DatasetError


@dataclass(frozen=True)
class EpisodeSignals:
    """What segmentation reads from one episode.

    Attributes:
        episode: Episode index (for messages and the subtask table).
        length: Number of frames T.
        events: Gripper events in frame order.
        still: (T,) arm-at-rest flags.
        hold_search: Frames after a gripper event in which its hold may start.
        min_hold: Shortest hold for ``motion_stop``.
        joint: Joint name -> (T,) positions, for ``sim_joint`` rules (``None``: unavailable).
        gripper_note: What to change when an expected gripper event is missing (the range
            the events were read against and the options).
    """

    episode: int
    length: int
    events: tuple[GripperEvent, ...]
    still: NDArray[np.bool_]
    hold_search: int
    min_hold: int
    joint: Callable[[str], NDArray[np.float64]] | None = None
    gripper_note: str = ""


@dataclass(frozen=True)
class Segmentation:
    """Subtasks of one episode (``target_id`` filled) and its hand state (T,) int64."""

    subtasks: tuple[Subtask, ...]
    hand_state: NDArray[np.int64]
    trailing: int


def rules_from_events(events: tuple[GripperEvent, ...]) -> tuple[SubtaskRule, ...]:
    """Grasp/release rules (unnamed targets) for the grasp and release events, in order."""
    rules, holding = [], False
    for ev in events:
        if ev.kind is EventKind.CLOSE and ev.held is not False and not holding:
            rules.append(SubtaskRule("grasp", ""))
            holding = True
        elif ev.kind is EventKind.OPEN and holding:
            rules.append(SubtaskRule("release", ""))
            holding = False
    return tuple(rules)


def _gripper_interaction(sig: EpisodeSignals, rule: SubtaskRule, cursor: int) -> int:
    for ev in sig.events:
        if ev.frame < cursor:
            continue
        if rule.action_type == "grasp" and ev.kind is EventKind.CLOSE and ev.held is not False:
            return ev.frame
        if rule.action_type == "release":
            if ev.kind is EventKind.OPEN:
                return ev.frame
            if ev.held:
                break  # a second grasp before the release the registry expects
    want = "close that ends with an object held" if rule.action_type == "grasp" else "open"
    raise DatasetError(
        f"episode {sig.episode}: the registry expects a {rule.action_type} of "
        f"{rule.target or 'its target'} but there is no gripper {want} from "
        f"frame {cursor} on" + (f"; {sig.gripper_note}" if sig.gripper_note else "")
    )


def _interaction(sig: EpisodeSignals, rule: SubtaskRule, cursor: int) -> int:
    last = sig.length - 1
    if rule.interaction == "gripper":
        return _gripper_interaction(sig, rule, cursor)
    if rule.interaction == "sim_joint":
        if sig.joint is None or rule.sim_joint is None:
            raise DatasetError(
                f"episode {sig.episode}: rule sim_joint needs label.sim_state and "
                "meta/rain/scene.xml"
            )
        hit = crossing(sig.joint(rule.sim_joint), cursor, below=rule.below, above=rule.above)
    else:
        hit = motion_stop(sig.still, cursor, last, sig.min_hold)
    if hit is None:
        raise DatasetError(
            f"episode {sig.episode}: no {rule.interaction} interaction for "
            f"{rule.action_type} {rule.target!r} from frame {cursor} on"
        )
    return hit


def _end(sig: EpisodeSignals, rule: SubtaskRule, inter: int) -> int:
    last = sig.length - 1
    if rule.end == "episode_end":
        return last
    later = [ev.frame for ev in sig.events if ev.frame > inter]
    limit = min(later[0] - 1, last) if later else last
    if rule.interaction == "gripper":
        limit = min(limit, inter + sig.hold_search)
    return hold_end(sig.still, inter, limit)


def segment_episode(
    sig: EpisodeSignals, rules: tuple[SubtaskRule, ...], *, objects: dict[str, int]
) -> Segmentation:
    """Subtasks and hand state of one episode.

    Args:
        sig: The episode's signals.
        rules: Ordered subtasks (from the registry or :func:`rules_from_events`).
        objects: Object name -> instance id (names of ``rules`` must be in it; "" is 0).
    """
    if not rules:
        raise DatasetError(
            f"episode {sig.episode}: no gripper events that grasp or release and "
            "no task registry; pass --registry"
        )
    rows: list[Subtask] = []
    hand = np.zeros(sig.length, dtype=np.int64)
    cursor, held = 0, ""
    for i, rule in enumerate(rules):
        if cursor >= sig.length:
            raise DatasetError(
                f"episode {sig.episode}: frames ran out before subtask {i} "
                f"({rule.action_type} {rule.target!r}) of {len(rules)}"
            )
        for name in (rule.target, rule.held_object):
            if name and name not in objects:
                raise DatasetError(
                    f"episode {sig.episode}: object {name!r} does not exist; "
                    f"known objects: {sorted(objects)}"
                )
        inter = _interaction(sig, rule, cursor)
        end = max(_end(sig, rule, inter), inter)
        holding = rule.held_object if rule.held_object is not None else held
        if rule.action_type == "grasp":
            hand[inter:] = 1
            held, holding = rule.target, ""
        elif rule.action_type == "release":
            hand[inter:] = 0
            held = ""
        rows.append(
            Subtask(
                episode=sig.episode,
                index=i,
                start=cursor,
                end=end,
                interaction_frame=inter,
                action_type=rule.action_type,
                target=rule.target,
                target_id=objects.get(rule.target, 0),
                held_object=holding,
            )
        )
        cursor = end + 1
    trailing = sig.length - cursor
    if trailing > 0:
        last = rows[-1]
        rows[-1] = Subtask(**{**last.__dict__, "end": sig.length - 1})
    return Segmentation(tuple(rows), hand, max(trailing, 0))


def segmentation_from_table(rows: list[Subtask], length: int) -> Segmentation:
    """A :class:`Segmentation` from one episode's existing subtask table (hand state derived)."""
    if not rows or rows[0].start != 0 or rows[-1].end != length - 1:
        raise DatasetError(
            f"episode {rows[0].episode if rows else '?'}: the subtask table does "
            f"not cover frames 0..{length - 1}"
        )
    hand = np.zeros(length, dtype=np.int64)
    for r in rows:
        if r.action_type == "grasp":
            hand[r.interaction_frame :] = 1
        elif r.action_type == "release":
            hand[r.interaction_frame :] = 0
    return Segmentation(tuple(rows), hand, 0)
