"""System tests of the recorder node: real published messages -> bag -> two independent readers; kill -9."""

from __future__ import annotations

import signal
import subprocess

import pytest
from erlap_nodes import ROOT, wait_for


def transitions(n):
    from erlap_msgs.msg import Primitive, Transition
    for k in range(n):
        msg = Transition(episode_id=f'ep-{k // 5}', step=k % 5, task='lift', state=[0.5 * k, -1.0, 2.0],
                         reward=k / 7.0, next_state=[k + 0.25, 3.0, -2.0], terminal=k % 5 == 4 and k % 10 == 9,
                         truncated=k % 10 == 4, success=k % 10 == 9, execution_length=20,
                         source=('rl', 'p_s', 'p_d')[k % 3])
        msg.header.stamp.sec, msg.header.frame_id = k, 'world'
        msg.primitive = Primitive(type=k % 5, params=[0.1, -0.2, 0.3, 0.4][:1 if k % 5 == 3 else 4])
        yield msg


def start_recorder(launch, bag, *extra):
    return launch('erlap_recorder', 'recorder', '--ros-args', '-p', f'bag_path:={bag}', *extra)


def publishers(ros):
    """Publishers with the QoS of the learner's and the evolver's."""
    from erlap_core.topics import EXPERIENCE_QOS, STATUS_QOS
    from erlap_msgs.msg import PopulationSummary, PrimitiveSequence, Transition
    return {'/erlap/experience': ros.node.create_publisher(Transition, '/erlap/experience', EXPERIENCE_QOS),
            '/erlap/rl_sequences': ros.node.create_publisher(PrimitiveSequence, '/erlap/rl_sequences', EXPERIENCE_QOS),
            '/erlap/population': ros.node.create_publisher(PopulationSummary, '/erlap/population', STATUS_QOS)}


def wait_for_recorder(pubs):
    wait_for(lambda: all(p.get_subscription_count() > 0 for p in pubs.values()), what='the recorder to subscribe')


def flushed_messages(bag) -> int:
    """Messages in whole chunks of the bag being written: what a kill -9 would leave."""
    from erlap_recorder.bag import complete_records, mcap_files
    try:
        return len(complete_records(mcap_files(bag))[2])
    except FileNotFoundError:
        return 0


