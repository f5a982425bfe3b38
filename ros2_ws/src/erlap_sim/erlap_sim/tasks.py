"""Manipulation tasks: scene file, randomized placement, staged dense reward, sparse reward, success.

Rewards follow robosuite's staged shaping (reach -> grasp -> lift/place) scaled to at most 1; the env
pays it in proportion to each primitive's share of the horizon L (see PrimitiveEnv.step). The sparse
variant returns 1 on success and 0 otherwise. All positions are world frame,
metres; the table top is at z = 0.8.
"""

from __future__ import annotations

import math
import mujoco
import numpy as np

from .primitives import Workspace

TABLE_Z = 0.8
# the bin of pick_place and cleanup (assets/bin.xml): inside its walls, x/y and height
BIN_CENTER = np.array([0.0, 0.15])
BIN_INNER_HALF = np.array([0.08, 0.07])
BIN_WALL_TOP = TABLE_Z + 0.05


def _tanh_reach(distance: float, scale: float = 10.0) -> float:
    return 1.0 - math.tanh(scale * distance)


def _yaw_quat(yaw: float) -> np.ndarray:
    return np.array([math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)])


class Task:
    """Base class: subclasses name a scene, objects, placement, reward stages and success."""

    name = ''
    scene = ''
    objects: tuple[str, ...] = ()
    workspace = Workspace()
    sparse = True            # has a sparse variant
    dense = True             # has a dense variant

    def __init__(self, model: mujoco.MjModel):
        self.model = model
        self.body = {b: model.body(b).id for b in self.objects}
        self.free_qpos = {b: model.jnt_qposadr[model.body_jntadr[self.body[b]]] for b in self.objects}
        self.pads = (model.geom('left_pad').id, model.geom('right_pad').id)
        self.grip_site = model.site('grip').id

    # -- helpers ------------------------------------------------------------------------------
    def geoms_of(self, body: str) -> set[int]:
        bid = self.model.body(body).id
        return {g for g in range(self.model.ngeom) if self.model.geom_bodyid[g] == bid}

    def place(self, data: mujoco.MjData, body: str, pos, yaw: float) -> None:
        adr = self.free_qpos[body]
        data.qpos[adr:adr + 3] = pos
        data.qpos[adr + 3:adr + 7] = _yaw_quat(yaw)

    def pos(self, data: mujoco.MjData, body: str) -> np.ndarray:
        return data.xpos[self.body[body]]

    def grip(self, data: mujoco.MjData) -> np.ndarray:
        return data.site_xpos[self.grip_site]

    @staticmethod
    def touching(data: mujoco.MjData, geoms_a: set[int], geoms_b: set[int]) -> bool:
        for c in data.contact[:data.ncon]:
            g1, g2 = c.geom1, c.geom2
            if (g1 in geoms_a and g2 in geoms_b) or (g2 in geoms_a and g1 in geoms_b):
                return True
        return False

    @staticmethod
    def inside(p: np.ndarray, center, inner_half, top: float) -> bool:
        """p's x/y within center +- inner_half and below height top: in a bin, a drawer or a hole."""
        return bool(np.all(np.abs(p[:2] - center) < inner_half) and p[2] < top)

    def grasped(self, data: mujoco.MjData, geoms: set[int]) -> bool:
        """Both finger pads touch the object: robosuite's grasp test."""
        return (self.touching(data, {self.pads[0]}, geoms) and self.touching(data, {self.pads[1]}, geoms))

    @staticmethod
    def set_box_size(model: mujoco.MjModel, geom: int, half: float, density: float = 1000.0) -> None:
        """Resize a cube geom and keep its body's mass and inertia consistent."""
        model.geom_size[geom] = half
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

    def extra_observation(self, data: mujoco.MjData) -> np.ndarray:
        """Task-specific observation entries (e.g. a goal position); empty by default."""
        return np.zeros(0)

    extra_layout: tuple[tuple[str, int, str], ...] = ()   # (name, size, unit) of extra_observation


