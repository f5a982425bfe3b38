"""Experience without ROS: what an executed primitive is, the environment protocol, and the episode loop.

``roll_out`` is the one loop that runs an episode, for the learner (Algorithm 1 lines 4-13) and for the
evolver's executions alike: it holds each transition until the next step shows whether the episode ended
after it, so the flags a transition carries into D (and the bag) are final.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable, Protocol

import numpy as np
from erlap_msgs.msg import PrimitiveResult, Transition

SOURCE_RL, SOURCE_SUCCESS, SOURCE_DEVELOPMENT = Transition.SOURCE_RL, Transition.SOURCE_SUCCESS, \
    Transition.SOURCE_DEVELOPMENT
SOURCES = (SOURCE_RL, SOURCE_SUCCESS, SOURCE_DEVELOPMENT)      # where a transition in D came from
SOURCE_EVALUATION = 'eval'     # evaluation episodes: their transitions are never emitted, never enter D
CAP_EXCEEDED = PrimitiveResult.CAP_EXCEEDED                     # the episode ended; nothing moved
LTL_GUIDANCE = '+ltl'       # a reward mode with this suffix adds TRAPs' LTL guidance (erlap_sim/ltl.py)
MAX_EXECUTION_LENGTH = 150  # the cap L on an episode's summed execution lengths (MAPLE's horizon), by default
TASK_CAP = 0                # as a cap L requested of a sim: the task's own (Task.max_execution_length)
# the populations' env steps per RL primitive (the paper's equal halves): the evolver executes no more than
# this, and the learner waits for an evolver that falls behind it (LearnerConfig.evolver_steps_per_rl_step)
EVOLVER_STEPS_PER_RL_STEP = 1.0
EXECUTION_MARK = '#'       # an evolver execution's episode id: <individual id>#<execution number>


def execution_id(individual_id: str, number: int) -> str:
    """The episode id of one execution of an individual (an RL sequence in P_s keeps its episode id)."""
    return f'{individual_id}{EXECUTION_MARK}{number}'


def sequence_of(episode_id: str) -> str:
    """The sequence an episode ran: the individual's id for an evolver execution, the episode id itself
    for an RL episode. An RL sequence and its later executions in the populations share it."""
    return episode_id.split(EXECUTION_MARK, 1)[0]


@dataclass(frozen=True)
class ActionSpace:
    """The discrete-continuous action space of Eq. 1: types a with parameter dimensions d_a."""
    types: tuple[int, ...]          # erlap_msgs Primitive type constants, in network output order
    param_dims: tuple[int, ...]     # d_a per type

    @property
    def n_types(self) -> int:
        return len(self.types)

    @property
    def max_dim(self) -> int:
        return max(self.param_dims)

    def index(self, ptype: int) -> int:
        return self.types.index(ptype)


@dataclass(frozen=True)
class EnvInfo:
    """What a client needs of a task spec: sizes of the spaces, lengths l, the cap L."""
    task: str
    reward_mode: str
    library: str
    obs_dim: int
    space: ActionSpace
    execution_lengths: tuple[int, ...]     # l per type, in space order
    max_execution_length: int
    success_reward: float = 0.0            # the task's value of an absorbing success (TaskSpec.success_reward)

    def length(self, ptype: int) -> int:
        return self.execution_lengths[self.space.index(ptype)]


@dataclass
class StepOutcome:
    observation: np.ndarray
    reward: float
    success: bool
    terminal: bool
    truncated: bool
    execution_length: int
    episode_length: int
    error_code: int = 0
    error_message: str = ''
    physics_steps: int = 0        # MuJoCo substeps the primitive ran (the sim reports it; 0 where unknown)
    progress: float = 0.0         # share of the task's LTL formula met so far this episode (0 where unknown)


class PrimitiveEnvironment(Protocol):
    def reset(self, seed: int) -> tuple[np.ndarray, EnvInfo]:
        """A new episode; a negative seed asks for the executor's next placement."""
        ...

    def step(self, ptype: int, params: np.ndarray,
             while_waiting: Callable[[], bool] | None = None) -> StepOutcome:
        """Execute one primitive. A remote env calls ``while_waiting()`` until the answer arrives or it
        returns False (nothing left to do); raises ConnectionError when the executor is unreachable."""
        ...