def test_recorded_bag_reads_back_with_rosbags_and_mcap_ros2(launch, ros, tmp_path):
    from erlap_msgs.msg import PopulationSummary, Primitive, PrimitiveSequence
    bag = tmp_path / 'bag'
    pubs = publishers(ros)
    sent = list(transitions(3000))
    # the first third goes out before the recorder exists: the writers' transient-local history delivers
    # it when the recorder joins (a learner restarted under a running recorder is in the same race)
    for msg in sent[:1000]:
        pubs['/erlap/experience'].publish(msg)
    recorder = start_recorder(launch, bag)
    wait_for_recorder(pubs)
    for msg in sent[1000:]:
        pubs['/erlap/experience'].publish(msg)
    sequence = PrimitiveSequence(id='rl-0', fitness=0.75, origin='rl', task='lift', seed=3, success=True,
                                 execution_length=40, primitives=[Primitive(type=1, params=[0.5, 0.5, 0.5, 0.5])])
    pubs['/erlap/rl_sequences'].publish(sequence)
    pubs['/erlap/population'].publish(PopulationSummary(success_size=3, success_best=1.5,
                                                        success_origins=['rl', 'crossover', 'rl']))
    wait_for(lambda: flushed_messages(bag) >= len(sent) + 2, 60, 'everything received and flushed')
    assert recorder.stop(signal.SIGINT) == 0, recorder.log()
    assert (bag / 'metadata.yaml').is_file()

    # reader 1: rosbags, with the definitions embedded in the bag
    from rosbags.highlevel import AnyReader
    with AnyReader([bag]) as reader:
        got = {}
        for connection, _, raw in reader.messages():
            got.setdefault(connection.topic, []).append(reader.deserialize(raw, connection.msgtype))
        assert {c.msgtype for c in reader.connections} >= {'erlap_msgs/msg/Transition'}
    assert len(got['/erlap/experience']) == len(sent)
    for a, b in zip(sent, got['/erlap/experience']):          # all present, in order, fields equal
        assert (a.episode_id, a.step, a.source, a.terminal, a.truncated, a.success, a.execution_length) == \
            (b.episode_id, b.step, b.source, b.terminal, b.truncated, b.success, b.execution_length)
        assert a.reward == pytest.approx(b.reward) and list(a.state) == pytest.approx(list(b.state))
        assert a.primitive.type == b.primitive.type
        assert list(a.primitive.params) == pytest.approx(list(b.primitive.params))
        assert a.header.stamp.sec == b.header.stamp.sec
    assert got['/erlap/rl_sequences'][0].primitives[0].type == 1
    assert list(got['/erlap/population'][0].success_origins) == ['rl', 'crossover', 'rl']

    # reader 2: mcap_ros2, which knows nothing of this project
    from mcap_ros2.reader import read_ros2_messages
    mcap_file = next(bag.glob('*.mcap'))
    experience = [m.ros_msg for m in read_ros2_messages(str(mcap_file), topics=['/erlap/experience'])]
    assert [m.episode_id for m in experience] == [m.episode_id for m in sent]
    assert [m.step for m in experience] == [m.step for m in sent]
    assert experience[7].reward == pytest.approx(sent[7].reward)

    # the audit reads it and writes its outputs
    audit = subprocess.run([str(ROOT / 'scripts/audit_bag'), str(bag), '--every', '500'],
                           capture_output=True, text=True, timeout=300)
    assert audit.returncode == 0, audit.stderr
    for name in ('proportion.png', 'types.png', 'fitness.png', 'successes.png', 'proportion.csv', 'successes.csv',
                 'summary.json'):
        assert (bag / 'audit' / name).is_file()
    import json
    summary = json.loads((bag / 'audit/summary.json').read_text())
    assert summary['transitions'] == 3000 and summary['by_source'] == {'rl': 1000, 'p_s': 1000, 'p_d': 1000}
    # episodes of 5 transitions end at k % 5 == 4; the successful ones (k % 10 == 9) hold half of them
    assert summary['successful'] == 1500


def test_killed_recorder_leaves_a_bag_that_repair_restores(launch, ros, tmp_path):
    bag = tmp_path / 'bag'
    recorder = start_recorder(launch, bag, '-p', 'flush_period:=0.2')
    pubs = publishers(ros)
    wait_for_recorder(pubs)
    sent = list(transitions(2000))
    for msg in sent:
        pubs['/erlap/experience'].publish(msg)
    wait_for(lambda: flushed_messages(bag) >= len(sent), 60, 'all of them received and flushed')
    recorder.stop(signal.SIGKILL)
    assert not (bag / 'metadata.yaml').exists()              # what a kill -9 leaves
    repaired = subprocess.run([str(ROOT / 'scripts/repair_bag'), str(bag)], capture_output=True, text=True,
                              timeout=120)
    assert repaired.returncode == 0, repaired.stderr
    assert '2000 messages recovered' in repaired.stdout
    from rosbags.highlevel import AnyReader
    with AnyReader([bag]) as reader:
        got = [reader.deserialize(raw, c.msgtype) for c, _, raw in reader.messages()]
    assert [m.episode_id for m in got] == [m.episode_id for m in sent]
    assert (bag / 'damaged').is_dir()


def test_recorder_refuses_an_existing_bag_and_unknown_topics(launch, tmp_path):
    bag = tmp_path / 'bag'
    bag.mkdir()
    recorder = start_recorder(launch, bag)
    assert recorder.proc.wait(60) == 2 and 'exists' in recorder.log()
    other = start_recorder(launch, tmp_path / 'b2', '-p', 'topics:=[/chatter]')
    assert other.proc.wait(60) == 2 and 'cannot record' in other.log()
