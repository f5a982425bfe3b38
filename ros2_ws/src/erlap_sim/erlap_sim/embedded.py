"""The MuJoCo core of erlap_sim in the caller's process, behind erlap_core's PrimitiveEnvironment.

Evaluation, rendering, benchmarks and tests run episodes here with the same loop (``erlap_core.roll_out``)
and the same types as the nodes that go through a sim node.
"""

from __future__ import annotations

from typing import Callable

from erlap_core.experience import TASK_CAP, EnvInfo, EpisodeRecord, StepOutcome, roll_out
from erlap_core.messages import info_from_spec

from .env import EnvConfig, Policy, PrimitiveEnv, PrimitiveError


class EmbeddedEnv:
    """One episode stream of a task in this process; a negative reset seed takes the next placement."""

    def __init__(self, task: str = 'lift', reward_mode: str = 'dense', library: str = 'primitives',
                 max_execution_length: int = TASK_CAP, env: PrimitiveEnv | None = None):
        self.env = env or PrimitiveEnv(EnvConfig(task=task, reward_mode=reward_mode, library=library,
                                                 max_execution_length=max_execution_length))
        self.spec = self.env.spec
        self.info: EnvInfo = info_from_spec(self.spec, self.env.config.library)
        self.next_seed = 0
        self.on_control_step: Callable[[int, int], bool] | None = None    # called after every control step

    @classmethod
    def wrapping(cls, env: PrimitiveEnv) -> EmbeddedEnv:
        """An EmbeddedEnv around an existing PrimitiveEnv (its model and data stay the caller's to inspect)."""
        return cls(env=env)

    def reset(self, seed: int):
        if seed < 0:
            seed, self.next_seed = self.next_seed, self.next_seed + 1
        return self.env.reset(seed), self.info

    def step(self, ptype, params, while_waiting=None) -> StepOutcome:
        try:
            return self.env.step(ptype, params, self.on_control_step)
        except PrimitiveError as err:
            return StepOutcome(self.env.observation, 0.0, False, False, False, 0, self.env.episode_length,
                               int(err.code), str(err))



def oracle_choice(env: EmbeddedEnv, policy: Policy | None = None):
    """A ``choose`` for erlap_core.roll_out that plays ``policy`` (default: the task's scripted oracle) for
    one episode (make a new one per episode): its sequences, with the states before each primitive, as RL
    episodes have them."""
    plan = []

    def choose(obs, _length):
        if not plan:
            plan.append(iter((policy or env.env.task.oracle)(env.env, obs)))
        return next(plan[0], None)

    return choose


def play(env: EmbeddedEnv, seed: int, policy: Policy | None = None) -> EpisodeRecord:
    """One episode of ``policy`` (default: the oracle) through roll_out, the loop every node runs; its
    transitions go nowhere. The record has the success, the return (fitness) and the executed primitives."""
    return roll_out(env, oracle_choice(env, policy), lambda _: None, f'play-{seed}', seed)
