"""stack: put cube A onto cube B."""

from __future__ import annotations

import math

import numpy as np

from ..primitives import Workspace
from .base import (
    ABSORBING_SUCCESS_REWARD,
    GRASP,
    QUARTER_TURN,
    REACH,
    RELEASE,
    TABLE_Z,
    Task,
    box_yaw,
    field,
    movable,
    pose,
    tanh_reach,
)


class Stack(Task):
    """Stack cube A (half-size 2 cm) on cube B (2.5 cm), both placed within +-8 cm."""
    name, scene, objects = 'stack', 'stack.xml', ('cube_a', 'cube_b')
    elements = (movable('cube_a', QUARTER_TURN), movable('cube_b', QUARTER_TURN))
    carried_object = 'cube_a'
    workspace = Workspace(low=(-0.15, -0.15, 0.8), high=(0.15, 0.15, 1.05))
    success_reward = ABSORBING_SUCCESS_REWARD    # its dense reward pays for holding short of the goal

    def __init__(self, model):
        super().__init__(model)
        self.b_geoms = self.geoms_of('cube_b')
        self.half_a, self.half_b = 0.02, 0.025

    def reset(self, model, data, rng):
        while True:
            a, b = rng.uniform(-0.08, 0.08, size=2), rng.uniform(-0.08, 0.08, size=2)
            if np.linalg.norm(a - b) > 0.08:
                break
        self.place(data, 'cube_a', (a[0], a[1], TABLE_Z + self.half_a), rng.uniform(-math.pi, math.pi))
        self.place(data, 'cube_b', (b[0], b[1], TABLE_Z + self.half_b), rng.uniform(-math.pi, math.pi))

    def stacked(self, data) -> bool:
        a, b = self.pos(data, 'cube_a'), self.pos(data, 'cube_b')
        return (self.touching(data, self.carried_geoms, self.b_geoms) and a[2] > b[2] + self.half_b
                and not self.grasped(data, self.carried_geoms))

    def dense_reward(self, data):
        # robosuite Stack stages: reach 0.25 (+0.25 grasped), lift 1.0 (+0.5 toward B), stack 2.0
        a, b = self.pos(data, 'cube_a'), self.pos(data, 'cube_b')
        r_reach = 0.25 * tanh_reach(np.linalg.norm(self.grip(data) - a))
        if self.grasped(data, self.carried_geoms):
            r_reach += 0.25
        r_lift = 0.0
        if a[2] - self.half_a > TABLE_Z + 0.04:
            r_lift = 1.0 + 0.5 * tanh_reach(np.linalg.norm(a[:2] - b[:2]), scale=1.0)
        r_stack = 2.0 if self.stacked(data) else 0.0
        return max(r_reach, r_lift, r_stack) / 2.0

    def success(self, data):
        return self.stacked(data)

    def oracle(self, env, obs):
        a, qa = field(env, obs, 'cube_a_pos'), field(env, obs, 'cube_a_quat')
        b, qb = field(env, obs, 'cube_b_pos'), field(env, obs, 'cube_b_quat')
        yield pose(env, GRASP, a, box_yaw(qa))
        yield pose(env, REACH, a + [0, 0, 0.12], box_yaw(qa))
        # A's centre ends 2 + 2.5 cm above B's centre; release slightly above to drop it flat
        yield pose(env, RELEASE, b + [0, 0, 0.045 + 0.006], box_yaw(qb))
        yield pose(env, REACH, b + [0, 0, 0.15], box_yaw(qb))
