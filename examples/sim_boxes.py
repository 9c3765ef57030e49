"""Box seeds for a simulated recording, as a user would draw them on each episode's first frame.

A ``--like-recording`` demo dataset has no segmentation, so ``rrs annotate`` needs box seeds
(``--boxes``). This renders the instance ids of each episode's first frame from
``label.sim_state`` with the scene the dataset stores and boxes every item that is visible:
the file a user of a real recording would write by hand.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from dataset_tools.columns import read_columns
from dataset_tools.lerobot_info import read_lerobot_info
from dataset_tools.rain_meta import RAIN_DIR, read_rain_meta
from examples.scene import INSTANCE_IDS
from rrs.core.errors import DatasetError

#: What a user boxes: the graspable objects and the place regions.
ITEMS = ("red_cube", "green_cylinder", "blue_block", "left_plate", "right_plate", "drawer")


def first_frame_boxes(root: str | Path, *, min_pixels: int = 6) -> list[dict[str, Any]]:
    """Seed rows ``{episode, view, frame: 0, object, box: [x0, y0, x1, y1]}`` (exclusive).

    Raises:
        DatasetError: The dataset has no ``label.sim_state`` or no stored scene.
    """
    import mujoco

    root = Path(root)
    feats = read_lerobot_info(root).features
    if "label.sim_state" not in feats or not (root / RAIN_DIR / "scene.xml").is_file():
        raise DatasetError(f"{root}: box seeds from the simulator need label.sim_state and "
                           f"{RAIN_DIR}/scene.xml")  # fmt: skip
    views = [k.split(".", 2)[2] for k in feats if k.startswith("observation.images.")]
    size = feats[f"observation.images.{views[0]}"].shape[0]
    cols = read_columns(root, ["label.sim_state", "episode_index", "frame_index"], [])
    model = mujoco.MjModel.from_xml_path(str(root / RAIN_DIR / "scene.xml"))
    from examples.sim import TabletopSim

    Sim: type[TabletopSim] = TabletopSim
    if read_rain_meta(root).robot.get("name") == "so101":
        from examples.so101_sim import So101Sim

        Sim = So101Sim
    rows: list[dict[str, Any]] = []
    with Sim(model=model) as sim:
        episodes, frames = cols["episode_index"].reshape(-1), cols["frame_index"].reshape(-1)
        for ep in np.unique(episodes):
            first = np.flatnonzero((episodes == ep) & (frames == 0))[0]
            sim.set_state(np.asarray(cols["label.sim_state"][first], dtype=np.float64))
            for view in views:
                ids = sim.render(view, size).instances
                for name in ITEMS:
                    ys, xs = np.nonzero(ids == INSTANCE_IDS[name])
                    if len(xs) >= min_pixels:
                        box = [int(xs.min()), int(ys.min()), int(xs.max()) + 1, int(ys.max()) + 1]
                        rows.append({"episode": int(ep), "view": view, "frame": 0,
                                     "object": name, "box": box})  # fmt: skip
    return rows