class Lift(Task):
    """Lift a cube (half-size 2.0-2.2 cm, placed within +-3 cm) until its bottom is 4 cm above the table."""
    name, scene, objects = 'lift', 'lift.xml', ('cube',)
    workspace = Workspace(low=(-0.15, -0.15, 0.8), high=(0.15, 0.15, 1.0))
    lift_height = 0.04

    def __init__(self, model):
        super().__init__(model)
        self.cube_geoms = self.geoms_of('cube')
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
        reward = _tanh_reach(np.linalg.norm(self.grip(data) - self.pos(data, 'cube')))
        if self.grasped(data, self.cube_geoms):
            reward += 0.25
        return reward / 2.25

    def success(self, data):
        # held, not just high: a grasp that pinches the cube's edge against the table can make MuJoCo's
        # contact solver throw it upward, which robosuite's height-only test would count
        return self.lifted(data) and self.grasped(data, self.cube_geoms)


class Stack(Task):
    """Stack cube A (half-size 2 cm) on cube B (2.5 cm), both placed within +-8 cm."""
    name, scene, objects = 'stack', 'stack.xml', ('cube_a', 'cube_b')
    workspace = Workspace(low=(-0.15, -0.15, 0.8), high=(0.15, 0.15, 1.05))

    def __init__(self, model):
        super().__init__(model)
        self.a_geoms, self.b_geoms = self.geoms_of('cube_a'), self.geoms_of('cube_b')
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
        return (self.touching(data, self.a_geoms, self.b_geoms) and a[2] > b[2] + self.half_b
                and not self.grasped(data, self.a_geoms))

    def dense_reward(self, data):
        # robosuite Stack stages: reach 0.25 (+0.25 grasped), lift 1.0 (+0.5 toward B), stack 2.0
        a, b = self.pos(data, 'cube_a'), self.pos(data, 'cube_b')
        r_reach = 0.25 * _tanh_reach(np.linalg.norm(self.grip(data) - a))
        if self.grasped(data, self.a_geoms):
            r_reach += 0.25
        r_lift = 0.0
        if a[2] - self.half_a > TABLE_Z + 0.04:
            r_lift = 1.0 + 0.5 * _tanh_reach(np.linalg.norm(a[:2] - b[:2]), scale=1.0)
        r_stack = 2.0 if self.stacked(data) else 0.0
        return max(r_reach, r_lift, r_stack) / 2.0

    def success(self, data):
        return self.stacked(data)


class PickPlace(Task):
    """Carry a can from the left of the table into the bin on the right and let go of it there."""
    name, scene, objects = 'pick_place', 'pick_place.xml', ('can',)
    workspace = Workspace(low=(-0.15, -0.25, 0.8), high=(0.15, 0.25, 1.05))
    can_half_height = 0.035

    def __init__(self, model):
        super().__init__(model)
        self.can_geoms = self.geoms_of('can')

    def reset(self, model, data, rng):
        self.place(data, 'can', (rng.uniform(-0.08, 0.08), rng.uniform(-0.18, -0.08),
                                 TABLE_Z + self.can_half_height), 0.0)

    def in_bin(self, data) -> bool:
        return self.inside(self.pos(data, 'can'), BIN_CENTER, BIN_INNER_HALF, BIN_WALL_TOP)

    def dense_reward(self, data):
        # robosuite PickPlace stages: reach 0.1, grasp 0.35, lift 0.35 + 0.35 toward the bin; success 1
        p = self.pos(data, 'can')
        r_reach = 0.1 * _tanh_reach(np.linalg.norm(self.grip(data) - p))
        grasped = self.grasped(data, self.can_geoms)
        r_grasp = 0.35 if grasped else 0.0
        r_lift = 0.0
        if grasped and p[2] - self.can_half_height > TABLE_Z + 0.03:
            r_lift = 0.35 + 0.35 * _tanh_reach(np.linalg.norm(p[:2] - BIN_CENTER))
        return 1.0 if self.success(data) else max(r_reach, r_grasp, r_lift)

    def success(self, data):
        return self.in_bin(data) and not self.grasped(data, self.can_geoms)

    extra_layout = (('bin_pos', 3, 'm'),)

    def extra_observation(self, data):
        return np.array([*BIN_CENTER, TABLE_Z])


