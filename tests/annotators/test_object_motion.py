"""Objects in 3-D for a camera on the hand: ray geometry, anchors, paths, projection."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from annotators.colour_model import ColourModel
from annotators.mask_propagation import PropagatedObject, propagate_episode
from annotators.object_anchors import episode_anchors, episode_holds
from annotators.object_motion import Anchor, Hold, closest_point, object_path, on_plane
from dataset_tools.cameras import pixel_ray, project
from dataset_tools.rain_meta import Subtask


def _unit(v: list[float]) -> np.ndarray:
    a = np.asarray(v, float)
    return a / np.linalg.norm(a)


def test_closest_point_of_two_crossing_rays_is_their_crossing() -> None:
    p = np.array([0.4, -0.1, 0.03])
    o1, o2 = np.array([1.2, 0.0, 0.7]), np.array([0.3, 0.2, 0.5])
    got = closest_point(o1, _unit(p - o1), o2, _unit(p - o2))
    np.testing.assert_allclose(got, p, atol=1e-12)
    # skew rays: the midpoint of the common perpendicular (x = 0, y = 0, z = 1 and 2)
    mid = closest_point(np.array([-1.0, 0, 1]), _unit([1, 0, 0]),
                        np.array([0, -1.0, 2]), _unit([0, 1, 0]))  # fmt: skip
    np.testing.assert_allclose(mid, [0, 0, 1.5], atol=1e-12)
    assert closest_point(o1, _unit([1, 0, 0]), o2, _unit([1, 0, 0])) is None  # parallel
    assert closest_point(o1, _unit(o1 - p), o2, _unit(p - o2)) is None  # behind the first


def test_on_plane() -> None:
    np.testing.assert_allclose(on_plane(np.array([0, 0, 1.0]), _unit([1, 0, -1]), 0.25),
                               [0.75, 0, 0.25])  # fmt: skip
    assert on_plane(np.array([0, 0, 1.0]), _unit([1, 0, 1]), 0.0) is None  # behind
    assert on_plane(np.array([0, 0, 1.0]), _unit([1, 0, 0]), 0.0) is None  # parallel


def test_object_path_rests_moves_rigidly_with_the_tcp_and_rests_again() -> None:
    t = 30
    pos = np.stack([np.linspace(0.3, 0.5, t), np.zeros(t), np.linspace(0.1, 0.3, t)], axis=1)
    rot = Rotation.from_euler("z", np.linspace(0, 1.2, t)[:, None])
    quat = rot.as_quat()
    centre = pos[10] + np.array([0.0, 0.02, -0.01])  # 2 cm beside, 1 cm below the TCP
    path = object_path(Anchor(centre, 0.02, "two views"), [Hold(10, 20)], pos, quat)
    np.testing.assert_allclose(path[:10], np.broadcast_to(centre, (10, 3)))
    local = rot[10].inv().apply(centre - pos[10])
    for k in range(10, 20):
        np.testing.assert_allclose(path[k], rot[k].apply(local) + pos[k], atol=1e-12)
    np.testing.assert_allclose(path[20:], np.broadcast_to(path[19], (10, 3)))
    assert np.linalg.norm(path[19] - centre) > 0.05  # it was carried
    # held to the end of the episode: the TCP itself for an object anchored at the grasp
    held = object_path(Anchor(pos[5], 0.02, "grasp"), [Hold(5, None)], pos, quat)
    np.testing.assert_allclose(held[5:], pos[5:], atol=1e-12)


def test_holds_run_from_each_grasp_to_the_release_of_that_object() -> None:
    rows = [Subtask(0, 0, 0, 20, 15, "grasp", "cube", 1),
            Subtask(0, 1, 21, 40, 35, "release", "plate", 2, held_object="cube"),
            Subtask(0, 2, 41, 60, 55, "grasp", "block", 3)]  # fmt: skip
    assert episode_holds(rows) == {"cube": [Hold(15, 35)], "block": [Hold(55, None)]}


CAM = {"width": 64, "height": 64, "fx": 60.0, "fy": 60.0, "cx": 32.0, "cy": 32.0}


def _fixed() -> dict:
    """A base camera 1 m behind and 0.8 m above the origin, looking at (0.4, 0, 0)."""
    eye, at = np.array([-0.6, 0.0, 0.8]), np.array([0.4, 0.0, 0.0])
    z = _unit(at - eye)
    x = _unit(np.cross(z, [0, 0, 1.0]))
    t = np.eye(4)
    t[:3, :3] = np.stack([x, np.cross(z, x), z], axis=1)
    t[:3, 3] = eye
    return {**CAM, "mount": "base", "T_mount_cam": t.tolist()}


def _wrist() -> dict:
    """A camera on the TCP looking along its z axis, 5 cm behind it."""
    t = np.eye(4)
    t[2, 3] = -0.05
    return {**CAM, "mount": "tcp", "T_mount_cam": t.tolist()}


def _disc_mask(calib: dict, centre: np.ndarray, radius: float, ee: tuple | None = None
               ) -> np.ndarray:  # fmt: skip
    """The (64, 64) pixels whose ray passes within ``radius`` of ``centre``."""
    out = np.zeros((64, 64), bool)
    for y in range(64):
        for x in range(64):
            o, d = pixel_ray(calib, x + 0.5, y + 0.5, ee)
            out[y, x] = np.linalg.norm(np.cross(centre - o, d)) <= radius
    return out


def test_anchors_from_two_views_and_from_the_table_plane() -> None:
    """A ball at rest seen by both cameras is placed at the rays' crossing; one seen only
    by the fixed camera lands on the table plane the first one gives."""
    ball, other, r = np.array([0.45, 0.05, 0.03]), np.array([0.35, -0.1, 0.03]), 0.03
    down = Rotation.from_euler("x", np.pi).as_quat()  # TCP z pointing down
    ee = np.tile(np.r_[0.4, 0.0, 0.45, down], (5, 1))
    fixed = {"ball": np.stack([_disc_mask(_fixed(), ball, r)] * 5),
             "other": np.stack([_disc_mask(_fixed(), other, r)] * 5)}
    uv, _ = project(ball[None], _wrist(), (ee[0, :3], ee[0, 3:]))
    half = r * 60.0 / (0.45 + 0.05 - 0.03)  # projected radius, px
    box = tuple(int(round(v)) for v in (uv[0, 0] - half, uv[0, 1] - half,
                                         uv[0, 0] + half, uv[0, 1] + half))  # fmt: skip
    got = episode_anchors(fixed, _fixed(), _wrist(), ee, {"ball": (0, box)}, {})
    assert got["ball"].source == "two views" and got["other"].source == "table plane"
    np.testing.assert_allclose(got["ball"].centre, ball, atol=0.01)  # 1 px ~ 1.7 cm at 1 m
    assert got["ball"].radius == pytest.approx(r, rel=0.25)
    np.testing.assert_allclose(got["other"].centre, other, atol=0.015)
    given = episode_anchors(fixed, _fixed(), _wrist(), ee, {}, {}, table_z=0.0)
    assert {a.source for a in given.values()} == {"table plane"}
    # held objects are placed at the TCP of their grasp, whatever the views say
    held = episode_anchors(fixed, _fixed(), _wrist(), ee, {}, {"ball": [Hold(3, None)]})
    assert held["ball"].source == "grasp"
    np.testing.assert_allclose(held["ball"].centre, ee[3, :3])


def test_projection_keeps_the_region_pixels_of_the_objects_colour() -> None:
    """A red ball on grey, seen by the hand camera from above: its mask is the red pixels
    within the projected disc, not a grey pixel, and none once it is behind the camera."""
    ball, r = np.array([0.4, 0.0, 0.03]), 0.03
    down = Rotation.from_euler("x", np.pi).as_quat()
    ee = np.array([np.r_[0.4, 0.0, h, down] for h in (0.45, 0.25, -0.2)])
    frames = np.full((3, 64, 64, 3), 128, np.uint8)
    truth = np.stack([_disc_mask(_wrist(), ball, r, (p[:3], p[3:])) for p in ee])
    frames[truth] = (200, 30, 30)
    fg, bg = truth[0], ~truth[0]
    colours = ColourModel.learn(frames[0], fg, bg)
    ball_obj = PropagatedObject("ball", Anchor(ball, r, "grasp"), [], colours)
    got = propagate_episode(frames, _wrist(), ee, [ball_obj])
    m = got.masks["ball"]
    assert np.array_equal(m[:2], truth[:2])  # the colour decides inside the region
    assert not m[2].any()  # the camera passed below the ball: it is behind it
    assert got.confidence["ball"].frames == 2 and got.confidence["ball"].confidence == 1.0
