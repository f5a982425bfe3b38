"""put_into_drawer: put a cube into a drawer pulled out by a random amount (sparse reward only)."""

from __future__ import annotations

import math

import numpy as np

from ..primitives import Workspace
from .base import GRASP, QUARTER_TURN, REACH, RELEASE, TABLE_Z, Task, box_yaw, field, movable, place, pose


class PutIntoDrawer(Task):
    """Put the cube into the open drawer of a cabinet (sparse reward only, as in the paper's PID task).

    The drawer slides on a joint; each seed pulls it out by 10-13 cm, so the open part moves."""
    name, scene, objects = 'put_into_drawer', 'drawer.xml', ('cube',)
    elements = (movable('cube', QUARTER_TURN), place('drawer', 'drawer_open_pos'))
    carried_object = 'cube'
    workspace = Workspace(low=(-0.15, -0.2, 0.8), high=(0.15, 0.25, 1.05))
    dense = False
    half = 0.02
    cabinet_front_y = 0.17           # the housing's open face
    drawer_inner_half = 0.067        # inside the drawer walls
    wall_top = TABLE_Z + 0.006 + 0.054
    extra_layout = (('drawer_open_pos', 3, 'm'), ('drawer_opening', 1, 'm'))

    def __init__(self, model):
        super().__init__(model)
        self.drawer_body = model.body('drawer').id
        self.drawer_qpos = model.jnt_qposadr[model.joint('drawer').id]

    def reset(self, model, data, rng):
        data.qpos[self.drawer_qpos] = -rng.uniform(0.10, 0.13)
        self.place(data, 'cube', (rng.uniform(-0.06, 0.06), rng.uniform(-0.15, -0.06), TABLE_Z + self.half),
                   rng.uniform(-math.pi, math.pi))

    def drawer_center(self, data) -> np.ndarray:
        return data.xpos[self.drawer_body]

    def opening(self, data) -> float:
        return float(-data.qpos[self.drawer_qpos])

    def in_drawer(self, data) -> bool:
        return self.inside(self.pos(data, 'cube'), self.drawer_center(data)[:2], self.drawer_inner_half,
                           self.wall_top)

    def success(self, data):
        return self.in_drawer(data) and not self.grasped(data, self.carried_geoms)

    def extra_observation(self, data):
        """The middle of the drawer's exposed part (in front of the housing), and how far it is open."""
        c = self.drawer_center(data)
        back = min(c[1] + self.drawer_inner_half, self.cabinet_front_y)
        front = c[1] - self.drawer_inner_half
        return np.array([c[0], (front + back) / 2, TABLE_Z, self.opening(data)])

    def oracle(self, env, obs):
        cube, quat = field(env, obs, 'cube_pos'), field(env, obs, 'cube_quat')
        target = field(env, obs, 'drawer_open_pos')
        yield pose(env, GRASP, cube, box_yaw(quat))
        yield pose(env, REACH, cube + [0, 0, 0.15], box_yaw(quat))
        yield pose(env, RELEASE, [target[0], target[1], target[2] + 0.09], 0.0)
        yield pose(env, REACH, [target[0], target[1] - 0.05, target[2] + 0.2], 0.0)
