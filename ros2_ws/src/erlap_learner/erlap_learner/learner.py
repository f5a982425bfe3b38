"""The RL side of ERLAP without ROS: episodes (Algorithm 1 lines 4-14), replay, training, state, evaluation.

The learner talks to an environment through erlap_core's ``PrimitiveEnvironment``: ``erlap_sim.embedded``
runs the MuJoCo core in-process (evaluation, tests); the learner node provides one over the sim node's
StepPrimitive service. Training overlaps primitive execution: while a remote primitive runs, the learner
spends its update budget (the update-to-data ratio) instead of waiting.
"""

from __future__ import annotations

import threading
import time
from collections import deque
from dataclasses import asdict, dataclass, field, fields
from typing import Callable

import numpy as np
from erlap_core.experience import (
    EVOLVER_STEPS_PER_RL_STEP,
    SOURCE_EVALUATION,
    SOURCE_RL,
    ActionSpace,
    EnvInfo,
    EpisodeRecord,
    Experience,
    PrimitiveEnvironment,
    roll_out,
)

from . import checkpoint
from .replay import SAMPLING_MODES, ReplayBuffer
from .sac import HierarchicalSAC, SACConfig, absorbing_value
from .td3 import TD3, TD3Config

# the agents the learner can train: hierarchical SAC (ERLAP, MAPLE, flat SAC on the atomic library) and TD3
ALGORITHMS = ('sac', 'td3')
Agent = HierarchicalSAC | TD3
# How far the evolver's transitions may trail their share of the RL primitives before the learner waits for
# them (a few of its executions), and how long it may stay silent before the learner goes on without it
# (stopped, restarting, or its share used up at a lower steps_per_rl_step than the learner's).
EVOLVER_LAG = 100
EVOLVER_SILENCE = 5.0      # s; the sim's evolver sends a transition every ~0.1 s, a real arm's every few s
EVOLVER_POLL = 0.05        # s the learner idles, serving its callbacks, between checks


def make_agent(algorithm: str, obs_dim: int, space: ActionSpace, sac: SACConfig, td3: TD3Config | None = None,
               seed: int = 0) -> Agent:
    if algorithm == 'td3':
        return TD3(obs_dim, space, sac, td3, seed=seed)
    return HierarchicalSAC(obs_dim, space, sac, seed=seed)


class EpisodeAborted(RuntimeError):
    """The executor failed mid-episode (died, restarted, refused a primitive)."""


@dataclass
class LearnerConfig:
    """The learner's own settings (the SAC ones are in SACConfig); ROS parameters of the same names."""
    seed: int = 0
    algorithm: str = 'sac'            # sac (hierarchical; flat on the atomic library) | td3 (flat only)
    total_rl_steps: int = 0           # RL primitives to execute; 0 = until stopped
    warmup_steps: int = 500           # uniformly random primitives before the policy acts
    learning_starts: int = 500        # transitions in D before the first update
    updates_per_step: float = 1.0     # update-to-data ratio: gradient updates per RL primitive
    # gradient updates per transition the evolver adds to D: 1 (with updates_per_step 1) = one update per env
    # step of either source, so ERLAP and evolution off compared at equal env steps also had equal updates;
    # 0 = only RL primitives earn updates (Algorithm 1's K per episode: half of evolution off's, which cost
    # ERLAP env steps on lift, BENCHMARKS.md)
    updates_per_evolver_step: float = 1.0
    buffer_size: int = 300_000
    replay_mode: str = 'uniform'      # uniform | per (MAPLE+PER: half successful, half failed experience)
    recent_window: int = 50           # episodes in the recent success rate and return
    # Hold SAC's two temperatures at sac.initial_alpha until D holds a successful transition. Under a sparse
    # reward every target before that is the entropy bonus alone; tuned to their target entropies, the
    # temperatures fell from 0.2 to 0.01 over the first 10,000 updates of a sparse lift run, before any
    # success, narrowing exploration while nothing had been found. Off: held, sparse lift's first success
    # came later, not sooner (BENCHMARKS.md, "temperatures held, or random primitives").
    hold_temperatures_until_success: bool = False
    # Act uniformly at random, as in the warm-up, until D holds a successful transition (the updates run
    # all the same). Before a first success a sparse reward has taught the policy nothing, and the random
    # warm-up found sparse lift's first success at 689 env steps on one seed, where the learner's policy
    # needed 10,079 on another and found none in 20,000 on a third. Off: on that third seed 800 random
    # episodes found no success either (BENCHMARKS.md, same section).
    warmup_until_success: bool = False
    # The evolver's transitions per RL primitive that the learner keeps pace with: before each RL episode it
    # waits (training and serving the evolver's instantiations) while they trail that share. Algorithm 1
    # runs the populations' executions between RL episodes; here they run beside them, and an evolver whose
    # primitives the learner instantiates ran behind it: a cleanup run ended at 78,162 of its 100,000 env
    # steps, 64 % of them RL (BENCHMARKS.md). 0: never wait. No transitions from an evolver: no wait.
    evolver_steps_per_rl_step: float = EVOLVER_STEPS_PER_RL_STEP

    def __post_init__(self):
        if self.replay_mode not in SAMPLING_MODES:
            raise ValueError(f'unknown replay_mode {self.replay_mode!r}; use {" or ".join(SAMPLING_MODES)}')
        if self.algorithm not in ALGORITHMS:
            raise ValueError(f'unknown algorithm {self.algorithm!r}; use {" or ".join(ALGORITHMS)}')

    @classmethod
    def from_dict(cls, values: dict) -> 'LearnerConfig':
        known = {f.name for f in fields(cls)}
        return cls(**{k: v for k, v in values.items() if k in known})


