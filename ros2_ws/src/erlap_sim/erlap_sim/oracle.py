"""Scripted oracles: closed-loop primitive policies written from the object poses in the observation.

They prove that each task is solvable with the primitive library (tests run them over many seeds)
and serve as demonstrations for rendering. They read only the observation and the task spec, like a
learner would.
"""

from __future__ import annotations

import math
from typing import Callable, Iterable, Iterator

import numpy as np

from . import primitives as prim
from .env import PrimitiveEnv, PrimitiveError, StepResult

Action = tuple[int, np.ndarray]
Policy = Callable[[PrimitiveEnv, np.ndarray], Iterable[Action]]   # (env, first observation) -> actions


def _field(env: PrimitiveEnv, obs: np.ndarray, name: str) -> np.ndarray:
    for f in env.spec.observation_layout:
        if f.name == name:
            return obs[f.start:f.start + f.size]
    raise KeyError(name)


def _box_yaw(quat: np.ndarray) -> float:
    """Yaw of a box about z, folded into [-pi/4, pi/4] (a square face every quarter turn)."""
    w, x, y, z = quat
    yaw = math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
    return (yaw + math.pi / 4) % (math.pi / 2) - math.pi / 4


def _pose(env: PrimitiveEnv, ptype: int, xyz, yaw: float) -> Action:
    spec = env.library[ptype]
    return ptype, spec.normalize(np.array([*xyz, yaw]))


def reach(env: PrimitiveEnv, obs: np.ndarray) -> Iterator[Action]:
    yield _pose(env, prim.REACH, _field(env, obs, 'target_pos'), 0.0)


def lift(env: PrimitiveEnv, obs: np.ndarray) -> Iterator[Action]:
    cube, quat = _field(env, obs, 'cube_pos'), _field(env, obs, 'cube_quat')
    yield _pose(env, prim.GRASP, cube, _box_yaw(quat))
    yield _pose(env, prim.REACH, cube + [0, 0, 0.12], _box_yaw(quat))


def stack(env: PrimitiveEnv, obs: np.ndarray) -> Iterator[Action]:
    a, qa = _field(env, obs, 'cube_a_pos'), _field(env, obs, 'cube_a_quat')
    b, qb = _field(env, obs, 'cube_b_pos'), _field(env, obs, 'cube_b_quat')
    yield _pose(env, prim.GRASP, a, _box_yaw(qa))
    yield _pose(env, prim.REACH, a + [0, 0, 0.12], _box_yaw(qa))
    # A's centre ends 2 + 2.5 cm above B's centre; release slightly above to drop it flat
    yield _pose(env, prim.RELEASE, b + [0, 0, 0.045 + 0.006], _box_yaw(qb))
    yield _pose(env, prim.REACH, b + [0, 0, 0.15], _box_yaw(qb))


def pick_place(env: PrimitiveEnv, obs: np.ndarray) -> Iterator[Action]:
    can, target = _field(env, obs, 'can_pos'), _field(env, obs, 'bin_pos')
    yield _pose(env, prim.GRASP, can, 0.0)
    yield _pose(env, prim.REACH, can + [0, 0, 0.12], 0.0)
    yield _pose(env, prim.RELEASE, [target[0], target[1], target[2] + 0.05], 0.0)
    yield _pose(env, prim.REACH, [target[0], target[1], target[2] + 0.2], 0.0)


def nut_assembly(env: PrimitiveEnv, obs: np.ndarray) -> Iterator[Action]:
    handle, quat, peg = _field(env, obs, 'nut_handle_pos'), _field(env, obs, 'nut_quat'), _field(env, obs, 'peg_pos')
    w, x, y, z = quat
    yaw = math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))     # the handle's direction
    offset = env.task.handle_offset * np.array([math.cos(yaw), math.sin(yaw), 0.0])
    # fingers close across the handle: the gripper's finger axis (y at yaw 0) along the nut's y axis
    yield _pose(env, prim.GRASP, handle, yaw)
    yield _pose(env, prim.REACH, handle + [0, 0, 0.14], yaw)
    above = np.array([peg[0], peg[1], peg[2] + 0.03]) + offset
    yield _pose(env, prim.REACH, above, yaw)
    # down the peg until the ring is 1.5 cm above the table, then let go
    yield _pose(env, prim.RELEASE, [above[0], above[1], 0.8 + 0.015], yaw)


