"""What every task shares: the table, the Task base class, scene elements and the oracles' helpers.

A task names its scene file, its objects (free bodies whose pose the observation reports), its scene
elements (what a primitive can act on, see ``SceneElement``), its randomized placement, its staged dense
reward (robosuite-style, scaled to at most 1; the env pays it in proportion to each primitive's share of
the horizon L), its success test, and a scripted oracle that solves it from the observation alone.
Positions are world frame, metres; the table top is at z = 0.8.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Iterator

import mujoco
import numpy as np
from erlap_core.experience import MAX_EXECUTION_LENGTH
from erlap_core.geometry import GOAL, OBJECT, quat_yaw

from .. import primitives as prim
from ..controller import finger_qpos, gripper_width
from ..primitives import Workspace

if TYPE_CHECKING:
    from ..env import PrimitiveEnv

TABLE_Z = 0.8
# the bin of pick_place and cleanup (assets/bin.xml): inside its walls, x/y and height
BIN_CENTER = np.array([0.0, 0.15])
BIN_INNER_HALF = np.array([0.08, 0.07])
BIN_WALL_TOP = TABLE_Z + 0.05
# Two geoms touch when they are this close. MuJoCo's contact list alone flickers: a cube squeezed between
# the pads separates from them by ~20 microns for one 2 ms substep every ~40 ms, so a held cube tested at
# the wrong instant counted as dropped (9 % of lift's oracle episodes failed that way).
TOUCH_DISTANCE = 0.0005
# Closed fingers pressed onto an object from above touch it with both pads too: the pads are the fingertip
# boxes. Holding it keeps the pads apart by its width, 1.6 cm or more on every task (a wall of the nut;
# closed on nothing they stay within 0.5 mm). The formula's propositions count a grasp only with this gap.
HOLD_MIN_WIDTH = 0.005

QUARTER_TURN, NO_SYMMETRY, ROUND = math.pi / 2, 2 * math.pi, 0.0
# What staying at the goal is worth per primitive to a learner that treats a success as absorbing: the
# goal's dense reward (1 per control step) over a mean primitive of 20 control steps, as a share of the
# cap L = 150. To a gamma = 0.9 critic that adds 0.13 * 0.9 / (1 - 0.9) = 1.2 to every success.
ABSORBING_SUCCESS_REWARD = 0.13
Action = tuple[int, np.ndarray]


@dataclass(frozen=True)
class SceneElement:
    """A scene element a primitive can act on, as the TaskSpec describes it (erlap_msgs/SceneElement).

    ``yaw_period``: the element looks the same after this turn about z (a cube every quarter turn);
    NO_SYMMETRY (2 pi) for an element whose every yaw differs (the nut); ROUND (0) where yaw has no
    meaning (a can, a peg, a place)."""
    name: str
    kind: int
    position_field: str
    orientation_field: str = ''
    yaw_period: float = ROUND


def movable(body: str, yaw_period: float) -> SceneElement:
    """An object: its pose is the observation's ``<body>_pos`` and ``<body>_quat``."""
    return SceneElement(body, OBJECT, f'{body}_pos', f'{body}_quat', yaw_period)


def place(name: str, position_field: str) -> SceneElement:
    """A goal place (a bin, a hole, a peg, a drawer), fixed or seeded; no orientation."""
    return SceneElement(name, GOAL, position_field)


def tanh_reach(distance: float, scale: float = 10.0) -> float:
    return 1.0 - math.tanh(scale * distance)


def yaw_quat(yaw: float) -> np.ndarray:
    return np.array([math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)])


def box_yaw(quat: np.ndarray) -> float:
    """Yaw of a box about z, folded into [-pi/4, pi/4) (a square face every quarter turn)."""
    return (quat_yaw(quat) + math.pi / 4) % (math.pi / 2) - math.pi / 4