@dataclass
class Counters:
    rl_steps: int = 0             # RL primitives executed (the evolver's env steps are counted apart)
    low_level_steps: int = 0      # sum of their execution lengths
    episodes: int = 0
    updates: int = 0
    external_transitions: int = 0  # transitions received from the evolver
    recent_success: deque = field(default_factory=lambda: deque(maxlen=50))
    recent_return: deque = field(default_factory=lambda: deque(maxlen=50))


class Learner:
    def __init__(self, info: EnvInfo, config: LearnerConfig | None = None, sac: SACConfig | None = None,
                 on_experience: Callable[[Experience], None] | None = None,
                 on_episode: Callable[[EpisodeRecord], None] | None = None, td3: TD3Config | None = None):
        self.info = info
        self.config = config = config or LearnerConfig()
        # success_reward left to the task takes the task spec's (SACConfig.for_task)
        self.sac_config = (sac or SACConfig()).for_task(info.success_reward)
        self.td3_config = td3 or TD3Config()
        self.rng = np.random.default_rng(config.seed)
        self.agent = make_agent(config.algorithm, info.obs_dim, info.space, self.sac_config, self.td3_config,
                                config.seed)
        # the returns of successful episodes (sac.success_lower_bound) discount as the critic does
        self.buffer = ReplayBuffer(config.buffer_size, info.obs_dim, info.space.max_dim, config.replay_mode,
                                   seed=config.seed, discount=self.sac_config.gamma,
                                   absorbing=absorbing_value(self.sac_config))
        self.counters = Counters(recent_success=deque(maxlen=config.recent_window),
                                 recent_return=deque(maxlen=config.recent_window))
        self.on_experience = on_experience or (lambda e: None)
        self.on_episode = on_episode or (lambda e: None)
        self.lock = threading.RLock()     # agent and buffer are shared with the node's callbacks
        self.update_budget = 0.0
        self.last_update = None
        self.success_in_buffer = False    # a successful transition has entered D (set as they enter; on resume from D)
        self.evolver_silent_at = 0        # the evolver's transition count when it last fell silent (none yet: 0)
        # transitions the evolver is taken to have run beyond those D received: set where it fell silent
        # while behind, so those lost while this learner was down (or a lower share) cost one wait, not one a run
        self.evolver_credit = 0.0
        self.waited_for_evolver = 0.0     # s spent in wait_for_evolver

    # -- acting -------------------------------------------------------------------------------------
    def choose(self, obs: np.ndarray) -> tuple[int, np.ndarray]:
        """Uniform random primitives during warm-up, then Algorithm 1 lines 6-7."""
        if self.counters.rl_steps < self.config.warmup_steps or (self.config.warmup_until_success
                                                                   and not self.success_in_buffer):
            index = int(self.rng.integers(self.info.space.n_types))
            params = self.rng.uniform(-1, 1, self.info.space.param_dims[index]).astype(np.float32)
            return self.info.space.types[index], params
        with self.lock:
            return self.agent.act(obs)

    def instantiate(self, obs: np.ndarray, ptype: int, deterministic: bool = False) -> np.ndarray:
        with self.lock:
            return self.agent.instantiate(obs, ptype, deterministic)

    def episode_seed(self, episode: int) -> int:
        return (self.config.seed * 1_000_003 + episode) % 2**31

    def run_episode(self, env: PrimitiveEnvironment) -> EpisodeRecord:
        """One RL episode (Algorithm 1 lines 4-14). Each transition enters D when the next step shows whether
        the episode ended after it, so its terminal/truncated flags are final when it is stored."""
        c = self.counters
        seed = self.episode_seed(c.episodes)

        def choose(obs, length):
            ptype, params = self.choose(obs)
            if length + self.info.length(ptype) > self.info.max_execution_length:
                return None      # the primitive that would cross the cap L is dropped (as MAPLE does)
            return ptype, params

        def count(out) -> None:
            c.rl_steps += 1
            c.low_level_steps += out.execution_length
            self._credit_updates(self.config.updates_per_step)

        record = roll_out(env, choose, self.store, f'rl-{self.config.seed}-{c.episodes}', seed, SOURCE_RL,
                          self.train_step_if_due, count)
        if record.failure:
            raise EpisodeAborted(record.failure)     # what was executed is stored; the episode does not count
        self.train_due()
        c.episodes += 1
        c.recent_success.append(float(record.success))
        c.recent_return.append(record.fitness)
        self.on_episode(record)
        return record

    def _add_to_buffer(self, e: Experience) -> None:
        with self.lock:
            self.agent.observe(e.state)
            self.buffer.add(e.state, self.info.space.index(e.ptype), e.params, e.reward, e.next_state,
                            e.terminal, e.episode_end, e.success, e.source, e.episode_id)
            self.success_in_buffer = self.success_in_buffer or bool(e.success)

    def store(self, e: Experience) -> None:
        self._add_to_buffer(e)
        self.on_experience(e)

    def add_external(self, e: Experience) -> None:
        """A transition executed by the evolver (source p_s or p_d) enters D (paper: every executed
        transition, RL or EA, goes to D). It is not republished: its publisher already did."""
        self._add_to_buffer(e)
        self.counters.external_transitions += 1
        self._credit_updates(self.config.updates_per_evolver_step)

    def evolver_behind(self) -> bool:
        """Whether the evolver's transitions trail their share of the RL primitives (by EVOLVER_LAG), since
        it last sent one: none ever (no evolver runs), or none since it fell silent, is no reason to wait."""
        share, c = self.config.evolver_steps_per_rl_step, self.counters
        return (share > 0 and c.external_transitions != self.evolver_silent_at
                and c.external_transitions + self.evolver_credit < share * c.rl_steps - EVOLVER_LAG)

    def wait_for_evolver(self, serve: Callable[[float], None], clock: Callable[[], float] = time.monotonic) -> bool:
        """Keep the evolver's share of env steps: while it is behind, train as the budget allows and let
        ``serve(timeout)`` run the node's callbacks (its transitions, its instantiation requests) between
        updates, or idle in them when no update is due. True if it went on after EVOLVER_SILENCE s without
        a transition (the evolver stopped, or its steps_per_rl_step is below evolver_steps_per_rl_step)."""
        c = self.counters
        start = heard = clock()
        seen, silent = c.external_transitions, False
        while self.evolver_behind():
            if c.external_transitions != seen:
                heard, seen = clock(), c.external_transitions
            elif clock() - heard >= EVOLVER_SILENCE:
                # caught up as far as it goes: wait again once it sends again and trails from here
                self.evolver_silent_at, silent = seen, True
                self.evolver_credit = self.config.evolver_steps_per_rl_step * c.rl_steps - seen
                break
            serve(0.0 if self.train_step_if_due() else EVOLVER_POLL)
        self.waited_for_evolver += clock() - start
        return silent

    # -- learning -----------------------------------------------------------------------------------
    def _credit_updates(self, amount: float) -> None:
        with self.lock:        # RL steps (main thread) and evolver transitions (executor thread) both credit
            self.update_budget += amount

    def train_step_if_due(self) -> bool:
        """One update if the update-to-data budget allows it; False when there is nothing to do."""
        if self.update_budget < 1.0 or len(self.buffer) < self.config.learning_starts:
            return False
        with self.lock:
            self.last_update = self.agent.update(self.buffer.sample(self.sac_config.batch_size),
                                                 tune_temperatures=self.temperatures_tuned())
            self.update_budget -= 1.0
        self.counters.updates += 1
        return True

    def temperatures_tuned(self) -> bool:
        """False while hold_temperatures_until_success holds them: until D has a successful transition."""
        return not self.config.hold_temperatures_until_success or self.success_in_buffer

    def train_due(self) -> None:
        while self.train_step_if_due():
            pass
        if len(self.buffer) < self.config.learning_starts:
            with self.lock:
                self.update_budget = 0.0     # no debt accumulates before learning starts

    def done(self) -> bool:
        return 0 < self.config.total_rl_steps <= self.counters.rl_steps

    # -- reporting ----------------------------------------------------------------------------------
    def recent_success_rate(self) -> float:
        s = self.counters.recent_success
        return float(np.mean(s)) if s else 0.0

    def recent_return(self) -> float:
        r = self.counters.recent_return
        return float(np.mean(r)) if r else 0.0

    # -- state --------------------------------------------------------------------------------------
    def state_dict(self, include_buffer: bool = True) -> dict:
        c = self.counters
        with self.lock:
            state = {
                'meta': {'task': self.info.task, 'reward_mode': self.info.reward_mode,
                         'library': self.info.library, 'obs_dim': self.info.obs_dim,
                         'types': list(self.info.space.types), 'param_dims': list(self.info.space.param_dims),
                         'execution_lengths': list(self.info.execution_lengths),
                         'max_execution_length': self.info.max_execution_length,
                         'success_reward': self.info.success_reward},
                'config': asdict(self.config), 'sac_config': asdict(self.sac_config),
                'td3_config': asdict(self.td3_config),
                'agent': self.agent.state_dict(),
                'counters': {'rl_steps': c.rl_steps, 'low_level_steps': c.low_level_steps,
                             'episodes': c.episodes, 'updates': c.updates,
                             'external_transitions': c.external_transitions,
                             'recent_success': list(c.recent_success), 'recent_return': list(c.recent_return)},
                'update_budget': self.update_budget,
                'rng': checkpoint.rng_state(self.rng),
            }
            if include_buffer:
                state['buffer'] = self.buffer.state_dict()
            return state

    def load_state_dict(self, state: dict) -> None:
        meta = state['meta']
        if (meta['obs_dim'], tuple(meta['types']), tuple(meta['param_dims'])) != \
                (self.info.obs_dim, self.info.space.types, self.info.space.param_dims):
            raise ValueError(f'checkpoint is for task {meta["task"]!r} ({meta["library"]}, obs {meta["obs_dim"]}, '
                             f'types {meta["types"]}), not {self.info.task!r} ({self.info.library}, obs '
                             f'{self.info.obs_dim}, types {list(self.info.space.types)})')
        saved_algorithm = state['config'].get('algorithm', 'sac')
        if saved_algorithm != self.config.algorithm:
            raise ValueError(f'the checkpoint is of algorithm {saved_algorithm}, this learner '
                             f'{self.config.algorithm}: resume with algorithm {saved_algorithm}')
        saved_hidden, hidden = list(state['sac_config']['hidden']), list(self.sac_config.hidden)
        if saved_hidden != hidden:
            raise ValueError(f'the checkpoint has hidden layers {saved_hidden}, this learner {hidden}: '
                             f'resume with sac.hidden {saved_hidden}')
        with self.lock:
            self.config.seed = state['config']['seed']      # episode seeds and ids continue the saved run
            self.agent.load_state_dict(state['agent'])
            c, saved = self.counters, state['counters']
            c.rl_steps, c.low_level_steps = saved.get('rl_steps', saved.get('env_steps')), saved['low_level_steps']
            c.episodes, c.updates = saved['episodes'], saved['updates']
            c.external_transitions = saved['external_transitions']
            c.recent_success.clear(), c.recent_success.extend(saved['recent_success'])
            c.recent_return.clear(), c.recent_return.extend(saved['recent_return'])
            self.update_budget = state['update_budget']
            checkpoint.set_rng_state(state['rng'], self.rng)
            if 'buffer' in state:
                self.buffer.load_state_dict(state['buffer'])
                self.success_in_buffer = bool(self.buffer.success[:len(self.buffer)].any())


