"""Pass 2 of the MCAP import: an episode's frames, decoded lazily from its bag."""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any, cast

import numpy as np
from numpy.typing import NDArray

from dataset_tools.mapping import CameraMap, McapMapping
from dataset_tools.mcap_plan import EpisodePlan
from dataset_tools.ros_msgs import decode_image
from dataset_tools.rosbag2 import Recording
from rrs.core._optional import require
from rrs.core.errors import DatasetError


def image_shape(bag: Recording, plan: EpisodePlan, cam: CameraMap) -> tuple[int, int, int]:
    """(H, W, 3) of ``cam``'s feature: its ``size``, else its first image's (decoded, so an
    unknown encoding fails here, before anything is written)."""
    if cam.size is not None:
        return (cam.size[0], cam.size[1], 3)
    for _, i, msg in _first(bag, plan, cam):
        img = decode_image(msg, compressed=bag.types[cam.topic].endswith("CompressedImage"),
                           topic=cam.topic, index=i)  # fmt: skip
        return cast(tuple[int, int, int], img.shape)
    raise DatasetError(f"{bag.path.name}: {cam.topic} image {plan.images[cam.name][0]} not found")


def _first(bag: Recording, plan: EpisodePlan, cam: CameraMap) -> Iterator[tuple[str, int, Any]]:
    i = int(plan.images[cam.name][0])
    logs = plan.image_log_ns[cam.name]
    first = int(np.searchsorted(logs, logs[i]))
    for item in bag.iter_images([cam.topic], int(logs[i]), int(logs[i]), {cam.topic: first}):
        if item[1] == i:
            yield item
            return


class EpisodeFrames:
    """An episode's frames, decoded lazily in one pass over its window (pass 2).

    Holds only the images still waiting for another camera's, so memory does not grow
    with the episode length.
    """

    def __init__(self, bag: Recording, plan: EpisodePlan, m: McapMapping,
                 shapes: dict[str, tuple[int, int, int]]) -> None:  # fmt: skip
        self.bag, self.plan, self.m, self.shapes = bag, plan, m, shapes

    def __len__(self) -> int:
        return self.plan.frames

    def _image(self, cam: CameraMap, i: int, msg: Any) -> NDArray[np.uint8]:
        img = decode_image(msg, compressed=self.bag.types[cam.topic].endswith("Compressed"
                                                                               "Image"),
                           topic=cam.topic, index=i)  # fmt: skip
        h, w, _ = self.shapes[cam.name]
        if cam.size is not None and img.shape[:2] != (h, w):
            img = require("cv2").resize(img, (w, h), interpolation=require("cv2").INTER_AREA)
        if img.shape != (h, w, 3):
            raise DatasetError(f"{self.bag.path.name}: {cam.topic} message {i} is "
                               f"{img.shape[1]}x{img.shape[0]}, the camera's first image "
                               f"{w}x{h}; set cameras.{cam.name}.size to resize")  # fmt: skip
        return img

    def __iter__(self) -> Iterator[dict[str, Any]]:
        p, cams = self.plan, {c.topic: c for c in self.m.cameras}
        need = {c.name: set(p.images[c.name].tolist()) for c in self.m.cameras}
        logs = {c.topic: p.image_log_ns[c.name] for c in cams.values()}
        lo = min(int(logs[t][p.images[c.name][0]]) for t, c in cams.items())
        hi = max(int(logs[t][p.images[c.name][-1]]) for t, c in cams.items())
        first = {t: int(np.searchsorted(logs[t], lo)) for t in cams}
        buf: dict[tuple[str, int], NDArray[np.uint8]] = {}
        k = 0
        action = p.action.astype(np.float32)
        for topic, i, msg in self.bag.iter_images(list(cams), lo, hi, first):
            cam = cams[topic]
            if i in need[cam.name]:
                buf[(cam.name, i)] = self._image(cam, i, msg)
            while k < p.frames and all((c, int(p.images[c][k])) in buf for c in need):
                frame: dict[str, Any] = {f"observation.images.{c}": buf[(c, int(p.images[c][k]))]
                                         for c in need}  # fmt: skip
                frame["observation.state"] = p.state[k].astype(np.float32)
                frame["action"] = action[k]
                if p.ee_pose is not None:
                    frame["observation.ee_pose"] = p.ee_pose[k].astype(np.float32)
                frame["label.stamp_ns"] = np.array([p.stamps_ns[k]], dtype=np.int64)
                yield frame
                for c in need:  # free images no later frame uses
                    j = int(p.images[c][k])
                    if k + 1 >= p.frames or int(p.images[c][k + 1]) != j:
                        buf.pop((c, j), None)
                k += 1
        if k < p.frames:
            raise DatasetError(f"{self.bag.path.name}: frame {k} of an episode has no image")
