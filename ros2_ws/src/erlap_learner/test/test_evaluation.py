"""How evaluation episodes end, what evaluation.json says of the failed ones, and the trace (no ROS)."""

import csv

import numpy as np
import pytest
from erlap_core.experience import EpisodeRecord
from erlap_learner.evaluate import Trace, failed
from erlap_learner.learner import EvaluationEpisode, evaluate, how_it_ended
from erlap_sim.embedded import EmbeddedEnv, oracle_choice


def test_an_episode_ends_at_the_goal_by_a_lost_object_at_the_cap_or_with_its_executor():
    assert how_it_ended(EpisodeRecord('a', 0, success=True, terminal=True)) == 'goal'
    assert how_it_ended(EpisodeRecord('b', 0, terminal=True)) == 'lost'
    assert how_it_ended(EpisodeRecord('c', 0)) == 'cap'
    assert how_it_ended(EpisodeRecord('d', 0, failure='step_primitive: no answer')) == 'executor'


def test_the_failed_episodes_are_counted_by_how_they_ended_with_their_returns_and_formula_shares():
    def episode(seed, ret, ended, primitives=7, progress=0.4):
        return EvaluationEpisode(seed, ended == 'goal', ret, primitives, 140, ended, progress)
    episodes = [episode(0, 1.0, 'goal', 4, 1.0), episode(1, 0.5, 'cap', progress=0.6), episode(2, 0.5, 'cap'),
                episode(3, 0.2, 'lost', 3, 0.2), episode(4, 0.9, 'goal', 4, 1.0), episode(5, 0.5, 'cap')]
    summary = failed(episodes)
    assert summary['episodes'] == 4
    assert summary['ended'] == {'lost': 1, 'cap': 3, 'executor': 0}
    assert summary['return_quartiles'] == [0.425, 0.5, 0.5]
    assert summary['primitives_mean'] == np.mean([7, 7, 3, 7])
    assert summary['progress'] == {'0.20': 1, '0.40': 2, '0.60': 1}      # the goal's 1.00 is no miss
    assert list(summary['progress']) == ['0.20', '0.40', '0.60']         # in the order of the task's stages
    assert failed(episodes[:1]) == {'episodes': 0, 'ended': {'lost': 0, 'cap': 0, 'executor': 0},
                                    'return_quartiles': [], 'primitives_mean': None, 'progress': {}}


def test_an_evaluation_episode_and_its_trace_carry_how_far_along_the_formula_its_rollout_got(tmp_path):
    env = EmbeddedEnv('lift', 'sparse')

    class GraspOnly:          # the oracle's first primitive, planned afresh from every observation
        def act(self, obs, deterministic):
            return oracle_choice(env)(obs, 0)
    trace = Trace(tmp_path / 'trace.csv', env.spec)
    episodes = evaluate(GraspOnly(), env, episodes=2, first_seed=1, trace=trace)
    trace.close()
    # F(grasped & F(carried & F goal)): grasped and never carried meets a third of it; the cap ends it
    assert [(e.success, e.ended) for e in episodes] == [(False, 'cap')] * 2
    assert [e.progress for e in episodes] == pytest.approx([1 / 3] * 2)
    rows = list(csv.DictReader(open(tmp_path / 'trace.csv')))
    for seed, e in zip((1, 2), episodes):       # each episode: its first state, then a row per primitive
        mine = [r for r in rows if r['seed'] == str(seed)]
        assert [r['primitive'] for r in mine] == [str(k) for k in range(e.primitives + 1)]
        assert {r['type'] for r in mine[1:]} == {'grasp'}
        assert float(mine[-1]['progress']) == pytest.approx(1 / 3, abs=1e-3)
        start = env.reset(seed)[0]
        cube = next(f for f in env.spec.observation_layout if f.name == 'cube_pos')
        assert [float(mine[0][f'cube_pos_{a}']) for a in 'xyz'] == pytest.approx(start[cube.start:cube.start + 3],
                                                                              abs=1e-4)
    assert float(mine[-1]['cube_pos_z']) > float(mine[0]['cube_pos_z'])    # held up off the table


def test_the_misses_report_names_the_objects_a_first_stage_nudged_and_where_each_miss_left_them(tmp_path):
    from erlap_learner.misses import report
    with open(tmp_path / 'evaluation.csv', 'w') as f:
        f.write('seed,success\n1,False\n2,True\n')
    header = 'seed,primitive,type,reward,success,progress,' + ','.join(
        f'{name}_pos_{axis}' for name in ('grip', 'a', 'b', 'bin') for axis in 'xyz')

    def row(seed, k, progress, a, b):
        return ','.join(map(str, (seed, k, 'grasp' if k else '', 0, 0, progress, 0, 0, 1, *a, *b, 0.5, 0, 0.8)))
    trace = [row(1, 0, '', (0, 0, 0.8), (0.08, 0, 0.8)), row(1, 1, 0.0, (0, 0, 0.8), (0.08, 0, 0.8)),
             row(1, 2, 0.33, (0.5, 0, 0.8), (0.11, 0, 0.8)),        # cube a in, b nudged 3 cm on the way
             row(2, 0, '', (0, 0, 0.8), (0.12, 0, 0.8)), row(2, 1, 0.33, (0.5, 0, 0.8), (0.12, 0, 0.8)),
             row(2, 2, 1.0, (0.5, 0, 0.8), (0.5, 0.02, 0.8))]
    (tmp_path / 'evaluation_trace.csv').write_text('\n'.join([header, *trace]) + '\n')
    lines = report(tmp_path)
    assert lines[0].endswith('1 of 2 episodes reached the goal; objects a_pos, b_pos')    # bin_pos stays put
    assert ('  b_pos, where the first stage was about another object: moved by it > 2 cm in 1 episodes (0 % '
            'reached the goal), < 1 cm in 1 (100 %)') in lines
    assert not any(line.startswith('  a_pos, where') for line in lines)        # every first stage was a's
    assert '  the primitives up to the first stage: grasp grasp (1), grasp (1)' in lines
    assert lines[-1] == '  missed 1 (share 0.33): from its placement at the end a_pos 50 cm, b_pos 3 cm'
