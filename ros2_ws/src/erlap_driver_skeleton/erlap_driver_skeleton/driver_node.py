"""A skeleton driver for a real arm: the sim node's interfaces, with MuJoCo as the robot's digital twin.

A driver for a real arm fills in two protocols, ``Arm`` (one joint command per control period, the
measured joints) and ``Perception`` (the objects' poses), and returns them from ``connect``. The rest is
the sim node's, unchanged: validation and error codes, sessions, action feedback and cancel, the
primitives' plans and IK, the reward rule, and the task module's reward, success and LTL propositions,
judged on a MuJoCo copy of the scene that mirrors what the arm and the perception measure after every
control step.

Here ``connect`` returns ``LoopbackArm``, which closes the loop through a second MuJoCo world instead of
hardware, so that tests/test_driver_contract.py runs against this node end to end:

    ros2 run erlap_driver_skeleton driver_node --ros-args -r __ns:=/my_arm
    ERLAP_DRIVER_NAMESPACE=/my_arm ERLAP_DRIVER_SESSION=arm scripts/test tests/test_driver_contract.py -n 0

One arm serves every session (the learner's and the evolver's), one episode at a time (``lease.py``):
each session has a twin of its own, and a reset waits its turn (``ARM_BUSY``) while another session's
episode runs.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Protocol

import mujoco
import numpy as np
from erlap_msgs.msg import PrimitiveResult
from erlap_sim.controller import ArmController
from erlap_sim.env import CONTROL_PERIOD, EnvConfig, ErrorCode, PrimitiveEnv, PrimitiveError
from erlap_sim.sim_node import SimNode
from erlap_sim.sim_node import main as serve

from .lease import ArmLease

# answers after which a session's episode is over and the arm free for the next session
ENDS_EPISODE = {ErrorCode.EPISODE_OVER, ErrorCode.CAP_EXCEEDED, ErrorCode.CANCELED, ErrorCode.INTERNAL_ERROR}


class Arm(Protocol):
    def home(self, seed: int) -> None:
        """Move to the home pose with the gripper open, and have the scene set up for placement ``seed``."""

    def command(self, q: np.ndarray, finger: float, period: float) -> None:
        """Track the 7 arm joint angles ``q`` (rad) and finger opening ``finger`` (m per finger) for one
        control period of ``period`` s; return when it has passed. Safety limits apply here."""

    def measured(self) -> tuple[np.ndarray, np.ndarray]:
        """The 7 measured arm joint angles (rad) and the 2 finger positions (m)."""


class Perception(Protocol):
    def poses(self) -> dict[str, np.ndarray]:
        """Each object's world pose as position (m) then quaternion (w x y z), 7 values."""


class TwinController(ArmController):
    """The controller the env drives: the IK solution goes to the arm instead of the servos, and what the
    arm and the perception measure is written into the twin's MuJoCo state (kinematics only: nothing is
    simulated)."""

    def __init__(self, model, data, arm: Arm, perception: Perception, free_qpos: dict[str, int]):
        super().__init__(model, data, CONTROL_PERIOD)
        self.arm, self.perception, self.free_qpos = arm, perception, free_qpos

    def track(self, q: np.ndarray, finger: float) -> None:
        self.q_cmd, self.finger_cmd = np.asarray(q, dtype=float), finger
        self.arm.command(self.q_cmd, finger, CONTROL_PERIOD)
        self.mirror()

    def mirror(self) -> None:
        q, fingers = self.arm.measured()
        self.data.qpos[self.arm_qpos], self.data.qpos[self.finger_qpos] = q, fingers
        for body, pose in self.perception.poses().items():
            adr = self.free_qpos[body]
            self.data.qpos[adr:adr + 7] = pose
        mujoco.mj_forward(self.model, self.data)

    def sync_after_home(self) -> None:
        """After a reset moved the arm: mirror it, and command from where it stands."""
        self.mirror()
        self.q_cmd = self.data.qpos[self.arm_qpos].copy()


class TwinEnv(PrimitiveEnv):
    """PrimitiveEnv with the robot behind it: a reset homes the arm and reads the scene."""

    def __init__(self, config: EnvConfig, arm: Arm, perception: Perception):
        super().__init__(config)
        self.controller = TwinController(self.model, self.data, arm, perception, self.task.free_qpos)

    def settle(self) -> None:
        """Nothing: the twin is not simulated; the arm's home() leaves the real scene at rest."""

    def reset(self, seed: int) -> np.ndarray:
        super().reset(seed)             # the twin's task state for this seed (sizes, LTL formula)
        self.controller.arm.home(self.seed)
        self.controller.sync_after_home()
        self._obs = self._observe()
        return self._obs.copy()


class LoopbackArm:
    """Arm and Perception of a second MuJoCo world of the same task: the stand-in for hardware."""

    def __init__(self, config: EnvConfig):
        self.world = PrimitiveEnv(replace(config))
        self.ctrl = self.world.controller

    def home(self, seed: int) -> None:
        self.world.reset(seed)

    def command(self, q: np.ndarray, finger: float, period: float) -> None:
        self.ctrl.track(q, finger)

    def measured(self) -> tuple[np.ndarray, np.ndarray]:
        data = self.world.data
        return data.qpos[self.ctrl.arm_qpos].copy(), data.qpos[self.ctrl.finger_qpos].copy()

    def poses(self) -> dict[str, np.ndarray]:
        task, data = self.world.task, self.world.data
        return {body: data.qpos[adr:adr + 7].copy() for body, adr in task.free_qpos.items()}


class DriverNode(SimNode):
    """The sim node's interfaces over ``connect``'s robot, shared by the sessions one episode at a time."""

    def __init__(self):
        super().__init__()
        # s without a request after which a session's client counts as gone: it loses the arm or its turn
        self.declare_parameter('arm_idle_timeout', 30.0)
        self.lease = ArmLease(float(self.get_parameter('arm_idle_timeout').value))
        self.robot: tuple[Arm, Perception] | None = None
        self.robot_task = ''

    def connect(self, config: EnvConfig) -> tuple[Arm, Perception]:
        """The robot, once: a real driver returns its arm's and its perception's clients here."""
        loopback = LoopbackArm(config)
        return loopback, loopback

    def make_env(self, config: EnvConfig) -> PrimitiveEnv:
        if self.robot is None:
            self.robot, self.robot_task = self.connect(config), config.task
        elif config.task != self.robot_task:
            raise PrimitiveError(ErrorCode.BAD_REQUEST, f'this arm is set up for {self.robot_task!r}, '
                                 f'not {config.task!r}')
        return TwinEnv(config, *self.robot)

    def admit(self, session: str) -> None:
        holder = self.lease.acquire(session)
        if holder is not None:
            raise PrimitiveError(ErrorCode.ARM_BUSY, f'the arm is busy with session {holder!r}; reset again soon')

    def after_step(self, session: str, result: PrimitiveResult) -> None:
        if result.terminal or result.truncated or result.error_code in ENDS_EPISODE:
            self.lease.release(session)
        else:
            self.lease.heard(session)


def main(args=None):
    serve(args, DriverNode)


if __name__ == '__main__':
    main()
