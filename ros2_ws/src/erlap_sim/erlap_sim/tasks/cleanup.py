"""cleanup: clear the table, both cubes into the bin."""

from __future__ import annotations

import math

import numpy as np
from erlap_core.experience import MAX_EXECUTION_LENGTH

from ..primitives import Workspace
from .base import (
    ABSORBING_SUCCESS_REWARD,
    BIN_CENTER,
    BIN_INNER_HALF,
    BIN_WALL_TOP,
    GRASP,
    QUARTER_TURN,
    REACH,
    RELEASE,
    TABLE_Z,
    Task,
    box_yaw,
    field,
    movable,
    place,
    pose,
    tanh_reach,
)


class Cleanup(Task):
    """Clear the table: put both cubes into the bin. Dense reward: 0.5 per cube in the bin, plus the
    pick-and-place stages (reach, grasp, carry) of the next cube, scaled into the remaining half."""
    name, scene, objects = 'cleanup', 'cleanup.xml', ('cube_a', 'cube_b')
    elements = (movable('cube_a', QUARTER_TURN), movable('cube_b', QUARTER_TURN), place('bin', 'bin_pos'))
    workspace = Workspace(low=(-0.15, -0.25, 0.8), high=(0.15, 0.25, 1.05))
    # Two pick-and-place trips: the oracle's grasp, reach, release, reach, grasp, reach, release use 140 of
    # MAPLE's 150 control steps, no primitive to spare (the other tasks' oracles use 40-80). At 150, 7 of the
    # 9 failed evaluation episodes of a run at 91 % ended with one cube in the bin (BENCHMARKS.md, "Cleanup's cap L").
    max_execution_length = 210                   # the oracle's 7 primitives and 3 to spare
    # its dense reward pays for holding short of the goal; the goal's per-primitive value is a share of L
    success_reward = round(ABSORBING_SUCCESS_REWARD * MAX_EXECUTION_LENGTH / max_execution_length, 3)
    half = 0.02
    extra_layout = (('bin_pos', 3, 'm'),)
    # Its stages are the cubes in the bin, in either order. No "carried" stage: the propositions are read at
    # primitives' ends, and a release carries a grasped cube to the bin and drops it, so a stage
    # F(carried_a & F in_bin_a) went unmet by every such trip (0 progress on a cube in the bin).
    formula = 'F in_bin_a & F in_bin_b & F goal'

    def __init__(self, model):
        super().__init__(model)
        self.geoms = {b: self.geoms_of(b) for b in self.objects}

    def reset(self, model, data, rng):
        # two spots at least 7 cm apart on the left half of the table
        while True:
            a, b = rng.uniform((-0.08, -0.18), (0.08, -0.05), size=(2, 2))
            if np.linalg.norm(a - b) > 0.07:
                break
        self.place(data, 'cube_a', (*a, TABLE_Z + self.half), rng.uniform(-math.pi, math.pi))
        self.place(data, 'cube_b', (*b, TABLE_Z + self.half), rng.uniform(-math.pi, math.pi))

    def in_bin(self, data, body) -> bool:
        return (self.inside(self.pos(data, body), BIN_CENTER, BIN_INNER_HALF, BIN_WALL_TOP)
                and not self.grasped(data, self.geoms[body]))

    def dense_reward(self, data):
        if self.success(data):
            return 1.0
        done = [b for b in self.objects if self.in_bin(data, b)]
        todo = [b for b in self.objects if b not in done]
        grip = self.grip(data)
        stage = 0.0
        for body in todo:       # the best stage reached on any cube still to clear
            p = self.pos(data, body)
            grasped = self.grasped(data, self.geoms[body])
            r = 0.2 * tanh_reach(np.linalg.norm(grip - p))
            if grasped:
                r = 0.5
                if p[2] - self.half > TABLE_Z + 0.03:
                    r = 0.6 + 0.4 * tanh_reach(np.linalg.norm(p[:2] - BIN_CENTER))
            stage = max(stage, r)
        return 0.5 * len(done) + 0.5 * stage

    def propositions(self, data):
        true = {'goal'} if self.success(data) else set()
        return true | {f'in_bin_{tag}' for body, tag in (('cube_a', 'a'), ('cube_b', 'b')) if self.in_bin(data, body)}

    def success(self, data):
        return all(self.in_bin(data, b) for b in self.objects)

    def extra_observation(self, data):
        return np.array([*BIN_CENTER, TABLE_Z])

    def oracle(self, env, obs):
        target = field(env, obs, 'bin_pos')
        for k, body in enumerate(('cube_a', 'cube_b')):
            obs = env.observation            # the second cube may have been nudged by the first trip
            cube, quat = field(env, obs, f'{body}_pos'), field(env, obs, f'{body}_quat')
            yield pose(env, GRASP, cube, box_yaw(quat))
            yield pose(env, REACH, cube + [0, 0, 0.12], box_yaw(quat))
            spot = [target[0] + (0.04 if k == 0 else -0.04), target[1], target[2] + 0.06]
            yield pose(env, RELEASE, spot, 0.0)
            yield pose(env, REACH, [spot[0], spot[1], target[2] + 0.2], 0.0)
