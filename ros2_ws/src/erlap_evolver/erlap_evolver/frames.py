"""Gene frames: what an individual's positional parameters are relative to (no ROS).

``world`` genes are the paper's: the normalized absolute parameters a primitive ran with. Replayed on a
fresh placement they act where the objects used to be. ``object`` genes (this project's default) store
each pose parameter (x, y, z, yaw) of a primitive relative to an anchor: a scene element the TaskSpec
lists (an object or a goal place) or the grip itself, and are decoded against the observation right
before the primitive runs, so a sequence that solved one placement acts on the objects of the next.

Everything comes from the task spec, nothing from task names: the elements with their observation fields
and yaw symmetry, the grip's pose fields, and which parameters are poses (named x, y, z, yaw). Positions
are stored in the anchor's yaw frame (m), yaw relative to the anchor's yaw folded by its symmetry (rad);
a round anchor, or one without orientation, keeps world axes and world yaw.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from erlap_core.geometry import OBJECT, quat_yaw

from .operators import Gene

WORLD_FRAME, OBJECT_FRAME = 'world', 'object'
GENE_FRAMES = (WORLD_FRAME, OBJECT_FRAME)
# nearest_xy: the element nearest the target in x/y when the primitive starts; nearest_xyz: in 3-D;
# grip_when_holding: nearest_xy, with the grip itself a candidate while an object is held
ANCHOR_RULES = ('nearest_xy', 'nearest_xyz', 'grip_when_holding')
GRIP = -1                        # the anchor index of the grip
GRIPPER_YAW_PERIOD = math.pi     # a parallel gripper looks the same after half a turn
POSE_NAMES = ('x', 'y', 'z', 'yaw')


def fold(angle: float, period: float) -> float:
    """``angle`` folded into [-period / 2, period / 2)."""
    return (angle + period / 2) % period - period / 2


def rotate_z(v: np.ndarray, angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([c * v[0] - s * v[1], s * v[0] + c * v[1], v[2]])


@dataclass(frozen=True)
class Anchor:
    name: str
    position: slice
    orientation: slice | None     # quaternion (w, x, y, z); None: yaw carries no meaning
    yaw_period: float
    movable: bool


@dataclass(frozen=True)
class PoseParameters:
    """Where a primitive type's pose parameters sit in its parameter vector, and their physical bounds."""
    xyz: tuple[int, int, int] | None    # indices of x, y, z (or None: the type has no target position)
    yaw: int | None
    low: np.ndarray
    high: np.ndarray


