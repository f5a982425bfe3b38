"""lift_can: pick up a standing can and raise it 4 cm above the table (the worked example of docs/tasks.md)."""

from __future__ import annotations

import math

import numpy as np

from ..primitives import Workspace
from .base import GRASP, REACH, ROUND, TABLE_Z, Task, field, movable, pose, tanh_reach


class LiftCan(Task):
    """Lift a can (radius 2.1 cm, 8 cm tall, placed within +-4 cm) until its bottom is 4 cm above the table."""
    name, scene, objects = 'lift_can', 'lift_can.xml', ('can',)
    elements = (movable('can', ROUND),)        # round: a gene's yaw stays a world yaw
    carried_object = 'can'
    workspace = Workspace(low=(-0.15, -0.15, 0.8), high=(0.15, 0.15, 1.0))
    half_height = 0.04
    lift_height = 0.04

    def reset(self, model, data, rng):
        xy = rng.uniform(-0.04, 0.04, size=2)
        self.place(data, 'can', (xy[0], xy[1], TABLE_Z + self.half_height), rng.uniform(-math.pi, math.pi))

    def dense_reward(self, data):
        # lift's stages: reach 1 - tanh(10 d), + 0.25 while grasped, 2.25 on success; scaled to at most 1
        if self.success(data):
            return 1.0
        reward = tanh_reach(np.linalg.norm(self.grip(data) - self.pos(data, 'can')))
        if self.grasped(data, self.carried_geoms):
            reward += 0.25
        return reward / 2.25

    def success(self, data):
        lifted = self.pos(data, 'can')[2] - self.half_height > TABLE_Z + self.lift_height
        return lifted and self.grasped(data, self.carried_geoms)

    def oracle(self, env, obs):
        can = field(env, obs, 'can_pos')
        yield pose(env, GRASP, can, 0.0)                        # any yaw closes on a can
        yield pose(env, REACH, can + [0, 0, 0.12], 0.0)
