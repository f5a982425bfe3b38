"""The conversions between erlap_core's plain records and erlap_msgs (erlap_core/messages.py)."""

from types import SimpleNamespace

import numpy as np
import pytest
from erlap_core.experience import EpisodeRecord
from erlap_core.messages import msg_to_record, sequence_to_msg


def record(**fields) -> EpisodeRecord:
    states = [np.arange(3, dtype=np.float32) + k for k in range(2)]
    primitives = [(1, np.full(4, 0.5, np.float32)), (0, np.full(4, -0.25, np.float32))]
    return EpisodeRecord('rl-7', 11, primitives, states, **{'fitness': 0.0, 'execution_length': 40, **fields})


@pytest.mark.parametrize('fields', [{'terminal': True, 'progress': 1 / 3},                   # lost the object
                                    {'success': True, 'terminal': True, 'fitness': 1.0, 'progress': 1.0},
                                    {'progress': 2 / 3}])                                    # at the cap L
def test_a_sequence_keeps_how_its_execution_ended_through_the_message(fields):
    sent = record(**fields)
    got = msg_to_record(sequence_to_msg(sent, 'lift'), obs_dim=3)
    assert (got.episode_id, got.seed, got.fitness, got.success, got.execution_length) == \
        (sent.episode_id, sent.seed, sent.fitness, sent.success, sent.execution_length)
    assert got.lost == sent.lost and got.progress == pytest.approx(sent.progress)
    assert [t for t, _ in got.primitives] == [1, 0] and np.array_equal(got.states[1], sent.states[1])


def test_a_sequence_from_a_bag_recorded_before_it_carried_its_ending_reads_as_not_lost():
    msg = sequence_to_msg(record(progress=0.5), 'lift')
    old = SimpleNamespace(**{k: getattr(msg, k) for k in ('id', 'seed', 'primitives', 'start_states', 'fitness',
                                                           'success', 'execution_length')})
    got = msg_to_record(old, obs_dim=3)
    assert not got.lost and got.progress == 0.0 and len(got.primitives) == 2