def agent_from_checkpoint(state: dict) -> tuple[Agent, EnvInfo]:
    """The trained networks of a checkpoint, for evaluation and rendering."""
    meta = state['meta']
    info = EnvInfo(meta['task'], meta['reward_mode'], meta['library'], meta['obs_dim'],
                   ActionSpace(tuple(meta['types']), tuple(meta['param_dims'])),
                   tuple(meta['execution_lengths']), meta['max_execution_length'], meta.get('success_reward', 0.0))
    agent = make_agent(state['config'].get('algorithm', 'sac'), info.obs_dim, info.space,
                       SACConfig.from_dict(state['sac_config']), TD3Config.from_dict(state.get('td3_config', {})))
    agent.load_state_dict(state['agent'])
    return agent, info


def load_agent(path: str, program: str) -> tuple[dict, Agent, EnvInfo]:
    """The checkpoint at ``path`` and its agent; a missing or unreadable file ends ``program`` with the
    reason (exit status 1)."""
    try:
        state = checkpoint.load(path)
        return (state, *agent_from_checkpoint(state))
    except (FileNotFoundError, RuntimeError, ValueError) as err:
        raise SystemExit(f'{program}: cannot read {path}: {err}') from None


ENDINGS = ('goal', 'lost', 'cap', 'executor')    # how an episode ends: what a missed evaluation is made of