class Task:
    """Base class: subclasses name a scene, objects, elements, placement, reward stages, success, oracle."""

    name = ''
    scene = ''
    objects: tuple[str, ...] = ()
    elements: tuple[SceneElement, ...] = ()
    workspace = Workspace()
    sparse = True            # has a sparse variant
    dense = True             # has a dense variant
    extra_layout: tuple[tuple[str, int, str], ...] = ()   # (name, size, unit) of extra_observation
    # The cap L on an episode's summed execution lengths, unless a session asks for another. MAPLE's 150 (it
    # gives its long wipe task 300); a task whose oracle leaves fewer than 3 primitives to spare at 150 sets
    # more, since the learner cannot see how much of L is left (test_env: every oracle leaves 3).
    max_execution_length = MAX_EXECUTION_LENGTH
    # Per-primitive value of the goal state after a success, for the learner (TaskSpec.success_reward).
    # 0: a success is plain terminal. A task whose dense reward pays 0.8 or more for holding the object short
    # of the goal sets ABSORBING_SUCCESS_REWARD. An episode ends on success and is paid the share of L still
    # left, so finishing is worth most undiscounted; but a gamma = 0.9 critic bootstraps a state it can hold
    # (stack's lifted cube: up to 0.75 * (20 / 150) / (1 - 0.9) = 1.0) past a finish that pays 0.7-0.9.
    # At 0, nut_assembly held the nut on 2 seeds of 2, and stack held cube A.
    success_reward = 0.0
    # TRAPs: the task's skill as a formula of linear temporal logic (erlap_sim/ltl.py) over the propositions
    # that ``propositions`` finds true; ``goal`` is the task's success. A task with one object to carry names
    # it here and gets grasped (in the gripper) and carried (held 3 cm above where it was placed), and its
    # geoms as self.carried_geoms for grasped(data, geoms).
    formula = 'F(grasped & F(carried & F goal))'
    carried_object = ''
    carry_rise = 0.03

    def __init__(self, model: mujoco.MjModel):
        self.model = model
        self.body = {b: model.body(b).id for b in self.objects}
        self.free_qpos = {b: model.jnt_qposadr[model.body_jntadr[self.body[b]]] for b in self.objects}
        self.pads = (model.geom('left_pad').id, model.geom('right_pad').id)
        self.grip_site = model.site('grip').id
        self.finger_qpos = finger_qpos(model)
        self._fromto = np.zeros(6)
        self.rest_z: dict[str, float] = {}
        self.carried_geoms = self.geoms_of(self.carried_object) if self.carried_object else set()

    # -- helpers ------------------------------------------------------------------------------
    def geoms_of(self, body: str) -> set[int]:
        bid = self.model.body(body).id
        return {g for g in range(self.model.ngeom) if self.model.geom_bodyid[g] == bid}

    def place(self, data: mujoco.MjData, body: str, pos, yaw: float) -> None:
        adr = self.free_qpos[body]
        self.rest_z[body] = float(pos[2])
        data.qpos[adr:adr + 3] = pos
        data.qpos[adr + 3:adr + 7] = yaw_quat(yaw)

    def pos(self, data: mujoco.MjData, body: str) -> np.ndarray:
        return data.xpos[self.body[body]]

    def grip(self, data: mujoco.MjData) -> np.ndarray:
        return data.site_xpos[self.grip_site]

    def touching(self, data: mujoco.MjData, geoms_a: set[int], geoms_b: set[int]) -> bool:
        """Some geom of a is within TOUCH_DISTANCE of some geom of b (by distance, not the contact list)."""
        for a in geoms_a:
            for b in geoms_b:
                if mujoco.mj_geomDistance(self.model, data, a, b, TOUCH_DISTANCE, self._fromto) < TOUCH_DISTANCE:
                    return True
        return False

    @staticmethod
    def inside(p: np.ndarray, center, inner_half, top: float) -> bool:
        """p's x/y within center +- inner_half and below height top: in a bin, a drawer or a hole."""
        return bool(np.all(np.abs(p[:2] - center) < inner_half) and p[2] < top)

    def grasped(self, data: mujoco.MjData, geoms: set[int]) -> bool:
        """Both finger pads touch the object: robosuite's grasp test (the dense rewards' and successes')."""
        return self.touching(data, {self.pads[0]}, geoms) and self.touching(data, {self.pads[1]}, geoms)

    def held(self, data: mujoco.MjData, geoms: set[int]) -> bool:
        """Grasped with the object between the pads, which keeps them HOLD_MIN_WIDTH apart or more."""
        return self.grasped(data, geoms) and gripper_width(data, self.finger_qpos) >= HOLD_MIN_WIDTH

    @staticmethod
    def set_box_size(model: mujoco.MjModel, geom: int, half: float, density: float = 1000.0) -> None:
        """Resize a cube geom and keep its body's mass, inertia and collision bounds consistent (stale
        bounds made the broadphase skip contacts of a cube grown past its compiled size)."""
        model.geom_size[geom] = half
        model.geom_rbound[geom] = half * math.sqrt(3.0)
        model.geom_aabb[geom, 3:] = half
        body = model.geom_bodyid[geom]
        mass = density * (2 * half) ** 3
        model.body_mass[body] = mass
        model.body_inertia[body] = mass * (2 * half) ** 2 / 6.0

    def objects_in_scene(self, data: mujoco.MjData) -> bool:
        """Every object is still above the table area. False when one was knocked off or thrown by a
        contact blow-up (seen: a grasp pinching a cube edge against the table launched it upward)."""
        for body in self.objects:
            x, y, z = self.pos(data, body)
            if abs(x) > 0.6 or abs(y) > 0.6 or not TABLE_Z - 0.1 < z < TABLE_Z + 0.8:
                return False
        return True

    # -- interface ----------------------------------------------------------------------------
    def reset(self, model: mujoco.MjModel, data: mujoco.MjData, rng: np.random.Generator) -> None:
        raise NotImplementedError

    def dense_reward(self, data: mujoco.MjData) -> float:
        raise NotImplementedError

    def success(self, data: mujoco.MjData) -> bool:
        raise NotImplementedError

    def raised(self, data: mujoco.MjData, body: str) -> bool:
        """At least ``carry_rise`` above where it was placed."""
        return self.pos(data, body)[2] > self.rest_z.get(body, TABLE_Z) + self.carry_rise

    def propositions(self, data: mujoco.MjData) -> set[str]:
        """The propositions of ``formula`` that hold now. ``grasped`` means held: a press from above, which the
        dense rewards' grasp test counts, can lead nowhere, and P_s ranked by progress got stuck on one."""
        true = {'goal'} if self.success(data) else set()
        if self.carried_object and self.held(data, self.carried_geoms):
            true.add('grasped')
            if self.raised(data, self.carried_object):
                true.add('carried')
        return true

    def extra_observation(self, data: mujoco.MjData) -> np.ndarray:
        """Task-specific observation entries (e.g. a goal position); empty by default."""
        return np.zeros(0)

    def oracle(self, env: PrimitiveEnv, obs: np.ndarray) -> Iterator[Action]:
        """A scripted closed-loop solution from the observation alone (tests, renders, bench_open_loop)."""
        raise NotImplementedError


# -- oracle helpers: they read only the observation and the task spec, as a learner would -------------
def field(env: PrimitiveEnv, obs: np.ndarray, name: str) -> np.ndarray:
    for f in env.spec.observation_layout:
        if f.name == name:
            return obs[f.start:f.start + f.size]
    raise KeyError(name)


def pose(env: PrimitiveEnv, ptype: int, xyz, yaw: float) -> Action:
    """A reach/grasp/release to a physical pose, as the normalized action the env takes."""
    return ptype, env.library[ptype].normalize(np.array([*xyz, yaw]))


REACH, GRASP, RELEASE = prim.REACH, prim.GRASP, prim.RELEASE
