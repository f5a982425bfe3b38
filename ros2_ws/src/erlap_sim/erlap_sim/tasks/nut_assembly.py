"""nut_assembly: fit a square nut over a fixed peg, holding it by its handle."""

from __future__ import annotations

import math

import numpy as np

from ..primitives import Workspace
from .base import (
    ABSORBING_SUCCESS_REWARD,
    GRASP,
    NO_SYMMETRY,
    REACH,
    RELEASE,
    TABLE_Z,
    Task,
    field,
    movable,
    place,
    pose,
    quat_yaw,
    tanh_reach,
)


class NutAssembly(Task):
    """Fit a square nut (4 x 4 cm hole) over a round peg (r 1.2 cm, 10 cm high) fixed to the table,
    holding it by its handle; success when the nut rests low around the peg."""
    name, scene, objects = 'nut_assembly', 'nut_assembly.xml', ('nut',)
    elements = (movable('nut', NO_SYMMETRY), place('peg', 'peg_pos'))
    carried_object = 'nut'
    workspace = Workspace(low=(-0.2, -0.2, 0.8), high=(0.2, 0.2, 1.05))
    success_reward = ABSORBING_SUCCESS_REWARD    # its dense reward pays for holding short of the goal
    peg = np.array([0.0, 0.12])
    peg_top = TABLE_Z + 0.1
    handle_offset = 0.066       # handle centre from the ring centre, along the nut's x axis
    nut_half = 0.008
    extra_layout = (('peg_pos', 3, 'm'), ('nut_handle_pos', 3, 'm'))

    def reset(self, model, data, rng):
        self.place(data, 'nut', (rng.uniform(-0.1, 0.02), rng.uniform(-0.15, -0.06), TABLE_Z + self.nut_half),
                   rng.uniform(-math.pi / 4, math.pi / 4))

    def around_peg(self, data) -> bool:
        p = self.pos(data, 'nut')
        return bool(np.linalg.norm(p[:2] - self.peg) < 0.02 and p[2] < TABLE_Z + 0.03)

    def handle(self, data) -> np.ndarray:
        return data.xpos[self.body['nut']] + self.handle_offset * data.xmat[self.body['nut']].reshape(3, 3)[:, 0]

    def dense_reward(self, data):
        # stages: reach the handle 0.2, grasp 0.4, lifted toward the peg 0.4-0.7, over the peg 0.8
        if self.success(data):
            return 1.0
        p = self.pos(data, 'nut')
        grasped = self.grasped(data, self.carried_geoms)
        r = 0.2 * tanh_reach(np.linalg.norm(self.grip(data) - self.handle(data)))
        if grasped:
            r = 0.4
            if p[2] > TABLE_Z + 0.02:
                r = 0.4 + 0.3 * tanh_reach(np.linalg.norm(p[:2] - self.peg))
            if np.linalg.norm(p[:2] - self.peg) < 0.02 and p[2] < self.peg_top:
                r = 0.8
        return r

    def success(self, data):
        return self.around_peg(data) and not self.grasped(data, self.carried_geoms)

    def extra_observation(self, data):
        return np.array([*self.peg, self.peg_top, *self.handle(data)])

    def oracle(self, env, obs):
        handle, peg = field(env, obs, 'nut_handle_pos'), field(env, obs, 'peg_pos')
        yaw = quat_yaw(field(env, obs, 'nut_quat'))      # the handle's direction
        offset = self.handle_offset * np.array([math.cos(yaw), math.sin(yaw), 0.0])
        # fingers close across the handle: the gripper's finger axis (y at yaw 0) along the nut's y axis
        yield pose(env, GRASP, handle, yaw)
        yield pose(env, REACH, handle + [0, 0, 0.14], yaw)
        above = np.array([peg[0], peg[1], peg[2] + 0.03]) + offset
        yield pose(env, REACH, above, yaw)
        # down the peg until the ring is 1.5 cm above the table, then let go
        yield pose(env, RELEASE, [above[0], above[1], TABLE_Z + 0.015], yaw)
