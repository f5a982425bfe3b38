"""Unit and property tests of the populations and operators (no ROS)."""

import math

import numpy as np
import pytest
from erlap_evolver.config import DENSE_TASK_DEFAULTS, EvolverConfig
from erlap_evolver.operators import Gene, Library, OperatorConfig, crossover, mutate, segment_length
from erlap_evolver.population import Individual, Populations
from hypothesis import given, settings
from hypothesis import strategies as st

# the paper's library: reach, grasp, release (4-D, l = 20), open (1-D, l = 1), micro-move (4-D, l = 2)
LIBRARY = Library({0: (4, 20), 1: (4, 20), 2: (4, 20), 3: (1, 1), 4: (4, 2)}, max_execution_length=150)


def random_genes(rng, n):
    return [Gene(int(t), rng.uniform(-1, 1, LIBRARY.types[int(t)][0]).astype(np.float32))
            for t in rng.choice(sorted(LIBRARY.types), n)]


sequences = st.builds(lambda seed, n: random_genes(np.random.default_rng(seed), n),
                      st.integers(0, 2**31), st.integers(1, 7))


@settings(max_examples=200, deadline=None)
@given(sequences, sequences, st.integers(0, 2**31))
def test_crossover_offspring_are_valid_and_swap_segments_of_allowed_length(a, b, seed):
    rng = np.random.default_rng(seed)
    config = OperatorConfig()
    child_a, child_b = crossover(a, b, LIBRARY, config, rng)
    assert LIBRARY.valid(child_a) and LIBRARY.valid(child_b)
    # together the children hold exactly the parents' primitives (before any cut at the cap)
    if LIBRARY.length(a) + LIBRARY.length(b) <= LIBRARY.max_execution_length:
        assert len(child_a) + len(child_b) == len(a) + len(b)
        swapped = len(child_a) - len(a) + 0    # equal-length segments: lengths are preserved
        assert swapped == 0
    assert not any(g.reinstantiate for g in child_a + child_b)


