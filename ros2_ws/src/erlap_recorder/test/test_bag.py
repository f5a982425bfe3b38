"""Unit tests of the bag writer (no ROS nodes): split, flush + torn file + repair, embedded definitions."""

import os
import shutil
from pathlib import Path

import numpy as np
from ament_index_python.packages import get_package_share_directory
from erlap_recorder.bag import BagWriter, erlap_typestore, holds_bag, read_messages, repair, segments
from rosbags.highlevel import AnyReader

STORE = erlap_typestore()
TRANSITION = 'erlap_msgs/msg/Transition'


def transition(k: int) -> bytes:
    T = STORE.types[TRANSITION]
    Header, Time = STORE.types['std_msgs/msg/Header'], STORE.types['builtin_interfaces/msg/Time']
    Primitive = STORE.types['erlap_msgs/msg/Primitive']
    msg = T(header=Header(stamp=Time(sec=k, nanosec=0), frame_id=''), episode_id=f'e{k}', step=k, task='lift',
            state=np.zeros(3, np.float32), primitive=Primitive(type=0, params=np.ones(4, np.float32)),
            reward=0.5, next_state=np.ones(3, np.float32), terminal=False, truncated=True, success=False,
            execution_length=20, source='rl')
    return STORE.serialize_cdr(msg, TRANSITION)


def read_steps(bag):
    with AnyReader([bag]) as reader:
        return [reader.deserialize(raw, c.msgtype).step for c, _, raw in reader.messages()]


def test_split_by_size_gives_numbered_readable_bags(tmp_path):
    writer = BagWriter(tmp_path / 'bag', {'/erlap/experience': TRANSITION}, STORE, split_bytes=20_000)
    for k in range(500):
        writer.write('/erlap/experience', 1_000 + k, transition(k))
    writer.close()
    assert len(writer.bags) > 1 and all(b.parent == tmp_path / 'bag' for b in writer.bags)
    steps = [s for bag in writer.bags for s in read_steps(bag)]
    assert steps == list(range(500))


def test_flushed_messages_survive_a_torn_file_and_repair_restores_the_bag(tmp_path):
    bag = tmp_path / 'bag'
    writer = BagWriter(bag, {'/erlap/experience': TRANSITION}, STORE)
    for k in range(300):
        writer.write('/erlap/experience', 1_000 + k, transition(k))
    writer.flush()
    for k in range(300, 320):                      # written after the last flush: may be lost
        writer.write('/erlap/experience', 1_000 + k, transition(k))
    mcap = next(bag.glob('*.mcap'))
    size = mcap.stat().st_size
    os.truncate(mcap, size - 7)                    # a torn tail, as after kill -9 mid-write
    assert not (bag / 'metadata.yaml').exists()
    assert repair(bag, STORE) == 300
    assert read_steps(bag) == list(range(300))
    with AnyReader([bag]) as reader:               # the definition and hash travel with the bag
        connection = reader.connections[0]
        assert connection.msgtype == TRANSITION and 'float32[] state' in connection.msgdef.data
        assert connection.digest == STORE.hash_rihs01(TRANSITION)


def test_a_writer_on_a_killed_recorders_bag_repairs_it_continues_and_skips_what_it_holds(tmp_path):
    bag = tmp_path / 'bag'
    first = BagWriter(bag, {'/erlap/experience': TRANSITION}, STORE)
    for k in range(200):
        first.write('/erlap/experience', 1_000 + k, transition(k))
    first.flush()                                  # then kill -9: no close, no metadata.yaml
    assert not (bag / 'metadata.yaml').exists()
    second = BagWriter(bag, {'/erlap/experience': TRANSITION}, STORE)
    assert second.continued and second.repaired == {bag: 200}
    assert second.bags == [bag / 'bag_1']
    # the writers' kept history arrives again (transient local), then new messages
    written = [second.write('/erlap/experience', 2_000 + k, transition(k)) for k in range(150, 260)]
    second.close()
    assert written == [False] * 50 + [True] * 60 and second.duplicates == 50
    assert segments(bag) == [bag, bag / 'bag_1']
    assert [s for part in segments(bag) for s in read_steps(part)] == list(range(260))
    # a third recorder continues after the second, and leaves complete segments alone
    third = BagWriter(bag, {'/erlap/experience': TRANSITION}, STORE)
    third.close()
    assert third.repaired == {} and third.bags == [bag / 'bag_2']


def test_split_segments_continue_their_numbering(tmp_path):
    bag = tmp_path / 'bag'
    writer = BagWriter(bag, {'/erlap/experience': TRANSITION}, STORE, split_bytes=20_000)
    for k in range(300):
        writer.write('/erlap/experience', 1_000 + k, transition(k))
    writer.close()
    n = len(writer.bags)
    again = BagWriter(bag, {'/erlap/experience': TRANSITION}, STORE, split_bytes=20_000)
    again.write('/erlap/experience', 5_000, transition(300))
    again.close()
    assert again.bags == [bag / f'bag_{n}'] and not holds_bag(bag)
    assert [s for part in segments(bag) for s in read_steps(part)] == list(range(301))


def test_a_bag_continued_on_newer_definitions_reads_each_segment_with_its_own(tmp_path):
    """A run resumed on code whose PrimitiveSequence gained fields: the earlier segment's messages lack
    them, and reading them with the newer definition would run past their end."""
    older = tmp_path / 'msg'
    shutil.copytree(Path(get_package_share_directory('erlap_msgs')) / 'msg', older)
    text = (older / 'PrimitiveSequence.msg').read_text().splitlines()
    (older / 'PrimitiveSequence.msg').write_text('\n'.join(x for x in text if not x.startswith(('bool lost',
                                                                                               'float32 progress'))))
    sequence = 'erlap_msgs/msg/PrimitiveSequence'
    bag = tmp_path / 'bag'
    for start, store, ids, extra in ((1_000, erlap_typestore(older), ('rl-0', 'rl-1'), {}),
                                     (2_000, STORE, ('rl-2', 'rl-3'), {'lost': True, 'progress': 0.5})):
        writer = BagWriter(bag, {'/erlap/rl_sequences': sequence}, store)
        T = store.types[sequence]
        for k, name in enumerate(ids):
            msg = T(id=name, primitives=[], start_states=np.zeros(0, np.float32), fitness=0.0, origin='rl',
                    task='lift', seed=k, success=False, execution_length=20, **extra)
            writer.write('/erlap/rl_sequences', start + k, store.serialize_cdr(msg, sequence))
        writer.close()
    assert len(segments(bag)) == 2
    read = [msg for _, msg in read_messages(bag, {sequence})]
    assert [m.id for m in read] == ['rl-0', 'rl-1', 'rl-2', 'rl-3']
    assert not hasattr(read[0], 'progress') and read[3].lost and read[3].progress == 0.5
