"""lift: pick up a cube and raise it 4 cm above the table."""

from __future__ import annotations

import math

import numpy as np

from ..primitives import Workspace
from .base import GRASP, QUARTER_TURN, REACH, TABLE_Z, Task, box_yaw, field, movable, pose, tanh_reach


class Lift(Task):
    """Lift a cube (half-size 2.0-2.2 cm, placed within +-3 cm) until its bottom is 4 cm above the table."""
    name, scene, objects = 'lift', 'lift.xml', ('cube',)
    elements = (movable('cube', QUARTER_TURN),)
    carried_object = 'cube'
    workspace = Workspace(low=(-0.15, -0.15, 0.8), high=(0.15, 0.15, 1.0))
    lift_height = 0.04

    def __init__(self, model):
        super().__init__(model)
        self.cube_geom = model.geom('cube').id
        self.half = 0.021

    def reset(self, model, data, rng):
        self.half = rng.uniform(0.020, 0.022)
        self.set_box_size(model, self.cube_geom, self.half)
        xy = rng.uniform(-0.03, 0.03, size=2)
        self.place(data, 'cube', (xy[0], xy[1], TABLE_Z + self.half), rng.uniform(-math.pi, math.pi))

    def lifted(self, data) -> bool:
        return self.pos(data, 'cube')[2] - self.half > TABLE_Z + self.lift_height

    def dense_reward(self, data):
        # robosuite Lift: reach 1 - tanh(10 d) + 0.25 while grasped; 2.25 on success; scaled to max 1
        if self.success(data):
            return 1.0
        reward = tanh_reach(np.linalg.norm(self.grip(data) - self.pos(data, 'cube')))
        if self.grasped(data, self.carried_geoms):
            reward += 0.25
        return reward / 2.25

    def success(self, data):
        # held, not just high: a grasp that pinches the cube's edge against the table can make MuJoCo's
        # contact solver throw it upward, which robosuite's height-only test would count
        return self.lifted(data) and self.grasped(data, self.carried_geoms)

    def oracle(self, env, obs):
        cube, quat = field(env, obs, 'cube_pos'), field(env, obs, 'cube_quat')
        yield pose(env, GRASP, cube, box_yaw(quat))
        yield pose(env, REACH, cube + [0, 0, 0.12], box_yaw(quat))
