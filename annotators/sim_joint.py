"""Joint positions of the simulated scene from ``label.sim_state`` (simulation datasets only).

The scene MJCF under ``meta/rain/scene.xml`` and the state specification named in
``meta/rain`` ``extra.sim_state_spec`` (``mj_getState`` flags, e.g. ``mjSTATE_INTEGRATION``)
let any joint of the scene be read per frame, e.g. a drawer's slide joint for the
``sim_joint`` boundary rule of the task registry.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from dataset_tools.rain_meta import RAIN_DIR
from rrs.core._optional import require
from rrs.core.errors import DatasetError


class SimJointReader:
    """Reads scene joints from MuJoCo states.

    Args:
        root: Dataset root with ``meta/rain/scene.xml``.
        spec_name: ``mjtState`` flag name the states were saved with.
    """

    def __init__(self, root: str | Path, spec_name: str) -> None:
        mujoco = require("mujoco")
        xml = Path(root) / RAIN_DIR / "scene.xml"
        if not xml.is_file():
            raise DatasetError(f"{xml} is missing: the sim_joint rule needs the scene MJCF")
        if not hasattr(mujoco.mjtState, spec_name):
            raise DatasetError(f"meta/rain extra.sim_state_spec={spec_name!r} is not a mjtState")
        self._mj = mujoco
        self.model = mujoco.MjModel.from_xml_path(str(xml))
        self.data = mujoco.MjData(self.model)
        self.spec = getattr(mujoco.mjtState, spec_name)
        self.size = int(mujoco.mj_stateSize(self.model, self.spec))

    def joint(self, states: NDArray[np.float64], name: str) -> NDArray[np.float64]:
        """Position of joint ``name`` (T,) (m or rad) for states (T, S)."""
        try:
            adr = int(self.model.joint(name).qposadr[0])
        except KeyError as exc:
            names = [self.model.joint(i).name for i in range(self.model.njnt)]
            raise DatasetError(f"joint {name!r} is not in the scene; joints: {names}") from exc
        states = np.asarray(states, dtype=np.float64)
        if states.ndim != 2 or states.shape[1] != self.size:
            raise DatasetError(
                f"label.sim_state has {states.shape[1:]} values per frame; the "
                f"scene's state has {self.size}"
            )
        out = np.empty(len(states))
        for t, s in enumerate(states):
            self._mj.mj_setState(self.model, self.data, s, self.spec)
            out[t] = self.data.qpos[adr]
        return out


def crossing(
    values: NDArray[Any], start: int, *, below: float | None, above: float | None
) -> int | None:
    """First frame >= ``start`` with ``values <= below`` (or ``>= above``); ``None`` if never."""
    v = np.asarray(values)[start:]
    hit = v <= below if below is not None else v >= (above if above is not None else np.inf)
    idx = np.flatnonzero(hit)
    return start + int(idx[0]) if idx.size else None
