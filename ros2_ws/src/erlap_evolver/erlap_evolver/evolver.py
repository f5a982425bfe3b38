"""The EA half of Algorithm 1 without ROS: S_RL in, one individual of P_s or P_d executed per step.

``evolver_node`` feeds it the sequences of /erlap/rl_sequences and a SimClient session; bench_first_success
feeds it a stand-in learner's sequences and an embedded environment. Both run this one loop.
"""

from __future__ import annotations

from typing import Callable

import numpy as np
from erlap_core.experience import (
    EVOLVER_STEPS_PER_RL_STEP,
    EpisodeRecord,
    Experience,
    PrimitiveEnvironment,
    execution_id,
)

from .execution import Instantiate, execute
from .frames import SceneFrames
from .operators import Gene
from .population import DEVELOPMENT, INSTANTIATED, SUCCESS, Individual, Populations

PLACEMENTS = ('fresh', 'own')


def check_placement(placement: str) -> str:
    if placement not in PLACEMENTS:
        raise ValueError(f'placement must be one of {list(PLACEMENTS)}, not {placement!r}')
    return placement


class Evolver:
    """Turns RL episodes into P_s candidates and generations of offspring, and executes individuals.

    ``steps_per_rl_step`` caps the populations' env steps at that many per RL primitive received (1.0: the
    paper's half of all env steps; 0: no cap). ``success_share`` of the executions draw from P_s, the rest
    from P_d by UCB. ``placement`` is 'fresh' (a new placement each execution) or 'own' (the individual's)."""

    def __init__(self, populations: Populations, env: PrimitiveEnvironment, frames: SceneFrames | None,
                 instantiate: Instantiate, emit: Callable[[Experience], None], rng: np.random.Generator, *,
                 steps_per_rl_step: float = EVOLVER_STEPS_PER_RL_STEP, success_share: float = 0.5,
                 placement: str = 'fresh',
                 warn: Callable[[str], None] = lambda _message: None):
        check_placement(placement)
        self.populations, self.env, self.frames, self.instantiate = populations, env, frames, instantiate
        self.emit, self.rng, self.warn = emit, rng, warn
        self.steps_per_rl_step, self.success_share, self.placement = steps_per_rl_step, success_share, placement
        self.execution_count = populations.executions     # ids continue after a reload
        self.rl_steps = 0          # primitives of the RL sequences received
        self.own_steps = 0         # primitives executed here

    def individual(self, record: EpisodeRecord, origin: str = 'rl', lineage: str = '') -> Individual:
        """S_RL (or, with ``origin`` 'instantiated', a sequence the populations ran, of that individual's
        ``lineage``) as an individual, its genes in the evolver's frame; ValueError if the library refuses it."""
        genes = [Gene(t, p) for t, p in record.primitives]
        if not self.populations.library.valid(genes):
            raise ValueError(f"{record.episode_id!r} is not a valid sequence of this task's library")
        if self.frames is not None:
            if record.states:
                genes = self.frames.encode_sequence(genes, record.states)
            else:
                self.warn(f'RL sequence {record.episode_id!r} carries no start states: kept as world-frame genes')
        return Individual(record.episode_id, genes, record.fitness, origin, record.seed,
                          success_rate=float(record.success), progress=record.progress_earned, lineage=lineage)

    def offer(self, record: EpisodeRecord) -> None:
        """An RL episode: its primitives count towards the EA's share, its sequence may enter P_s, and every
        T RL sequences a generation of offspring enters P_d. ValueError (counted, not kept) if it is invalid."""
        self.rl_steps += len(record.primitives)
        self.populations.offer_rl(self.individual(record))
        if self.populations.generation_due():
            self.populations.evolve()

    def step(self, stopping: Callable[[], bool] = lambda: False) -> bool:
        """Execute one individual; False when there was nothing to do (the EA's share is used up, or both
        populations are empty). ConnectionError if the executor stopped answering."""
        pops = self.populations
        if self.steps_per_rl_step > 0 and self.own_steps >= self.steps_per_rl_step * self.rl_steps:
            return False            # wait for the learner: keep the share of EA steps
        use_success = bool(pops.success) and (not pops.development or self.rng.random() < self.success_share)
        individual = pops.sample_success() if use_success else pops.sample_development()
        if individual is None:
            return False
        source = SUCCESS if use_success else DEVELOPMENT
        self.execution_count += 1
        seed = individual.seed if self.placement == 'own' else -1      # -1: the executor's next placement
        record = execute(individual, self.env, self.frames, self.instantiate, self._emit,
                         execution_id(individual.id, self.execution_count), seed, source)   # one id per attempt
        if record.failure:
            raise ConnectionError(f'{individual.id}: {record.failure}')
        if record.primitives and not stopping():       # a whole execution: it counts
            outcome = None if self.frames is None or record.final_state is None else \
                self.frames.outcome(record.final_state)
            pops.record(individual, source, record.fitness, record.success, outcome, record.lost,
                        record.progress_earned)
            if record.success and individual.needs_instantiation and pops.config.keep_instantiated_successes:
                # what the learner instantiated this time is not in the genes: keep the sequence that succeeded
                pops.offer_instantiated(self.individual(record, INSTANTIATED, individual.lineage))
        return True

    def _emit(self, e: Experience) -> None:
        self.own_steps += 1
        self.emit(e)