class Reach(Task):
    """Bring the grip point within 3 cm of a target drawn in a 20 x 20 x 10 cm box above the table.

    No objects: the learner's learning test uses it as a task a policy can solve in a few CPU minutes.
    """
    name, scene, objects = 'reach', 'reach.xml', ()
    workspace = Workspace(low=(-0.15, -0.15, 0.8), high=(0.15, 0.15, 1.0))
    tolerance = 0.03
    extra_layout = (('target_pos', 3, 'm'), ('target_to_grip', 3, 'm'))

    def __init__(self, model):
        super().__init__(model)
        self.target_site = model.site('target').id

    def reset(self, model, data, rng):
        model.site_pos[self.target_site] = (*rng.uniform(-0.1, 0.1, size=2), TABLE_Z + rng.uniform(0.05, 0.15))

    def target(self) -> np.ndarray:
        return self.model.site_pos[self.target_site]

    def distance(self, data) -> float:
        return float(np.linalg.norm(self.grip(data) - self.target()))

    def dense_reward(self, data):
        return 1.0 if self.success(data) else _tanh_reach(self.distance(data))

    def success(self, data):
        return self.distance(data) < self.tolerance

    def extra_observation(self, data):
        return np.concatenate([self.target(), self.target() - self.grip(data)])


class PutIntoDrawer(Task):
    """Put the cube into the open drawer of a cabinet (sparse reward only, as in the paper's PID task).

    The drawer slides on a joint; each seed pulls it out by 10-13 cm, so the open part moves."""
    name, scene, objects = 'put_into_drawer', 'drawer.xml', ('cube',)
    workspace = Workspace(low=(-0.15, -0.2, 0.8), high=(0.15, 0.25, 1.05))
    dense = False
    half = 0.02
    cabinet_front_y = 0.17           # the housing's open face
    drawer_inner_half = 0.067        # inside the drawer walls
    wall_top = TABLE_Z + 0.006 + 0.054

    def __init__(self, model):
        super().__init__(model)
        self.cube_geoms = self.geoms_of('cube')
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
        return self.in_drawer(data) and not self.grasped(data, self.cube_geoms)

    extra_layout = (('drawer_open_pos', 3, 'm'), ('drawer_opening', 1, 'm'))

    def extra_observation(self, data):
        """The middle of the drawer's exposed part (in front of the housing), and how far it is open."""
        c = self.drawer_center(data)
        back = min(c[1] + self.drawer_inner_half, self.cabinet_front_y)
        front = c[1] - self.drawer_inner_half
        return np.array([c[0], (front + back) / 2, TABLE_Z, self.opening(data)])


class Cleanup(Task):
    """Clear the table: put both cubes into the bin. Dense reward: 0.5 per cube in the bin, plus the
    pick-and-place stages (reach, grasp, carry) of the next cube, scaled into the remaining half."""
    name, scene, objects = 'cleanup', 'cleanup.xml', ('cube_a', 'cube_b')
    workspace = Workspace(low=(-0.15, -0.25, 0.8), high=(0.15, 0.25, 1.05))
    half = 0.02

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
            r = 0.2 * _tanh_reach(np.linalg.norm(grip - p))
            if grasped:
                r = 0.5
                if p[2] - self.half > TABLE_Z + 0.03:
                    r = 0.6 + 0.4 * _tanh_reach(np.linalg.norm(p[:2] - BIN_CENTER))
            stage = max(stage, r)
        return 0.5 * len(done) + 0.5 * stage

    def success(self, data):
        return all(self.in_bin(data, b) for b in self.objects)

    extra_layout = (('bin_pos', 3, 'm'),)

    def extra_observation(self, data):
        return np.array([*BIN_CENTER, TABLE_Z])


