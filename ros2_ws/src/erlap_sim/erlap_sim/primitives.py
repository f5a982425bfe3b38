"""The parameterized primitive library (paper, "Parameterized Primitive Building").

Parameters arrive normalized to [-1, 1] and are mapped linearly onto physical bounds: the task's
workspace for absolute targets, small displacement bounds for micro-move and atomic. Each primitive
expands into waypoint segments of control steps whose total is its execution length l.

| primitive  | parameters                          | l  |
|------------|-------------------------------------|----|
| reach      | x, y, z, yaw                        | 20 |
| grasp      | x, y, z, yaw, then close            | 20 |
| release    | x, y, z, yaw, then open             | 20 |
| open       | yaw                                 | 1  |
| micro_move | dx, dy, dz in +-1 mm, dyaw in +-2 deg | 2  |
| atomic     | dx, dy, dz, gripper (flat SAC only) | 1  |
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .controller import FINGER_CLOSED, FINGER_OPEN

REACH, GRASP, RELEASE, OPEN, MICRO_MOVE, ATOMIC = range(6)
NAMES = {REACH: 'reach', GRASP: 'grasp', RELEASE: 'release', OPEN: 'open',
         MICRO_MOVE: 'micro_move', ATOMIC: 'atomic'}
LIBRARIES = {'primitives': (REACH, GRASP, RELEASE, OPEN, MICRO_MOVE), 'atomic': (ATOMIC,)}


@dataclass(frozen=True)
class Workspace:
    """Box the absolute primitives may target (world frame, m) and the yaw range (rad)."""
    low: tuple[float, float, float] = (-0.2, -0.2, 0.80)
    high: tuple[float, float, float] = (0.2, 0.2, 1.05)
    yaw: tuple[float, float] = (-math.pi / 2, math.pi / 2)


@dataclass(frozen=True)
class PrimitiveConfig:
    """Execution lengths and displacement bounds; defaults are the paper's."""
    reach_length: int = 20
    grasp_length: int = 20
    release_length: int = 20
    open_length: int = 1
    micro_move_length: int = 2
    atomic_length: int = 1
    micro_move_max_displacement: float = 0.001        # m
    micro_move_max_rotation: float = math.radians(2)  # rad
    atomic_max_displacement: float = 0.05             # m per control step
    approach_height: float = 0.06                     # grasp/release come down from this far above

    def __post_init__(self):
        if min(self.grasp_length, self.release_length) < 3:
            raise ValueError('grasp and release need at least 3 control steps (approach, descend, act)')
        if min(self.reach_length, self.open_length, self.micro_move_length, self.atomic_length) < 1:
            raise ValueError('every execution length must be at least 1')


@dataclass(frozen=True)
class PrimitiveSpec:
    type: int
    name: str
    param_names: tuple[str, ...]
    param_units: tuple[str, ...]
    low: np.ndarray = field(repr=False)
    high: np.ndarray = field(repr=False)
    execution_length: int = 1

    @property
    def param_dim(self) -> int:
        return len(self.param_names)

    def denormalize(self, params: np.ndarray) -> np.ndarray:
        """Map normalized [-1, 1] parameters onto [low, high]."""
        return self.low + (np.asarray(params, dtype=float) + 1.0) * 0.5 * (self.high - self.low)

    def normalize(self, values: np.ndarray) -> np.ndarray:
        """Inverse of denormalize (used by scripted oracles), clipped to [-1, 1]."""
        x = 2.0 * (np.asarray(values, dtype=float) - self.low) / (self.high - self.low) - 1.0
        return np.clip(x, -1.0, 1.0)


def make_library(workspace: Workspace, config: PrimitiveConfig, library: str) -> dict[int, PrimitiveSpec]:
    """The primitive specs of ``library`` ('primitives' or 'atomic') for one task's workspace."""
    pose_low = np.array([*workspace.low, workspace.yaw[0]])
    pose_high = np.array([*workspace.high, workspace.yaw[1]])
    pose_names, pose_units = ('x', 'y', 'z', 'yaw'), ('m', 'm', 'm', 'rad')
    dm, dr, da = config.micro_move_max_displacement, config.micro_move_max_rotation, config.atomic_max_displacement
    every = {
        REACH: PrimitiveSpec(REACH, 'reach', pose_names, pose_units, pose_low, pose_high, config.reach_length),
        GRASP: PrimitiveSpec(GRASP, 'grasp', pose_names, pose_units, pose_low, pose_high, config.grasp_length),
        RELEASE: PrimitiveSpec(RELEASE, 'release', pose_names, pose_units, pose_low, pose_high,
                               config.release_length),
        OPEN: PrimitiveSpec(OPEN, 'open', ('yaw',), ('rad',), pose_low[3:], pose_high[3:], config.open_length),
        MICRO_MOVE: PrimitiveSpec(MICRO_MOVE, 'micro_move', ('dx', 'dy', 'dz', 'dyaw'), pose_units,
                                  np.array([-dm, -dm, -dm, -dr]), np.array([dm, dm, dm, dr]),
                                  config.micro_move_length),
        ATOMIC: PrimitiveSpec(ATOMIC, 'atomic', ('dx', 'dy', 'dz', 'gripper'), ('m', 'm', 'm', '1'),
                              np.array([-da, -da, -da, -1.0]), np.array([da, da, da, 1.0]),
                              config.atomic_length),
    }
    if library not in LIBRARIES:
        raise KeyError(library)
    return {t: every[t] for t in LIBRARIES[library]}


@dataclass(frozen=True)
class Segment:
    """``steps`` control steps moving the grip site from where the previous segment ended to
    (pos, yaw) along a smooth (cubic ease) path, with the fingers commanded to ``finger``."""
    steps: int
    pos: np.ndarray
    yaw: float
    finger: float


def plan(spec: PrimitiveSpec, values: np.ndarray, pos: np.ndarray, yaw: float, finger: float,
         config: PrimitiveConfig) -> list[Segment]:
    """Expand a primitive with physical parameters ``values`` from the current grip pose into segments."""
    l = spec.execution_length
    if spec.type == REACH:
        target = values[:3]
        move = max(1, l - max(1, l // 5))            # last fifth settles on the target
        return [Segment(move, target, values[3], finger), Segment(l - move, target, values[3], finger)]
    if spec.type in (GRASP, RELEASE):
        target = values[:3]
        above = target + np.array([0.0, 0.0, config.approach_height])
        act = max(1, l // 4)                          # last quarter closes / opens the fingers
        descend = max(1, (l - act) * 2 // 5)
        approach = max(1, l - act - descend)
        # grasp opens on the way (it needs room around the object); release keeps holding until the end
        carry = FINGER_OPEN if spec.type == GRASP else finger
        final = FINGER_CLOSED if spec.type == GRASP else FINGER_OPEN
        return [Segment(approach, above, values[3], carry), Segment(descend, target, values[3], carry),
                Segment(act, target, values[3], final)]
    if spec.type == OPEN:
        return [Segment(l, pos, values[0], FINGER_OPEN)]
    if spec.type == MICRO_MOVE:
        return [Segment(l, pos + values[:3], yaw + values[3], finger)]
    if spec.type == ATOMIC:
        width = FINGER_CLOSED + (values[3] + 1.0) * 0.5 * (FINGER_OPEN - FINGER_CLOSED)
        return [Segment(l, pos + values[:3], yaw, width)]
    raise KeyError(spec.type)