class SceneFrames:
    """The anchors of a task (its spec's elements, and the grip) and the pose parameters of its primitives.

    Built from an erlap_msgs/TaskSpec or the sim's own TaskSpec (the same fields), so a real-robot driver
    that reports its objects' poses in the observation gets the same genes.
    """

    def __init__(self, spec, rule: str = 'nearest_xy', hold_radius: float = 0.03):
        if rule not in ANCHOR_RULES:
            raise ValueError(f'unknown anchor_rule {rule!r}; use {", ".join(ANCHOR_RULES)}')
        self.rule, self.hold_radius = rule, hold_radius
        layout = {f.name: slice(int(f.start), int(f.start) + int(f.size)) for f in spec.observation_layout}

        def slot(name: str, size: int) -> slice:
            if name not in layout or layout[name].stop - layout[name].start != size:
                raise ValueError(f'the task spec has no {size}-value observation field {name!r}')
            return layout[name]

        self.grip_position, self.grip_yaw = slot('grip_pos', 3), slot('grip_yaw_cos_sin', 2)
        self.anchors = [Anchor(e.name, slot(e.position_field, 3),
                               slot(e.orientation_field, 4) if e.orientation_field and e.yaw_period > 0 else None,
                               float(e.yaw_period), int(e.kind) == OBJECT) for e in spec.elements]
        self.poses: dict[int, PoseParameters] = {}
        for p in spec.primitives:
            names = list(p.param_names)
            if not any(n in POSE_NAMES for n in names):
                continue                   # displacements (micro_move, atomic): already grip-relative
            xyz = tuple(names.index(n) for n in 'xyz') if all(n in names for n in 'xyz') else None
            self.poses[int(p.type)] = PoseParameters(xyz, names.index('yaw') if 'yaw' in names else None,
                                                     np.asarray(p.low, float), np.asarray(p.high, float))

    # -- anchors --------------------------------------------------------------------------------------
    def anchor_pose(self, index: int, obs: np.ndarray) -> tuple[np.ndarray, float]:
        """Position and yaw (folded by its symmetry; 0 where yaw has no meaning) of an anchor in ``obs``."""
        if index == GRIP:
            cos_sin = obs[self.grip_yaw]
            return obs[self.grip_position].astype(float), fold(math.atan2(cos_sin[1], cos_sin[0]),
                                                                GRIPPER_YAW_PERIOD)
        a = self.anchors[index]
        yaw = fold(quat_yaw(obs[a.orientation]), a.yaw_period) if a.orientation is not None else 0.0
        return obs[a.position].astype(float), yaw

    def outcome(self, obs: np.ndarray) -> np.ndarray:
        """Where an execution left the scene: every movable object's position, or the grip's if there is
        none (the behaviour that novelty compares)."""
        parts = [obs[a.position] for a in self.anchors if a.movable] or [obs[self.grip_position]]
        return np.concatenate(parts).astype(float)

    def holding(self, obs: np.ndarray) -> bool:
        grip = obs[self.grip_position]
        return any(a.movable and np.linalg.norm(obs[a.position] - grip) < self.hold_radius for a in self.anchors)

    def choose_anchor(self, target: np.ndarray, obs: np.ndarray) -> int:
        """The anchor of a primitive aimed at ``target``, by the rule, in the state where it starts."""
        candidates = list(range(len(self.anchors)))
        if self.rule == 'grip_when_holding' and self.holding(obs):
            candidates.append(GRIP)
        dims = 3 if self.rule == 'nearest_xyz' else 2
        distances = [np.linalg.norm(self.anchor_pose(k, obs)[0][:dims] - target[:dims]) for k in candidates]
        return candidates[int(np.argmin(distances))]

    # -- genes ----------------------------------------------------------------------------------------
    def encode(self, gene: Gene, obs: np.ndarray) -> Gene:
        """The gene with its pose parameters relative to its anchor in ``obs`` (the state it started from).
        Genes without pose parameters, flagged ones and tasks without elements stay as they are."""
        pose = self.poses.get(gene.ptype)
        if pose is None or gene.reinstantiate or not self.anchors:
            return gene
        values = pose.low + (np.asarray(gene.params, float) + 1.0) * 0.5 * (pose.high - pose.low)
        target = values[list(pose.xyz)] if pose.xyz else obs[self.grip_position].astype(float)
        anchor = self.choose_anchor(target, obs)
        origin, yaw = self.anchor_pose(anchor, obs)
        local = []
        if pose.xyz:
            local += list(rotate_z(target - origin, -yaw))
        if pose.yaw is not None:
            local.append(fold(values[pose.yaw] - yaw, 2 * math.pi))
        return Gene(gene.ptype, gene.params.copy(), False, anchor, np.asarray(local, np.float32))

    def decode(self, gene: Gene, obs: np.ndarray) -> np.ndarray:
        """Normalized parameters of the gene in ``obs``: its anchor's current pose applied to its local
        pose, clipped to the workspace. World genes decode to their own parameters."""
        if gene.anchor is None:
            return gene.params
        pose = self.poses[gene.ptype]
        origin, yaw = self.anchor_pose(gene.anchor, obs)
        values = pose.low + (np.asarray(gene.params, float) + 1.0) * 0.5 * (pose.high - pose.low)
        k = 0
        if pose.xyz:
            values[list(pose.xyz)] = origin + rotate_z(gene.local[:3].astype(float), yaw)
            k = 3
        if pose.yaw is not None:
            middle = 0.5 * (pose.low[pose.yaw] + pose.high[pose.yaw])
            values[pose.yaw] = middle + fold(yaw + float(gene.local[k]) - middle, GRIPPER_YAW_PERIOD)
        normalized = 2.0 * (values - pose.low) / (pose.high - pose.low) - 1.0
        return np.clip(normalized, -1.0, 1.0).astype(np.float32)

    def encode_sequence(self, genes: list[Gene], states: list[np.ndarray]) -> list[Gene]:
        return [self.encode(g, s) for g, s in zip(genes, states)]