class PegInsert(Task):
    """Insert a round peg (r 1.3 cm, 10 cm long) at least 2 cm deep into the 4 x 4 cm hole of a block."""
    name, scene, objects = 'peg_insert', 'peg_insert.xml', ('peg',)
    workspace = Workspace(low=(-0.15, -0.2, 0.8), high=(0.15, 0.2, 1.05))
    hole = np.array([0.0, 0.12])
    hole_half = 0.02
    block_top = TABLE_Z + 0.05
    peg_half = 0.05
    depth = 0.02

    def __init__(self, model):
        super().__init__(model)
        self.peg_geoms = self.geoms_of('peg')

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
        grasped = self.grasped(data, self.peg_geoms)
        r = 0.2 * _tanh_reach(np.linalg.norm(self.grip(data) - p))
        if grasped:
            r = 0.4
            bottom = self.peg_bottom(data)
            if bottom[2] > TABLE_Z + 0.01:
                r = 0.4 + 0.3 * _tanh_reach(np.linalg.norm(bottom[:2] - self.hole))
            if self.inside(bottom, self.hole, self.hole_half, self.block_top):
                r = 0.8
        return r

    def success(self, data):
        return self.inserted(data)

    extra_layout = (('hole_pos', 3, 'm'),)

    def extra_observation(self, data):
        return np.array([*self.hole, self.block_top])


class NutAssembly(Task):
    """Fit a square nut (4 x 4 cm hole) over a round peg (r 1.2 cm, 10 cm high) fixed to the table,
    holding it by its handle; success when the nut rests low around the peg."""
    name, scene, objects = 'nut_assembly', 'nut_assembly.xml', ('nut',)
    workspace = Workspace(low=(-0.2, -0.2, 0.8), high=(0.2, 0.2, 1.05))
    peg = np.array([0.0, 0.12])
    peg_top = TABLE_Z + 0.1
    handle_offset = 0.066       # handle centre from the ring centre, along the nut's x axis
    nut_half = 0.008

    def __init__(self, model):
        super().__init__(model)
        self.nut_geoms = self.geoms_of('nut')

    def reset(self, model, data, rng):
        self.place(data, 'nut', (rng.uniform(-0.1, 0.02), rng.uniform(-0.15, -0.06), TABLE_Z + self.nut_half),
                   rng.uniform(-math.pi / 4, math.pi / 4))

    def around_peg(self, data) -> bool:
        p = self.pos(data, 'nut')
        return bool(np.linalg.norm(p[:2] - self.peg) < 0.02 and p[2] < TABLE_Z + 0.03)

    def handle(self, data) -> np.ndarray:
        return data.xpos[self.body['nut']] + self.handle_offset * data.xmat[self.body['nut']].reshape(3, 3)[:, 0]

    def dense_reward(self, data):
        # stages: reach the handle 0.2, grasp 0.4, lifted toward the peg 0.4-0.7, over the peg 0.8
        if self.success(data):
            return 1.0
        p = self.pos(data, 'nut')
        grasped = self.grasped(data, self.nut_geoms)
        r = 0.2 * _tanh_reach(np.linalg.norm(self.grip(data) - self.handle(data)))
        if grasped:
            r = 0.4
            if p[2] > TABLE_Z + 0.02:
                r = 0.4 + 0.3 * _tanh_reach(np.linalg.norm(p[:2] - self.peg))
            if np.linalg.norm(p[:2] - self.peg) < 0.02 and p[2] < self.peg_top:
                r = 0.8
        return r

    def success(self, data):
        return self.around_peg(data) and not self.grasped(data, self.nut_geoms)

    extra_layout = (('peg_pos', 3, 'm'), ('nut_handle_pos', 3, 'm'))

    def extra_observation(self, data):
        return np.array([*self.peg, self.peg_top, *self.handle(data)])


TASKS: dict[str, type[Task]] = {t.name: t for t in (Reach, Lift, Stack, PickPlace, NutAssembly, PegInsert, Cleanup, PutIntoDrawer)}
