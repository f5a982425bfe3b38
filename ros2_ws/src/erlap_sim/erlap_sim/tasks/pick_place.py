"""pick_place: carry a can into the bin."""

from __future__ import annotations

import numpy as np

from ..primitives import Workspace
from .base import (
    BIN_CENTER,
    BIN_INNER_HALF,
    BIN_WALL_TOP,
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


class PickPlace(Task):
    """Carry a can from the left of the table into the bin on the right and let go of it there."""
    name, scene, objects = 'pick_place', 'pick_place.xml', ('can',)
    elements = (movable('can', ROUND), place('bin', 'bin_pos'))
    carried_object = 'can'
    workspace = Workspace(low=(-0.15, -0.25, 0.8), high=(0.15, 0.25, 1.05))
    can_half_height = 0.035
    extra_layout = (('bin_pos', 3, 'm'),)

    def reset(self, model, data, rng):
        self.place(data, 'can', (rng.uniform(-0.08, 0.08), rng.uniform(-0.18, -0.08),
                                 TABLE_Z + self.can_half_height), 0.0)

    def in_bin(self, data) -> bool:
        return self.inside(self.pos(data, 'can'), BIN_CENTER, BIN_INNER_HALF, BIN_WALL_TOP)

    def dense_reward(self, data):
        # robosuite PickPlace stages: reach 0.1, grasp 0.35, lift 0.35 + 0.35 toward the bin; success 1
        p = self.pos(data, 'can')
        r_reach = 0.1 * tanh_reach(np.linalg.norm(self.grip(data) - p))
        grasped = self.grasped(data, self.carried_geoms)
        r_grasp = 0.35 if grasped else 0.0
        r_lift = 0.0
        if grasped and p[2] - self.can_half_height > TABLE_Z + 0.03:
            r_lift = 0.35 + 0.35 * tanh_reach(np.linalg.norm(p[:2] - BIN_CENTER))
        return 1.0 if self.success(data) else max(r_reach, r_grasp, r_lift)

    def success(self, data):
        return self.in_bin(data) and not self.grasped(data, self.carried_geoms)

    def extra_observation(self, data):
        return np.array([*BIN_CENTER, TABLE_Z])

    def oracle(self, env, obs):
        can, target = field(env, obs, 'can_pos'), field(env, obs, 'bin_pos')
        yield pose(env, GRASP, can, 0.0)
        yield pose(env, REACH, can + [0, 0, 0.12], 0.0)
        yield pose(env, RELEASE, [target[0], target[1], target[2] + 0.05], 0.0)
        yield pose(env, REACH, [target[0], target[1], target[2] + 0.2], 0.0)
