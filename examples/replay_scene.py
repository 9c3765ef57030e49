"""The demo scene as a physics-replay simulator (:class:`validators.replay.ReplaySimulator`).

:func:`open_scene` loads the MuJoCo scene a demo dataset stores (``meta/rain/scene.xml``)
into the simulator of its robot (``meta/rain`` robot entry: the Panda tabletop or the
SO-101 tabletop) and pairs it with the controller of its action space: the EE-delta
controller, or the joint position controller for joint-absolute actions (in the robot's
joint units, e.g. degrees for an SO-101), so that ``rrs validate --replay`` can execute
label sets and ask the simulator whether their subtask happened.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from dataset_tools.rain_meta import RAIN_DIR, ActionSpace, read_rain_meta
from examples.controller import EEDeltaController, StepReport
from examples.joint_controller import JointPositionController, JointStepReport
from examples.sim import TabletopSim
from rrs.core.errors import DatasetError
from rrs.core.robot import RobotModel
from rrs.core.robots import spec_from_dict
from validators.replay import LIFT_STEP, LIFT_STEPS, lift_actions


class SceneReplay:
    """A tabletop simulator driven by the controller of the dataset's action space.

    Args:
        sim: The simulator (:class:`TabletopSim` or a subclass; closed with this object).
        space: The dataset's action convention (``ee_delta`` or ``joint_absolute``).
        robot: Arm kinematics (default: the Panda).
        unit: Radians per joint-action unit (joint-absolute actions: 1 for rad,
            pi/180 for degrees).
    """

    def __init__(self, sim: TabletopSim, space: ActionSpace, robot: RobotModel | None = None,
                 *, unit: float = 1.0) -> None:  # fmt: skip
        self.sim = sim
        self.space = space
        self.robot = robot or RobotModel.panda()
        self._ctl: EEDeltaController | JointPositionController
        if space.kind == "joint_absolute":
            self._ctl = JointPositionController(sim, space, unit=unit, robot=self.robot)
        else:
            self._ctl = EEDeltaController(sim, self.robot, space)

    def get_state(self) -> NDArray[np.float64]:
        """The simulator state (S,), the layout of ``label.sim_state``."""
        return self.sim.get_state()

    def set_state(self, state: NDArray[np.float64]) -> None:
        """Restore ``state`` and restart the controller from the measured arm state."""
        self.sim.set_state(state)
        self._ctl.reset()

    def execute(self, actions: NDArray[np.float64]) -> list[StepReport] | list[JointStepReport]:
        """Execute actions (T, A) in the dataset's convention; one report per action."""
        return self._ctl.run(actions)

    def lift(self) -> None:
        """Raise the closed hand 6 cm (``LIFT_STEPS`` frames), the check after a grasp."""
        if isinstance(self._ctl, JointPositionController):
            self._ctl.lift(LIFT_STEP * LIFT_STEPS, LIFT_STEPS, gripper=self.space.gripper_closed)
        else:
            self._ctl.run(lift_actions(self.space))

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

    The ``meta/rain`` robot entry picks the scene (``so101``: :class:`So101Sim`, else the
    Panda tabletop), its joint units the joint-action scale.

    Raises:
        DatasetError: The dataset stores no ``meta/rain/scene.xml``.
    """
    import mujoco

    xml = Path(root) / RAIN_DIR / "scene.xml"
    if not xml.is_file():
        raise DatasetError(f"{root}: no {RAIN_DIR}/scene.xml; physics replay needs the scene")
    entry = read_rain_meta(root).robot
    spec = spec_from_dict(entry) if entry else None
    model = mujoco.MjModel.from_xml_path(str(xml))
    if spec is not None and spec.name == "so101":
        from examples.so101_sim import So101Sim

        return SceneReplay(So101Sim(model=model), space, RobotModel.from_spec(spec),
                           unit=float(np.pi / 180) if spec.joint_units == "deg" else 1.0)
    return SceneReplay(TabletopSim(model=model), space)
