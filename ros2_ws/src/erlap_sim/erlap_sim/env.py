"""PrimitiveEnv: one simulated episode stream of a task, stepped one primitive at a time (no ROS).

Every request is validated before anything moves; a bad request raises PrimitiveError with a code of
erlap_msgs/PrimitiveResult and leaves the episode as it was. An episode ends in a terminal state on
success or when an object leaves the table; it is truncated at the cap L (a primitive that would push
the cumulative execution length past L is dropped, as MAPLE does).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from enum import IntEnum
from importlib import resources
from typing import Callable, Iterable

import mujoco
import numpy as np
from erlap_core.experience import LTL_GUIDANCE, TASK_CAP, StepOutcome

from . import primitives as prim
from .controller import FINGER_OPEN, HOME_QPOS, ArmController
from .ltl import Progression, parse, progress
from .tasks import TASKS, SceneElement, Task

CONTROL_PERIOD = 0.05          # s: 20 Hz control, 25 physics substeps of 2 ms
REWARD_MODES = ('dense', 'sparse')
# Every episode progresses the task's LTL formula and reports how far it got (StepOutcome.progress, which
# the evolver's rank progress reads). TRAPs: '<mode>+ltl' (LTL_GUIDANCE) also adds the progressed formula to
# the observation (a one-hot) and pays LTL_PROGRESS_REWARD over the episode as its subgoals are met, on top
# of the task's reward
LTL_PROGRESS_REWARD = 0.5


class ErrorCode(IntEnum):
    """Mirror of the erlap_msgs/PrimitiveResult constants (checked by a test)."""
    OK = 0
    UNKNOWN_SESSION = 1
    UNKNOWN_TYPE = 2
    WRONG_PARAM_COUNT = 3
    NON_FINITE_PARAM = 4
    OUT_OF_RANGE = 5
    EPISODE_OVER = 6
    CAP_EXCEEDED = 7
    CANCELED = 8
    INTERNAL_ERROR = 9
    UNKNOWN_TASK = 10
    BAD_REQUEST = 11
    ARM_BUSY = 12


class PrimitiveError(Exception):
    def __init__(self, code: ErrorCode, message: str):
        super().__init__(message)
        self.code, self.message = code, message


@dataclass(frozen=True)
class ObservationField:
    name: str
    start: int
    size: int
    frame: str
    unit: str


@dataclass(frozen=True)
class TaskSpec:
    task: str
    reward_mode: str
    observation_dim: int
    observation_layout: tuple[ObservationField, ...]
    primitives: tuple[prim.PrimitiveSpec, ...]
    max_execution_length: int
    control_period: float
    max_reward: float = 1.0
    elements: tuple[SceneElement, ...] = ()     # what primitives act on, located by observation fields
    success_reward: float = 0.0                 # the task's value of an absorbing success (Task.success_reward)


@dataclass
class EnvConfig:
    task: str = 'lift'
    reward_mode: str = 'dense'
    library: str = 'primitives'
    max_execution_length: int = TASK_CAP        # the cap L; TASK_CAP (0): the task's own
    primitive: prim.PrimitiveConfig = field(default_factory=prim.PrimitiveConfig)
    workspace: prim.Workspace | None = None     # None: the task's own workspace
    home_noise: float = 0.02                    # rad of uniform noise on the initial joint angles


def reward_mode_parts(reward_mode: str) -> tuple[str, bool]:
    """('dense' | 'sparse', whether the LTL guidance is on) of a reward mode such as 'sparse+ltl'."""
    if reward_mode.endswith(LTL_GUIDANCE):
        return reward_mode[:-len(LTL_GUIDANCE)], True
    return reward_mode, False


def task_class(name: str) -> type[Task]:
    """The Task class named ``name``; PrimitiveError(UNKNOWN_TASK) listing the known ones otherwise."""
    if name not in TASKS:
        raise PrimitiveError(ErrorCode.UNKNOWN_TASK, f'unknown task {name!r}; known: {", ".join(sorted(TASKS))}')
    return TASKS[name]


def resolve_cap(task: str, requested: int) -> int:
    """The cap L a session of ``task`` runs with: ``requested``, or the task's own where it asks TASK_CAP."""
    return task_class(task).max_execution_length if requested == TASK_CAP else requested


def scene_path(scene: str) -> str:
    return str(resources.files('erlap_sim') / 'assets' / scene)


