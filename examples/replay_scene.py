"""The demo scene as a physics-replay simulator (:class:`validators.replay.ReplaySimulator`).

:func:`open_scene` loads the MuJoCo scene a demo dataset stores (``meta/rain/scene.xml``)
and pairs it with the scene's EE-delta controller, so that ``rrs validate --replay`` can
execute label sets and ask the simulator whether their subtask happened.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from dataset_tools.rain_meta import RAIN_DIR, ActionSpace
from examples.controller import EEDeltaController, StepReport
from examples.sim import TabletopSim
from rrs.errors import DatasetError
from rrs.robot import RobotModel


class SceneReplay:
    """A :class:`TabletopSim` driven by an :class:`EEDeltaController`.

    Args:
        sim: The simulator (closed with this object).
        space: The dataset's action convention.
        robot: Arm kinematics (default: the Panda).
    """

    def __init__(self, sim: TabletopSim, space: ActionSpace, robot: RobotModel | None = None):
        self.sim = sim
        self.space = space
        self.robot = robot or RobotModel.panda()
        self._ctl = EEDeltaController(sim, self.robot, space)

    def get_state(self) -> NDArray[np.float64]:
        """The simulator state (S,), the layout of ``label.sim_state``."""
        return self.sim.get_state()

    def set_state(self, state: NDArray[np.float64]) -> None:
        """Restore ``state`` and restart the controller from the measured arm state."""
        self.sim.set_state(state)
        self._ctl.reset()

    def execute(self, actions: NDArray[np.float64]) -> list[StepReport]:
        """Execute EE-delta actions (T, 7); one report per action."""
        return self._ctl.run(actions)

    def subtask_done(self, action_type: str, target: str, obj: str = "") -> bool:
        """The simulator's success predicate (:meth:`TabletopSim.subtask_done`)."""
        return self.sim.subtask_done(action_type, target, obj)

    def close(self) -> None:
        """Free the simulator's GL contexts."""
        self.sim.close()

    def __enter__(self) -> SceneReplay:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def open_scene(root: Path, space: ActionSpace) -> SceneReplay:
    """The replay simulator of the scene stored with the dataset at ``root``.

    Raises:
        DatasetError: The dataset stores no ``meta/rain/scene.xml``.
    """
    import mujoco

    xml = Path(root) / RAIN_DIR / "scene.xml"
    if not xml.is_file():
        raise DatasetError(f"{root}: no {RAIN_DIR}/scene.xml; physics replay needs the scene")
    return SceneReplay(TabletopSim(model=mujoco.MjModel.from_xml_path(str(xml))), space)
