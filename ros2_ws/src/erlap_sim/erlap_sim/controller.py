"""End-effector controller of the simulated arm: damped-least-squares IK onto joint position servos.

The primitives describe Cartesian waypoints for the grip site (position + yaw, the hand pointing
down). Once per control step the controller solves IK for the next waypoint on a kinematic copy of
the model, starting from the previously commanded configuration, and hands the result to MuJoCo's
joint position servos; MuJoCo then integrates all physics substeps of that control step in C
(``mj_step(..., nstep)``), so Python runs once per control step, never per physics substep.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np

ARM_JOINTS = tuple(f'joint{i}' for i in range(1, 8))
FINGER_JOINTS = ('finger_left', 'finger_right')
HOME_QPOS = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785])
FINGER_OPEN = 0.04     # m of travel per finger
FINGER_CLOSED = 0.0    # servo setpoint when closing: the force limit, not the position, stops the finger

# Hand pointing down: hand x -> world x, hand y -> world -y, hand z (approach) -> world -z.
_R_DOWN = np.diag([1.0, -1.0, -1.0])


def finger_qpos(model: mujoco.MjModel) -> np.ndarray:
    """The qpos addresses of the finger joints."""
    return np.array([model.jnt_qposadr[model.joint(n).id] for n in FINGER_JOINTS])


def gripper_width(data: mujoco.MjData, finger_qpos_addresses: np.ndarray) -> float:
    """Distance between the finger pads' inner faces (m)."""
    return float(data.qpos[finger_qpos_addresses].sum())


def yaw_rotation(yaw: float) -> np.ndarray:
    """World orientation of the downward-pointing hand turned by ``yaw`` about world z."""
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]) @ _R_DOWN


class ArmController:
    """Tracks grip-site waypoints with DLS IK and position servos; owns the arm's actuator commands."""

    def __init__(self, model: mujoco.MjModel, data: mujoco.MjData, control_period: float,
                 damping: float = 0.05, ik_iterations: int = 1, posture_gain: float = 0.2):
        self.model, self.data = model, data
        self.substeps = int(round(control_period / model.opt.timestep))
        if self.substeps < 1:
            raise ValueError('control period shorter than the physics timestep')
        self.damping, self.ik_iterations, self.posture_gain = damping, ik_iterations, posture_gain
        self._damping_eye = damping ** 2 * np.eye(6)
        self._eye7 = np.eye(7)
        self._kin = mujoco.MjData(model)   # kinematic scratch copy for IK
        joint_ids = [model.joint(n).id for n in ARM_JOINTS]
        self.arm_qpos = np.array([model.jnt_qposadr[j] for j in joint_ids])
        self.arm_dofs = np.array([model.jnt_dofadr[j] for j in joint_ids])
        self.joint_low = model.jnt_range[joint_ids, 0] + 1e-3
        self.joint_high = model.jnt_range[joint_ids, 1] - 1e-3
        self.finger_qpos = finger_qpos(model)
        self.arm_actuators = np.array([model.actuator(n).id for n in ARM_JOINTS])
        self.finger_actuators = np.array([model.actuator(n).id for n in FINGER_JOINTS])
        self.grip_site = model.site('grip').id
        self._jacp = np.zeros((3, model.nv))
        self._jacr = np.zeros((3, model.nv))
        self.q_cmd = HOME_QPOS.copy()
        self.finger_cmd = FINGER_OPEN

    # -- state --------------------------------------------------------------------------------
    def reset(self, qpos: np.ndarray = HOME_QPOS, finger: float = FINGER_OPEN) -> None:
        """Put the arm at ``qpos`` at rest with the servos holding it (call before mj_forward)."""
        self.data.qpos[self.arm_qpos] = qpos
        self.data.qpos[self.finger_qpos] = finger
        self.q_cmd = np.array(qpos, dtype=float)
        self.finger_cmd = finger
        self._apply()

    def sync(self) -> None:
        """Restart commands from the measured configuration (no windup after contact)."""
        self.q_cmd = self.data.qpos[self.arm_qpos].copy()

    def grip_pose(self) -> tuple[np.ndarray, float]:
        """Measured grip-site position (world, m) and yaw (rad)."""
        site = self.data.site(self.grip_site)
        xmat = site.xmat.reshape(3, 3)
        return site.xpos.copy(), math.atan2(xmat[1, 0], xmat[0, 0])

    def gripper_width(self) -> float:
        """Distance between the finger pads (m)."""
        return gripper_width(self.data, self.finger_qpos)

    # -- control ------------------------------------------------------------------------------
    def step(self, pos: np.ndarray, yaw: float, finger: float) -> None:
        """One control step: IK toward (pos, yaw), then track the joint angles it gives."""
        self.track(self._solve_ik(pos, yaw), finger)

    def track(self, q: np.ndarray, finger: float) -> None:
        """One control step toward joint angles ``q`` and finger opening ``finger``: set the servos and
        integrate all physics substeps."""
        self.q_cmd, self.finger_cmd = np.asarray(q, dtype=float), finger
        self._apply()
        mujoco.mj_step(self.model, self.data, nstep=self.substeps)

    def _apply(self) -> None:
        self.data.ctrl[self.arm_actuators] = self.q_cmd
        self.data.ctrl[self.finger_actuators] = self.finger_cmd

    def _solve_ik(self, pos: np.ndarray, yaw: float) -> np.ndarray:
        """Damped least squares from the last command, with a posture bias in the null space."""
        m, kin = self.model, self._kin
        q = self.q_cmd.copy()
        target_rot = yaw_rotation(yaw)
        for _ in range(self.ik_iterations):
            kin.qpos[self.arm_qpos] = q
            mujoco.mj_kinematics(m, kin)
            mujoco.mj_comPos(m, kin)
            mujoco.mj_jacSite(m, kin, self._jacp, self._jacr, self.grip_site)
            jac = np.vstack((self._jacp[:, self.arm_dofs], self._jacr[:, self.arm_dofs]))
            # orientation error: axis * sin(angle) of R_des R^T, in the world frame
            r = target_rot @ kin.site_xmat[self.grip_site].reshape(3, 3).T
            err = np.array([*(pos - kin.site_xpos[self.grip_site]),
                            0.5 * (r[2, 1] - r[1, 2]), 0.5 * (r[0, 2] - r[2, 0]), 0.5 * (r[1, 0] - r[0, 1])])
            pinv = jac.T @ np.linalg.inv(jac @ jac.T + self._damping_eye)
            dq = pinv @ err + (self._eye7 - pinv @ jac) @ (self.posture_gain * (HOME_QPOS - q))
            q = np.clip(q + dq, self.joint_low, self.joint_high)
        return q