class PrimitiveEnv:
    """A task's MuJoCo model and state, executing primitives of the library through the IK controller."""

    def __init__(self, config: EnvConfig | None = None, **overrides):
        config = config or EnvConfig()
        for key, value in overrides.items():
            setattr(config, key, value)
        task_cls = task_class(config.task)
        base_mode, ltl = reward_mode_parts(config.reward_mode)
        if base_mode not in REWARD_MODES:
            raise PrimitiveError(ErrorCode.BAD_REQUEST, f'unknown reward mode {config.reward_mode!r}; use dense '
                                 f'or sparse, either with {LTL_GUIDANCE} for the LTL guidance of TRAPs')
        if config.library not in prim.LIBRARIES:
            raise PrimitiveError(ErrorCode.BAD_REQUEST,
                                 f'unknown primitive library {config.library!r}; use {" or ".join(prim.LIBRARIES)}')
        if base_mode == 'dense' and not task_cls.dense:
            raise PrimitiveError(ErrorCode.BAD_REQUEST, f'task {config.task!r} has only a sparse reward')
        if config.max_execution_length < 0:
            raise PrimitiveError(ErrorCode.BAD_REQUEST, f'the cap L must be at least 1 (or {TASK_CAP}: the '
                                 f"task's own), not {config.max_execution_length}")
        config = replace(config, max_execution_length=resolve_cap(config.task, config.max_execution_length))
        self.config = config
        self.model = mujoco.MjModel.from_xml_path(scene_path(task_cls.scene))
        self.data = mujoco.MjData(self.model)
        self.task: Task = task_cls(self.model)
        self.base_reward_mode = base_mode
        self.progression = Progression(parse(self.task.formula))
        self.formula = self.progression.initial
        self.ltl_guidance = ltl
        self.workspace = config.workspace or self.task.workspace
        self.library = prim.make_library(self.workspace, config.primitive, config.library)
        self.controller = ArmController(self.model, self.data, CONTROL_PERIOD)
        self.spec = self._make_spec()
        self.episode_length = 0
        self.done = True
        self.seed = 0
        self._obs = np.zeros(self.spec.observation_dim, dtype=np.float32)

    # -- episode ------------------------------------------------------------------------------
    def reset(self, seed: int) -> np.ndarray:
        self.seed = int(seed)
        rng = np.random.default_rng(self.seed)
        mujoco.mj_resetData(self.model, self.data)
        noise = rng.uniform(-self.config.home_noise, self.config.home_noise, size=7)
        self.controller.reset(HOME_QPOS + noise, FINGER_OPEN)
        self.task.reset(self.model, self.data, rng)
        mujoco.mj_forward(self.model, self.data)
        self.settle()
        self.episode_length = 0
        self.done = False
        self.formula = self.progression.initial
        self._obs = self._observe()
        return self._obs.copy()

    def settle(self) -> None:
        """Let the objects settle on the table with the arm holding still (not charged to the episode)."""
        mujoco.mj_step(self.model, self.data, nstep=self.controller.substeps * 4)

    def validate(self, ptype: int, params) -> prim.PrimitiveSpec:
        """Check a request without executing it; raises PrimitiveError."""
        if ptype not in self.library:
            raise PrimitiveError(ErrorCode.UNKNOWN_TYPE,
                                 f'primitive type {ptype} is not in the {self.config.library!r} library '
                                 f'(types {sorted(self.library)})')
        spec = self.library[ptype]
        params = np.asarray(params, dtype=float)
        if params.shape != (spec.param_dim,):
            raise PrimitiveError(ErrorCode.WRONG_PARAM_COUNT,
                                 f'{spec.name} takes {spec.param_dim} parameters, got {params.size}')
        if not np.all(np.isfinite(params)):
            raise PrimitiveError(ErrorCode.NON_FINITE_PARAM, f'{spec.name} parameters contain NaN or inf: '
                                 f'{params.tolist()}')
        if np.any(np.abs(params) > 1.0 + 1e-6):
            raise PrimitiveError(ErrorCode.OUT_OF_RANGE,
                                 f'{spec.name} parameters must be normalized to [-1, 1], got {params.tolist()}')
        if self.done:
            raise PrimitiveError(ErrorCode.EPISODE_OVER, 'the episode is over; reset it first')
        return spec

    def step(self, ptype: int, params, on_control_step: Callable[[int, int], bool] | None = None) -> StepOutcome:
        """Execute one primitive. ``on_control_step(done, total)`` is called after every control step;
        returning False cancels (the episode then ends and PrimitiveError(CANCELED) is raised)."""
        spec = self.validate(ptype, params)
        l = spec.execution_length
        if self.episode_length + l > self.config.max_execution_length:
            self.done = True
            raise PrimitiveError(ErrorCode.CAP_EXCEEDED,
                                 f'{spec.name} (l={l}) would exceed the cap L={self.config.max_execution_length} '
                                 f'at {self.episode_length}; the episode is over')
        values = spec.denormalize(np.clip(np.asarray(params, dtype=float), -1.0, 1.0))
        ctrl = self.controller
        ctrl.sync()
        pos, yaw = ctrl.grip_pose()
        segments = prim.plan(spec, values, pos, yaw, ctrl.finger_cmd, self.config.primitive)
        done_steps = 0
        start_pos, start_yaw = pos, yaw
        for seg in segments:
            d_yaw = seg.yaw - start_yaw
            for k in range(1, seg.steps + 1):
                s = k / seg.steps
                s = s * s * (3.0 - 2.0 * s)        # cubic ease in/out
                ctrl.step(start_pos + s * (seg.pos - start_pos), start_yaw + s * d_yaw, seg.finger)
                done_steps += 1
                if on_control_step is not None and not on_control_step(done_steps, l):
                    self.done = True
                    self._obs = self._observe()
                    raise PrimitiveError(ErrorCode.CANCELED, f'{spec.name} canceled after {done_steps}/{l} '
                                         'control steps; the episode is over')
            if seg.steps:
                start_pos, start_yaw = seg.pos, seg.yaw
        if not np.all(np.isfinite(self.data.qpos)):
            self.done = True
            raise PrimitiveError(ErrorCode.INTERNAL_ERROR, 'simulation diverged; the episode is over')
        self.episode_length += l
        lost = not self.task.objects_in_scene(self.data)     # an object off the table ends the episode
        success = not lost and self.task.success(self.data)
        before = self.progress
        if success:
            # the goal meets the task, whichever stages the primitives' end states showed: a primitive can
            # carry and place in one (stack: grasp, then a release that drops cube A onto B, never "carried")
            self.formula = True
        elif not lost:                # a lost object ends the episode where its formula stood
            self.formula = progress(self.formula, self.task.propositions(self.data))
        reward = self._reward(success, lost, l, self.progress - before)
        # terminal (no bootstrap): the goal reached or an object lost, after which nothing can be earned;
        # truncated (bootstrap): the cap L, which the observation does not show (as in MAPLE)
        terminal = success or lost
        truncated = not terminal and self.episode_length >= self.config.max_execution_length
        self.done = terminal or truncated
        self._obs = self._observe()
        return StepOutcome(self._obs.copy(), float(reward), bool(success), bool(terminal), bool(truncated), l,
                           self.episode_length, physics_steps=l * ctrl.substeps, progress=self.progress)

    def _reward(self, success: bool, lost: bool, l: int, gained: float) -> float:
        """The reward of a primitive of length ``l`` that ended in the current state; with the LTL guidance,
        also the progress it ``gained`` along the task's formula."""
        cap = self.config.max_execution_length
        if self.base_reward_mode == 'sparse':
            reward = 1.0 if success else 0.0
        elif lost:
            reward = 0.0
        elif success:
            # the episode ends here; the goal would pay its maximum for the rest of the horizon
            reward = (cap - (self.episode_length - l)) / cap
        else:
            # the staged reward held for the primitive's l control steps, as a share of the horizon L:
            # an episode's return is the time average of the robosuite-style reward over L, so cheap
            # primitives cannot farm reward by hovering and finishing early always pays most
            reward = self.task.dense_reward(self.data) * l / cap
        if self.ltl_guidance:
            reward += LTL_PROGRESS_REWARD * gained
        return reward

    @property
    def progress(self) -> float:
        """How far this episode is along the task's formula, in [0, 1]."""
        return self.progression.progress_share(self.formula)

    @property
    def observation(self) -> np.ndarray:
        return self._obs.copy()

    # -- observation --------------------------------------------------------------------------
    def _observe(self) -> np.ndarray:
        pos, yaw = self.controller.grip_pose()
        parts = [pos, (math.cos(yaw), math.sin(yaw)), (self.controller.gripper_width(),)]
        for body in self.task.objects:
            bid = self.task.body[body]
            obj = self.data.xpos[bid]
            parts += [obj, self.data.xquat[bid], obj - pos]
        parts.append(self.task.extra_observation(self.data))
        if self.ltl_guidance:
            parts.append(np.eye(len(self.progression.states))[self.progression.index[self.formula]])
        return np.concatenate([np.asarray(p, dtype=np.float32).ravel() for p in parts])

    def _make_spec(self) -> TaskSpec:
        fields: list[ObservationField] = []

        def add(name, size, frame, unit):
            start = fields[-1].start + fields[-1].size if fields else 0
            fields.append(ObservationField(name, start, size, frame, unit))

        add('grip_pos', 3, 'world', 'm')
        add('grip_yaw_cos_sin', 2, '', '1')
        add('gripper_width', 1, '', 'm')
        for body in self.task.objects:
            add(f'{body}_pos', 3, 'world', 'm')
            add(f'{body}_quat', 4, 'world', '1')
            add(f'{body}_to_grip', 3, 'world', 'm')
        for name, size, unit in self.task.extra_layout:
            add(name, size, 'world', unit)
        if self.ltl_guidance:
            add('ltl_state', len(self.progression.states), '', '1')    # one-hot of the progressed formula
        dim = fields[-1].start + fields[-1].size
        bonus = LTL_PROGRESS_REWARD if self.ltl_guidance else 0.0
        return TaskSpec(self.config.task, self.config.reward_mode, dim, tuple(fields),
                        tuple(self.library.values()), self.config.max_execution_length, CONTROL_PERIOD,
                        max_reward=1.0 + bonus, elements=self.task.elements,
                        success_reward=self.task.success_reward)


Action = tuple[int, np.ndarray]
Policy = Callable[[PrimitiveEnv, np.ndarray], Iterable[Action]]   # (env, first observation) -> actions
