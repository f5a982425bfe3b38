"""peg_insert: insert a round peg into the square hole of a block."""

from __future__ import annotations

import numpy as np

from ..primitives import Workspace
from .base import (
    ABSORBING_SUCCESS_REWARD,
    GRASP,
    REACH,
    RELEASE,
    ROUND,
    TABLE_Z,
    Task,
    field,
    movable,
    place,
    pose,
    tanh_reach,
)


class PegInsert(Task):
    """Insert a round peg (r 1.3 cm, 10 cm long) at least 2 cm deep into the 4 x 4 cm hole of a block."""
    name, scene, objects = 'peg_insert', 'peg_insert.xml', ('peg',)
    elements = (movable('peg', ROUND), place('hole', 'hole_pos'))
    carried_object = 'peg'
    workspace = Workspace(low=(-0.15, -0.2, 0.8), high=(0.15, 0.2, 1.05))
    success_reward = ABSORBING_SUCCESS_REWARD    # its dense reward pays for holding short of the goal
    hole = np.array([0.0, 0.12])
    hole_half = 0.02
    block_top = TABLE_Z + 0.05
    peg_half = 0.05
    depth = 0.02
    extra_layout = (('hole_pos', 3, 'm'),)

    def reset(self, model, data, rng):
        self.place(data, 'peg', (rng.uniform(-0.08, 0.08), rng.uniform(-0.15, -0.06), TABLE_Z + self.peg_half), 0.0)

    def peg_bottom(self, data) -> np.ndarray:
        """Centre of the peg's lower face (the peg may tilt)."""
        axis = data.xmat[self.body['peg']].reshape(3, 3)[:, 2]
        low = self.pos(data, 'peg') - self.peg_half * axis
        high = self.pos(data, 'peg') + self.peg_half * axis
        return low if low[2] < high[2] else high

    def inserted(self, data) -> bool:
        return self.inside(self.peg_bottom(data), self.hole, self.hole_half, self.block_top - self.depth)

    def dense_reward(self, data):
        # stages: reach 0.2, grasp 0.4, lifted and carried toward the hole 0.4-0.7, partly inserted 0.8
        if self.success(data):
            return 1.0
        p = self.pos(data, 'peg')
        grasped = self.grasped(data, self.carried_geoms)
        r = 0.2 * tanh_reach(np.linalg.norm(self.grip(data) - p))
        if grasped:
            r = 0.4
            bottom = self.peg_bottom(data)
            if bottom[2] > TABLE_Z + 0.01:
                r = 0.4 + 0.3 * tanh_reach(np.linalg.norm(bottom[:2] - self.hole))
            if self.inside(bottom, self.hole, self.hole_half, self.block_top):
                r = 0.8
        return r

    def success(self, data):
        return self.inserted(data)

    def extra_observation(self, data):
        return np.array([*self.hole, self.block_top])

    def oracle(self, env, obs):
        peg, hole = field(env, obs, 'peg_pos'), field(env, obs, 'hole_pos')
        grip_above_center = 0.03                  # grasp the upper part of the 10 cm peg
        yield pose(env, GRASP, peg + [0, 0, grip_above_center], 0.0)
        yield pose(env, REACH, peg + [0, 0, 0.15], 0.0)
        yield pose(env, REACH, [hole[0], hole[1], hole[2] + 0.05 + 0.05 + grip_above_center + 0.02], 0.0)
        # down until the peg's bottom is 3 cm inside the hole, then let go
        yield pose(env, RELEASE, [hole[0], hole[1], hole[2] - 0.03 + 0.05 + grip_above_center], 0.0)