@dataclass
class EvaluationEpisode:
    seed: int
    success: bool
    ret: float
    primitives: int
    execution_length: int
    ended: str = 'goal'      # one of ENDINGS: the goal; an object off the table; the cap L; the executor failed
    progress: float = 0.0    # share of the task's LTL formula met when it ended: how far a miss got


def how_it_ended(record: EpisodeRecord) -> str:
    if record.failure:
        return 'executor'
    if record.success:
        return 'goal'
    return 'lost' if record.lost else 'cap'


def evaluate(agent: Agent, env: PrimitiveEnvironment, episodes: int = 100, first_seed: int = 10**6,
             deterministic: bool = True, trace=None) -> list[EvaluationEpisode]:
    """Run the policy (argmax type, mean parameters) on ``episodes`` seeds unseen in training. A ``trace``
    sees each episode's first state (``trace.start(seed, obs)``) and each primitive's outcome
    (``trace.step(seed, ptype, out)``)."""
    info = env.reset(first_seed)[1]         # the lengths l and the cap L
    chosen = []

    def choose(obs, length):
        ptype, params = agent.act(obs, deterministic)
        if trace is not None and length == 0:
            trace.start(seed, obs)
        chosen[:] = [ptype]
        return None if length + info.length(ptype) > info.max_execution_length else (ptype, params)

    def on_step(out):
        trace.step(seed, chosen[0], out)

    results = []
    for seed in range(first_seed, first_seed + episodes):
        r = roll_out(env, choose, lambda e: None, f'eval-{seed}', seed, SOURCE_EVALUATION,
                     on_step=on_step if trace is not None else None)
        results.append(EvaluationEpisode(seed, r.success, r.fitness, len(r.primitives), r.execution_length,
                                         how_it_ended(r), r.progress))
    return results


class RateMeter:
    """Events per second over the last report period."""

    def __init__(self):
        self.t, self.n = time.monotonic(), 0

    def rate(self, total: int) -> float:
        now = time.monotonic()
        r = (total - self.n) / max(now - self.t, 1e-9)
        self.t, self.n = now, total
        return r
