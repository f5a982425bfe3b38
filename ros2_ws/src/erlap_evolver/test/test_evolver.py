"""The evolver's loop (erlap_evolver.evolver) on the embedded MuJoCo core, without ROS."""

from dataclasses import replace

import numpy as np
import pytest
from erlap_core.experience import roll_out
from erlap_evolver.config import EvolverConfig
from erlap_evolver.evolver import Evolver
from erlap_evolver.frames import SceneFrames
from erlap_evolver.operators import Gene, Library
from erlap_evolver.population import Individual, Populations
from erlap_sim.embedded import EmbeddedEnv, oracle_choice, play


def make(env, emit, rank='fitness', **options):
    info = env.info
    library = Library.from_info(info)
    pops = Populations(library, EvolverConfig(evolve_every=2, seed=3, rank=rank))
    return Evolver(pops, env, SceneFrames(env.spec), None, emit, np.random.default_rng(0), **options)


def test_rl_sequences_fill_p_s_and_the_ea_keeps_to_its_share_of_env_steps():
    env, emitted = EmbeddedEnv('lift'), []
    evolver = make(env, emitted.append)
    assert evolver.step() is False                                   # nothing received yet
    for seed in (1, 2):
        evolver.offer(roll_out(env, oracle_choice(env), lambda e: None, f'rl-{seed}', seed))
    pops = evolver.populations
    assert len(pops.success) == 2 and pops.development                # T = 2: a generation of offspring
    while evolver.step():
        pass
    # one EA env step per RL primitive received at most, and the last execution may finish past it
    longest = max(len(i.genes) for i in [*pops.success, *pops.development])
    assert evolver.rl_steps <= evolver.own_steps == len(emitted) < evolver.rl_steps + longest
    assert {e.source for e in emitted} <= {'p_s', 'p_d'} and pops.executions >= 1


def test_an_invalid_rl_sequence_is_refused_but_its_env_steps_count():
    env = EmbeddedEnv('lift')
    evolver = make(env, lambda e: None)
    record = roll_out(env, oracle_choice(env), lambda e: None, 'rl-1', 1)
    record.primitives = [(99, p) for _, p in record.primitives]        # a type the library does not have
    with pytest.raises(ValueError, match='not a valid sequence'):
        evolver.offer(record)
    assert evolver.rl_steps == len(record.primitives) and not evolver.populations.success


def test_an_unknown_placement_is_refused():
    with pytest.raises(ValueError, match="placement must be one of"):
        make(EmbeddedEnv('lift'), lambda e: None, placement='somewhere')


class LosingEnv:
    """The embedded sim, where every primitive ends the episode as when the object leaves the table."""
    def __init__(self, env):
        self.env = env

    def __getattr__(self, name):
        return getattr(self.env, name)

    def step(self, *args, **kwargs):
        return replace(self.env.step(*args, **kwargs), terminal=True, success=False, reward=0.0)


def test_executions_that_lose_the_object_leave_the_novelty_archive_empty():
    env = EmbeddedEnv('lift')
    evolver = make(LosingEnv(env), lambda e: None, rank='novelty')
    for seed in (1, 2):
        evolver.offer(roll_out(env, oracle_choice(env), lambda e: None, f'rl-{seed}', seed))
    while evolver.step():
        pass
    pops = evolver.populations
    assert pops.executions == evolver.rl_steps > 0 and not pops.outcomes     # one primitive each, all lost
    assert all(i.novelty == 0.0 for i in [*pops.success, *pops.development])


def test_executions_that_lose_the_object_earn_no_progress():
    env = EmbeddedEnv('lift', 'sparse')
    losing = LosingEnv(env)
    evolver = make(losing, lambda e: None, rank='progress')
    records = [roll_out(losing, oracle_choice(env), lambda e: None, f'rl-{seed}', seed) for seed in (1, 2)]
    assert all(r.lost and r.progress == pytest.approx(1 / 3) for r in records)   # grasped, then "lost"
    for record in records:
        evolver.offer(record)
    while evolver.step():
        pass
    pops = evolver.populations
    assert pops.executions > 0 and all(i.progress == 0.0 for i in [*pops.success, *pops.development])