@dataclass
class Experience:
    """One executed primitive, as stored in D and published on /erlap/experience."""
    episode_id: str
    step: int
    state: np.ndarray
    ptype: int
    params: np.ndarray
    reward: float
    next_state: np.ndarray
    terminal: bool
    truncated: bool          # the episode ended here without a terminal state (cap, error, sequence over)
    success: bool
    execution_length: int
    source: str = SOURCE_RL

    @property
    def episode_end(self) -> bool:
        return self.terminal or self.truncated


@dataclass
class EpisodeRecord:
    """One executed episode: S_RL with its fitness f (Algorithm 1 lines 11-14), or an individual's run."""
    episode_id: str
    seed: int
    primitives: list[tuple[int, np.ndarray]] = field(default_factory=list)
    states: list[np.ndarray] = field(default_factory=list)     # the observation before each primitive
    fitness: float = 0.0
    success: bool = False
    execution_length: int = 0
    terminal: bool = False     # it ended by itself: the goal reached or an object lost (not at the cap L)
    failure: str = ''          # why the executor stopped answering or refused a primitive, if it did
    final_state: np.ndarray | None = None      # the observation after the last primitive
    progress: float = 0.0      # share of the task's LTL formula its primitives met (StepOutcome.progress)

    @property
    def lost(self) -> bool:
        """It ended by itself short of the goal: an object left the table."""
        return self.terminal and not self.success

    @property
    def progress_earned(self) -> float:
        """The share of the formula the populations credit: none for an execution that lost an object, which
        may have met most of the formula on its way (grasped, carried) and would otherwise rank high."""
        return 0.0 if self.lost else self.progress


Choose = Callable[[np.ndarray, int], 'tuple[int, np.ndarray] | None']


def roll_out(env: PrimitiveEnvironment, choose: Choose, emit: Callable[[Experience], None], episode_id: str,
             seed: int, source: str = SOURCE_RL, while_waiting: Callable[[], bool] | None = None,
             on_step: Callable[[StepOutcome], None] | None = None) -> EpisodeRecord:
    """Run one episode from ``env.reset(seed)``.

    ``choose(obs, execution_length)`` gives the next primitive, or None to stop (the next one would cross
    the cap L, the sequence is over). Every executed transition reaches ``emit`` exactly once, the last one
    closed (truncated) if the episode did not end by itself. A lost executor or a refused primitive ends
    the episode with ``failure`` set; what was executed is still emitted.
    """
    obs, _ = env.reset(seed)
    record = EpisodeRecord(episode_id, seed)
    pending: Experience | None = None
    while (choice := choose(obs, record.execution_length)) is not None:
        ptype, params = choice
        try:
            out = env.step(ptype, params, while_waiting)
        except ConnectionError as err:
            record.failure = str(err)
            break
        if out.error_code == CAP_EXCEEDED:
            break
        if out.error_code:
            record.failure = f'the executor refused a primitive (code {out.error_code}): {out.error_message}'
            break
        if pending is not None:
            emit(pending)
        pending = Experience(episode_id, len(record.primitives), obs, ptype, params, out.reward, out.observation,
                             out.terminal, out.truncated, out.success, out.execution_length, source)
        record.primitives.append((ptype, params))
        record.states.append(obs)
        record.fitness += out.reward        # Algorithm 1 line 12
        record.execution_length += out.execution_length
        record.success = record.success or out.success
        record.terminal = out.terminal
        record.progress = out.progress
        if on_step is not None:
            on_step(out)
        obs = out.observation
        if out.terminal or out.truncated:
            break
    if pending is not None:
        pending.truncated = pending.truncated or not pending.terminal    # close the episode: bootstrap
        emit(pending)
        record.final_state = obs
    return record