@settings(max_examples=300, deadline=None)
@given(st.integers(1, 40), st.integers(0, 2**31))
def test_segment_length_is_a_quarter_to_a_half_of_the_parent(m, seed):
    k = segment_length(m, OperatorConfig(), np.random.default_rng(seed))
    assert 1 <= k
    assert k >= math.ceil(m / 4)
    assert k <= max(1, math.ceil(m / 4), m // 2)


@settings(max_examples=300, deadline=None)
@given(sequences, st.integers(0, 2**31))
def test_mutation_offspring_are_valid_and_flagged_from_the_change_on(parent, seed):
    rng = np.random.default_rng(seed)
    child, kind = mutate(parent, LIBRARY, OperatorConfig(), rng)
    assert LIBRARY.valid(child)
    if kind == 'gauss':
        assert [g.ptype for g in child] == [g.ptype for g in parent]
        assert not any(g.reinstantiate for g in child)
        assert any(not np.array_equal(c.params, p.params) for c, p in zip(child, parent))
    else:
        flags = [g.reinstantiate for g in child]
        first = flags.index(True) if True in flags else len(flags)
        assert all(flags[first:]), 'every primitive after the change is re-instantiated'
        # primitives before the change are the parent's, untouched
        for c, p in zip(child[:first], parent[:first]):
            assert c.ptype == p.ptype and np.array_equal(c.params, p.params)
    if kind == 'delete':
        assert len(child) < len(parent)
    if kind == 'add' and LIBRARY.length(parent) + 20 * 4 <= 150:
        assert len(child) > len(parent)


def test_each_mutation_kind_happens_and_weights_select_it():
    rng = np.random.default_rng(0)
    parent = random_genes(rng, 6)
    kinds = {mutate(parent, LIBRARY, OperatorConfig(), rng)[1] for _ in range(200)}
    assert kinds == {'replace', 'delete', 'add', 'gauss'}
    only_gauss = OperatorConfig(replace_prob=0, delete_prob=0, add_prob=0, gauss_prob=1)
    assert {mutate(parent, LIBRARY, only_gauss, rng)[1] for _ in range(20)} == {'gauss'}


def test_offspring_are_cut_to_the_cap():
    long_parent = [Gene(0, np.zeros(4, np.float32)) for _ in range(7)]      # 140 of L = 150
    rng = np.random.default_rng(1)
    add_only = OperatorConfig(replace_prob=0, delete_prob=0, add_prob=1, gauss_prob=0)
    for _ in range(50):
        child, _ = mutate(long_parent, LIBRARY, add_only, rng)
        assert LIBRARY.length(child) <= 150


def individual(fitness, name='x', genes=None):
    return Individual(name, genes or random_genes(np.random.default_rng(0), 3), fitness, 'rl', 0)


def populations(**overrides):
    sizes = {'success_size': 3, 'development_size': 4, 'offspring': 4}
    return Populations(LIBRARY, EvolverConfig(**{**sizes, **overrides}))


def test_rl_sequence_replaces_the_weakest_of_ps_only_when_better():
    p = populations()
    for f in (1.0, 2.0, 3.0):
        assert p.offer_rl(individual(f))
    assert not p.offer_rl(individual(0.5))
    assert sorted(i.fitness for i in p.success) == [1.0, 2.0, 3.0]
    assert p.offer_rl(individual(1.5))
    assert sorted(i.fitness for i in p.success) == [1.5, 2.0, 3.0]


def test_success_fitness_is_the_paper_ema():
    p = populations()
    ind = individual(2.0)
    p.offer_rl(ind)
    p.update_success(ind, 1.0)
    assert ind.fitness == pytest.approx(0.9 * 2.0 + 0.1 * 1.0)


def test_development_fitness_is_the_running_mean():
    p = populations()
    ind = individual(123.0)       # the estimate before the first execution does not count
    p._enter_development(ind)
    for f in (1.0, 2.0, 6.0):
        p.update_development(ind, f)
    assert ind.fitness == pytest.approx(3.0) and ind.samples == 3 and p.development_samples == 3


def test_ucb_picks_unsampled_first_then_the_highest_bound():
    p = populations()
    a, b, c = individual(0.0, 'a'), individual(0.0, 'b'), individual(0.0, 'c')
    for ind in (a, b, c):
        p._enter_development(ind)
    order = []
    for f in (0.1, 0.5, 0.2):
        pick = p.sample_development()
        assert pick.samples == 0
        order.append(pick.id)
        p.update_development(pick, f)
    assert order == ['a', 'b', 'c']
    # now U_i = L f_i + 4 sqrt(log 3 / 1) with L = 150: b has the highest fitness
    assert p.sample_development() is b
    assert p.ucb()[1] == pytest.approx(150 * 0.5 + 4 * math.sqrt(math.log(3)))
    # b failing from now on brings its mean below the others'
    for _ in range(40):
        p.update_development(b, 0.0)
    assert p.sample_development() is not b


def test_ucb_exploits_a_good_member_on_the_summed_reward_scale():
    # with C = 4 on fitness in [0, 1], a member sampled once (bonus 4 sqrt(log 100) = 8.6) outranked one
    # that scored 0.9 over ten executions: P_d selection was least-sampled-first
    p = populations()
    good, poor, rest = individual(0.0, 'good'), individual(0.0, 'poor'), individual(0.0, 'rest')
    for ind in (good, poor, rest):
        p._enter_development(ind)
    for _ in range(10):
        p.update_development(good, 0.9)
    p.update_development(poor, 0.1)
    for _ in range(89):
        p.update_development(rest, 0.0)
    assert p.development_samples == 100
    assert p.sample_development() is good


def test_crossover_children_keep_the_placement_of_their_own_parent():
    p = Populations(LIBRARY, EvolverConfig(success_size=2, development_size=40, offspring=8, seed=3,
                                           operators=OperatorConfig(crossover_prob=1.0)))
    rng = np.random.default_rng(4)
    p.offer_rl(Individual('a', random_genes(rng, 5), 2.0, 'rl', 11))
    p.offer_rl(Individual('b', random_genes(rng, 5), 1.0, 'rl', 22))
    children = p.evolve()
    assert children and all(c.origin == 'crossover' for c in children)
    assert {c.seed for c in children} == {11, 22}
    assert [c.seed for c in children[:2]] == [11, 22]      # each pair: a's frame first, then b's


def test_best_of_pd_replaces_the_weakest_of_ps_only_when_better():
    p = populations()
    for f in (1.0, 2.0, 3.0):
        p.offer_rl(individual(f))
    d = individual(0.0, 'd')
    p._enter_development(d)
    assert p.promote() is None            # unevaluated offspring never move
    p.update_development(d, 0.5)
    assert p.promote() is None            # worse than the weakest of P_s
    p.update_development(d, 4.5)          # running mean 2.5
    assert p.promote() is d
    assert d not in p.development and sorted(i.fitness for i in p.success) == [2.0, 2.5, 3.0]


def test_evolve_fills_pd_with_valid_offspring_of_every_origin_and_is_reproducible():
    def generations(seed):
        p = Populations(LIBRARY, EvolverConfig(success_size=3, development_size=4, offspring=6, seed=seed))
        rng = np.random.default_rng(3)
        for f in (1.0, 2.0, 3.0):
            p.offer_rl(Individual(f'rl{f}', random_genes(rng, 5), f, 'rl', 7))
        origins = []
        for _ in range(30):
            for child in p.evolve():
                assert LIBRARY.valid(child.genes) and child.samples == 0 and child.seed == 7
                origins.append(child.origin)
        return origins, p.to_json()

    origins, state = generations(5)
    assert len(state['development']) == 4            # P_d keeps its size
    assert set(origins) == {'crossover', 'mutation_replace', 'mutation_delete', 'mutation_add', 'mutation_gauss'}
    assert generations(5) == (origins, state)
    assert generations(6)[0] != origins


def test_generation_every_t_rl_episodes():
    p = populations(evolve_every=3)
    due = []
    for k in range(7):
        p.offer_rl(individual(float(k)))
        due.append(p.generation_due())
    assert due == [False, False, True, False, False, True, False]


def test_populations_persist_and_reload(tmp_path):
    p = populations(seed=2)
    for f in (1.0, 2.0, 3.0):
        p.offer_rl(individual(f))
    p.evolve()
    p.update_development(p.sample_development(), 1.25)
    p.save(tmp_path / 'pop.json')
    q = populations(seed=99)
    q.load(tmp_path / 'pop.json')
    assert q.to_json() == p.to_json()
    assert [g.ptype for g in q.evolve()[0].genes] == [g.ptype for g in p.evolve()[0].genes]


def test_evolve_adds_no_copies_of_existing_members():
    p = Populations(LIBRARY, EvolverConfig(success_size=3, development_size=40, offspring=8, seed=1,
                                           operators=OperatorConfig(crossover_prob=1.0)))
    genes = random_genes(np.random.default_rng(0), 1)
    for k in range(2):          # two identical one-primitive parents: every crossover child is a copy
        p.offer_rl(Individual(f'rl{k}', [Gene(g.ptype, g.params.copy()) for g in genes], 1.0, 'rl', 5))
    assert p.evolve() == []
    p.offer_rl(Individual('other', random_genes(np.random.default_rng(9), 5), 2.0, 'rl', 5))
    for _ in range(10):
        p.evolve()
    offspring = [i.key() for i in p.development]
    assert len(p.development) > 0 and len(offspring) == len(set(offspring))
    assert not set(offspring) & {i.key() for i in p.success}


def test_success_first_keeps_a_sequence_that_stacks_half_the_time_over_one_that_only_holds():
    # the dense stack reward: holding cube A above B pays 0.63 on every placement, stacking pays 0.81 and
    # its failures 0.2, so on average 0.5; by fitness (the paper) the stacking sequence is the weakest
    for rank, kept in (('fitness', 'hold'), ('success_first', 'stack')):
        p = populations(rank=rank)
        hold = [individual(0.63, f'hold{k}') for k in range(2)]
        stack = individual(0.81, 'stack')
        stack.success_rate = 1.0              # an RL success enters with rate 1 (the evolver node sets it)
        for ind in (*hold, stack):
            p.offer_rl(ind)
        for k in range(20):                    # P_s executions on fresh placements: Eq. 5 on both estimates
            for h in hold:
                p.update_success(h, 0.63, False)
            p.update_success(stack, 0.81 if k % 2 else 0.2, bool(k % 2))
        assert stack.fitness < min(h.fitness for h in hold)
        newcomer = individual(0.64, 'hold-new')           # one more holding sequence, a little fitter
        assert p.offer_rl(newcomer)
        assert {i.id for i in p.success} == ({'hold-new', 'stack', 'hold1'} if kept == 'stack' else
                                             {'hold-new', 'hold0', 'hold1'}), rank


def test_success_first_promotes_by_success_rate_and_the_rate_follows_eq_7():
    p = populations(rank='success_first')
    for f in (1.0, 2.0, 3.0):
        p.offer_rl(individual(f))             # fit, never successful
    d = individual(0.0, 'd')
    p._enter_development(d)
    p.update_development(d, 0.5, True)
    p.update_development(d, 0.1, False)
    assert d.success_rate == pytest.approx(0.5) and d.fitness == pytest.approx(0.3)
    assert p.promote() is d                   # less fit than all of P_s, but it reached the goal
    assert sorted(i.fitness for i in p.success) == [0.3, 2.0, 3.0]


def test_rank_is_checked():
    with pytest.raises(ValueError, match='rank must be one of'):
        EvolverConfig(rank='best')


def test_a_sparse_reward_changes_only_the_rank_and_the_kept_successes():
    dense = EvolverConfig.defaults('dense')
    assert dense == {f: getattr(EvolverConfig(), f) for f in dense}     # the dataclass's own
    assert (dense['rank'], dense['keep_instantiated_successes']) == ('fitness', False)
    for mode in ('sparse', 'sparse+ltl'):
        sparse = EvolverConfig.defaults(mode)
        assert {k for k in dense if sparse[k] != dense[k]} == {'rank', 'keep_instantiated_successes'}
        assert (sparse['rank'], sparse['keep_instantiated_successes']) == ('progress', True)
        EvolverConfig.from_dict(sparse)                  # a valid config
    assert EvolverConfig.defaults('dense+ltl') == dense


def test_a_dense_task_s_own_defaults_lie_over_the_dataclass_s():
    dense, nut = EvolverConfig.defaults('dense'), EvolverConfig.defaults('dense', 'nut_assembly')
    assert {k for k in dense if nut[k] != dense[k]} == {'rank'} and nut['rank'] == 'success_first'
    assert EvolverConfig.defaults('dense', 'cleanup') == dense
    assert EvolverConfig.defaults('sparse', 'nut_assembly') == EvolverConfig.defaults('sparse')   # the mode's
    for task, values in DENSE_TASK_DEFAULTS.items():
        EvolverConfig.from_dict(EvolverConfig.defaults('dense', task))                          # a valid config
        assert set(values) <= set(dense)


def test_each_operator_is_credited_with_its_offspring_that_reached_the_goal():
    p = populations(seed=4)
    for f in (1.0, 2.0, 3.0):
        p.offer_rl(individual(f))
    children = p.evolve()
    made = {o: sum(c.origin == o for c in children) for o in {c.origin for c in children}}
    assert dict(p.offspring) == made and not p.successful_offspring
    first = children[0]
    first.success_rate = 1.0                     # an inherited estimate is not a success of its own
    p.update_development(first, 0.5, success=False)
    assert not p.successful_offspring
    p.update_development(first, 0.9, success=True)
    p.update_development(first, 0.9, success=True)          # counted once per offspring
    p.update_success(p.success[0], 1.0, success=True)        # an RL sequence: no operator's credit
    assert dict(p.successful_offspring) == {first.origin: 1} and first.goal_runs == 2
    s = p.summary()
    assert dict(zip(s['operators'], s['successful_offspring'])) == {o: int(o == first.origin) for o in made}
    assert dict(zip(s['operators'], s['offspring'])) == made
    q = populations()
    q.load_json(p.to_json())
    assert q.offspring == p.offspring and q.successful_offspring == p.successful_offspring


def test_offspring_keep_the_lineage_of_their_parent_and_the_summary_counts_lineages():
    p = populations(offspring=12, development_size=12)
    for f, name in ((1.0, 'rl-a'), (2.0, 'rl-b'), (3.0, 'rl-c')):
        p.offer_rl(individual(f, name, random_genes(np.random.default_rng(len(name) + int(f)), 3)))
    assert [i.lineage for i in p.success] == ['rl-a', 'rl-b', 'rl-c']      # an RL sequence founds its own
    children = p.evolve()
    assert children and all(c.lineage in {'rl-a', 'rl-b', 'rl-c'} for c in children)
    for c in children:
        if c.origin == 'crossover':       # the two best parents; each child the one whose placement it keeps
            assert c.lineage in {'rl-b', 'rl-c'}
    # P_s taken over by offspring of one RL sequence: one lineage, however many individuals
    p.success = [c for c in children if c.lineage == 'rl-c'][:2] + [i for i in p.success if i.id == 'rl-c']
    s = p.summary()
    assert s['success_lineages'] == 1 and s['development_lineages'] == len({c.lineage for c in p.development})
    q = populations()
    q.load_json(p.to_json())
    assert [i.lineage for i in q.success] == ['rl-c'] * len(p.success)
    legacy = {k: v for k, v in p.success[0].to_json().items() if k != 'lineage'}   # a file from before lineages
    assert Individual.from_json(legacy).lineage == legacy['id']


def test_novelty_is_the_mean_distance_to_the_nearest_earlier_outcomes_and_breaks_ties_of_fitness():
    p = populations(rank='novelty', novelty_k=2, novelty_archive=3)
    assert p.novelty(np.zeros(3)) == 0.0                      # nothing to compare with yet
    assert p.novelty(np.array([1.0, 0, 0])) == pytest.approx(1.0)
    assert p.novelty(np.array([3.0, 0, 0])) == pytest.approx((2.0 + 3.0) / 2)
    p.novelty(np.array([3.0, 0, 0]))                          # the archive keeps the last 3: 0 is gone
    assert p.novelty(np.array([-1.0, 0, 0])) == pytest.approx((2.0 + 4.0) / 2)
    # equal fitness (a sparse reward before its first success): the more novel sequence is the better
    q = populations(rank='novelty')
    a, b = individual(0.0, 'a'), individual(0.0, 'b')
    for ind in (a, b):
        q.offer_rl(ind)
    q.record(a, 'p_s', 0.0, False, np.zeros(3))
    q.record(b, 'p_s', 0.0, False, np.array([0.3, 0, 0]))    # left the object 30 cm from where a did
    assert b.novelty > a.novelty and q.merit(b) > q.merit(a)
    assert q.merit(individual(0.1)) > q.merit(b)             # fitness still comes first
    r = populations(rank='novelty')
    r.load_json(q.to_json())
    assert [o.tolist() for o in r.outcomes] == [o.tolist() for o in q.outcomes]


def test_an_execution_that_lost_an_object_earns_no_novelty():
    # the can knocked off the table lands farther from every earlier outcome than any place on it
    p = populations(rank='novelty')
    kept, thrown = individual(0.0, 'kept'), individual(0.0, 'thrown')
    for ind in (kept, thrown):
        p.offer_rl(ind)
    p.record(kept, 'p_s', 0.0, False, np.zeros(3))
    p.record(thrown, 'p_s', 0.0, False, np.array([0.9, 0, 0]), lost=True)
    assert thrown.novelty == 0.0 and len(p.outcomes) == 1       # and its outcome is not one to move away from
    p.record(kept, 'p_s', 0.0, False, np.array([0.2, 0, 0]))
    assert kept.novelty > 0.0 and p.merit(kept) > p.merit(thrown)



def test_progress_breaks_ties_of_fitness_and_follows_eq_5_and_eq_7():
    p = populations(rank='progress', success_size=2)
    grasped, idle = individual(0.0, 'grasped'), individual(0.0, 'idle')
    for ind in (grasped, idle):
        p.offer_rl(ind)
    p.record(grasped, 'p_s', 0.0, False, progress=1 / 3)
    p.record(idle, 'p_s', 0.0, False, progress=0.0)
    assert grasped.progress == pytest.approx(0.1 / 3)              # Eq. 5: 0.9 * 0 + 0.1 * 1/3
    assert p.merit(grasped) > p.merit(idle) and p.merit(individual(0.1)) > p.merit(grasped)   # fitness first
    p.record(grasped, 'p_s', 0.0, False, progress=0.0)             # an execution that earned none
    assert grasped.progress == pytest.approx(0.9 * 0.1 / 3)
    child = Individual('pd-1', idle.genes, 0.0, 'mutation_gauss', 0)
    p._enter_development(child)
    for value in (0.0, 2 / 3):
        p.record(child, 'p_d', 0.0, False, progress=value)
    assert child.progress == pytest.approx(1 / 3)                  # Eq. 7: the running mean
    assert child in p.success                                      # and then it beat the weakest of P_s


def test_progress_promotes_and_keeps_the_sequence_that_got_further():
    p = populations(rank='progress', success_size=2)
    for name in ('a', 'b'):
        p.offer_rl(individual(0.0, name))
    assert not p.offer_rl(individual(0.0, 'tie'))                  # a tie does not replace
    further = Individual('pd-1', random_genes(np.random.default_rng(1), 3), 0.0, 'mutation_gauss', 0)
    p._enter_development(further)
    p.record(further, 'p_d', 0.0, False, progress=2 / 3)           # carried the object
    assert further in p.success and further not in p.development
    q = populations(rank='fitness', success_size=2)
    for name in ('a', 'b'):
        q.offer_rl(individual(0.0, name))
    other = Individual('pd-1', further.genes, 0.0, 'mutation_gauss', 0)
    q._enter_development(other)
    q.record(other, 'p_d', 0.0, False, progress=2 / 3)             # the paper's rank: a tie at fitness 0
    assert other not in q.success and other.progress == 0.0
    r = populations(rank='progress', success_size=2)
    r.load_json(p.to_json())
    assert [i.progress for i in r.success] == [i.progress for i in p.success]