def test_the_sim_s_progress_along_the_formula_reaches_the_populations():
    env = EmbeddedEnv('lift', 'sparse')
    evolver = make(env, lambda e: None, rank='progress')
    grasp = oracle_choice(env)(env.reset(1)[0], 0)       # the oracle's first primitive
    grasped = roll_out(env, lambda _obs, length: grasp if length == 0 else None, lambda e: None, 'rl-1', 1)
    lifted = roll_out(env, oracle_choice(env), lambda e: None, 'rl-2', 2)
    assert not grasped.success and grasped.progress == pytest.approx(1 / 3)   # F(grasped & F(carried & F goal))
    assert lifted.success and lifted.progress == 1.0
    for record in (grasped, lifted):
        evolver.offer(record)
    assert sorted(i.progress for i in evolver.populations.success) == pytest.approx([1 / 3, 1.0])   # as they ran
    pops, handed = evolver.populations, []
    original = pops.record
    pops.record = lambda *args: handed.append(args[-1]) or original(*args)     # (..., lost, progress)
    while evolver.step():
        pass
    assert len(handed) == pops.executions > 0          # every execution hands the sim's progress on
    assert all(3 * p == pytest.approx(round(3 * p)) for p in handed) and max(handed) > 0.0, handed   # its stages


def oracle_instantiation(env, length):
    """Stands in for the learner's parameter networks: the oracle's parameters, planned afresh at the first of
    every ``length`` calls (one execution of an individual of that many flagged primitives)."""
    calls, plan = [0], [None]

    def instantiate(obs, ptype):
        if calls[0] % length == 0:
            plan[0] = oracle_choice(env)
        calls[0] += 1
        chosen, params = plan[0](obs, 0)
        assert chosen == ptype
        return params
    return instantiate


@pytest.mark.parametrize('keep', [False, True])
def test_a_success_of_re_instantiated_genes_joins_p_s_as_the_sequence_it_ran(keep):
    env = EmbeddedEnv('lift', 'sparse')
    solved = play(env, 1)
    assert solved.success
    flagged = Individual('pd-1', [Gene(t, p, reinstantiate=True) for t, p in solved.primitives], 0.0,
                         'mutation_replace', -1)
    pops = Populations(Library.from_info(env.info), EvolverConfig(seed=3, keep_instantiated_successes=keep))
    pops.success.append(flagged)
    evolver = Evolver(pops, env, SceneFrames(env.spec), oracle_instantiation(env, len(flagged.genes)),
                      lambda e: None, np.random.default_rng(0), steps_per_rl_step=0, success_share=1.0)
    assert evolver.step() and flagged.goal_runs == 1              # the instantiation solved a fresh placement
    if not keep:                 # the paper's rule: what was instantiated is gone, the genes stay flagged
        assert pops.success == [flagged] and pops.instantiated_kept == 0
        return
    assert pops.instantiated_kept == 1 and len(pops.success) == 2
    kept = pops.success[1]
    assert kept.origin == 'instantiated' and kept.success_rate == 1.0 and not kept.needs_instantiation
    assert kept.lineage == flagged.lineage == 'pd-1'     # what it ran descends from the genes it instantiated
    assert [g.ptype for g in kept.genes] == [g.ptype for g in flagged.genes]
    pops.success.remove(flagged)
    evolver.instantiate = None      # the kept sequence runs as it is: nothing may ask for parameters
    for _ in range(3):              # fresh placements: its object-frame genes replay what succeeded
        assert evolver.step()
    assert kept.goal_runs == 3 and pops.success == [kept] and pops.instantiated_kept == 1