def peg_insert(env: PrimitiveEnv, obs: np.ndarray) -> Iterator[Action]:
    peg, hole = _field(env, obs, 'peg_pos'), _field(env, obs, 'hole_pos')
    grip_above_center = 0.03                  # grasp the upper part of the 10 cm peg
    yield _pose(env, prim.GRASP, peg + [0, 0, grip_above_center], 0.0)
    yield _pose(env, prim.REACH, peg + [0, 0, 0.15], 0.0)
    yield _pose(env, prim.REACH, [hole[0], hole[1], hole[2] + 0.05 + 0.05 + grip_above_center + 0.02], 0.0)
    # down until the peg's bottom is 3 cm inside the hole, then let go
    yield _pose(env, prim.RELEASE, [hole[0], hole[1], hole[2] - 0.03 + 0.05 + grip_above_center], 0.0)


def cleanup(env: PrimitiveEnv, obs: np.ndarray) -> Iterator[Action]:
    target = _field(env, obs, 'bin_pos')
    for k, body in enumerate(('cube_a', 'cube_b')):
        obs = env.observation            # the second cube may have been nudged by the first trip
        cube, quat = _field(env, obs, f'{body}_pos'), _field(env, obs, f'{body}_quat')
        yield _pose(env, prim.GRASP, cube, _box_yaw(quat))
        yield _pose(env, prim.REACH, cube + [0, 0, 0.12], _box_yaw(quat))
        spot = [target[0] + (0.04 if k == 0 else -0.04), target[1], target[2] + 0.06]
        yield _pose(env, prim.RELEASE, spot, 0.0)
        yield _pose(env, prim.REACH, [spot[0], spot[1], target[2] + 0.2], 0.0)


def put_into_drawer(env: PrimitiveEnv, obs: np.ndarray) -> Iterator[Action]:
    cube, quat = _field(env, obs, 'cube_pos'), _field(env, obs, 'cube_quat')
    target = _field(env, obs, 'drawer_open_pos')
    yield _pose(env, prim.GRASP, cube, _box_yaw(quat))
    yield _pose(env, prim.REACH, cube + [0, 0, 0.15], _box_yaw(quat))
    yield _pose(env, prim.RELEASE, [target[0], target[1], target[2] + 0.09], 0.0)
    yield _pose(env, prim.REACH, [target[0], target[1] - 0.05, target[2] + 0.2], 0.0)


ORACLES = {'reach': reach, 'lift': lift, 'stack': stack, 'pick_place': pick_place, 'nut_assembly': nut_assembly, 'peg_insert': peg_insert, 'cleanup': cleanup, 'put_into_drawer': put_into_drawer}


def run_episode(env: PrimitiveEnv, seed: int, policy: Policy | None = None,
                on_control_step: Callable[[int, int], bool] | None = None) -> tuple[bool, float, list[Action]]:
    """Run ``policy`` (default: the task's oracle) for one episode; returns (success, return, executed
    actions). The episode stops at its end or at the first primitive the env refuses."""
    obs = env.reset(seed)
    plan = (policy or ORACLES[env.config.task])(env, obs)
    total, executed, success = 0.0, [], False
    for ptype, params in plan:
        try:
            result: StepResult = env.step(int(ptype), np.asarray(params, dtype=float), on_control_step)
        except PrimitiveError:
            break
        executed.append((ptype, params))
        total += result.reward
        success = result.success
        if env.done:
            break
    return success, total, executed
