"""How evaluation episodes end, and what evaluation.json says of the failed ones (no ROS, no sim)."""

import numpy as np
from erlap_core.experience import EpisodeRecord
from erlap_learner.evaluate import failed
from erlap_learner.learner import EvaluationEpisode, how_it_ended


def test_an_episode_ends_at_the_goal_by_a_lost_object_at_the_cap_or_with_its_executor():
    assert how_it_ended(EpisodeRecord('a', 0, success=True, terminal=True)) == 'goal'
    assert how_it_ended(EpisodeRecord('b', 0, terminal=True)) == 'lost'
    assert how_it_ended(EpisodeRecord('c', 0)) == 'cap'
    assert how_it_ended(EpisodeRecord('d', 0, failure='step_primitive: no answer')) == 'executor'


def test_the_failed_episodes_are_counted_by_how_they_ended_with_their_returns():
    def episode(seed, ret, ended, primitives=7):
        return EvaluationEpisode(seed, ended == 'goal', ret, primitives, 140, ended)
    episodes = [episode(0, 1.0, 'goal', 4), episode(1, 0.5, 'cap'), episode(2, 0.5, 'cap'),
                episode(3, 0.2, 'lost', 3), episode(4, 0.9, 'goal', 4)]
    summary = failed(episodes)
    assert summary['episodes'] == 3
    assert summary['ended'] == {'lost': 1, 'cap': 2, 'executor': 0}
    assert summary['return_quartiles'] == [0.35, 0.5, 0.5]
    assert summary['primitives_mean'] == np.mean([7, 7, 3])
    assert failed(episodes[:1]) == {'episodes': 0, 'ended': {'lost': 0, 'cap': 0, 'executor': 0},
                                    'return_quartiles': [], 'primitives_mean': None}
