"""recorder: writes ERLAP's experience topics to a rosbag2-format MCAP bag (metadata.yaml v9 + .mcap).

Messages are taken serialized (raw subscriptions: CDR bytes, never deserialized here) and written with
the ``rosbags`` writer, type definitions and hashes embedded. Complete chunks go to disk every
``flush_period`` seconds. After a kill -9, a recorder started on the same ``bag_path`` repairs the torn
segment from them and continues in a new one (``repair_bag <bag>`` repairs offline). On a ROS 2
distribution, ``ros2 bag record -s mcap /erlap/experience ...`` records the same topics.
"""

from __future__ import annotations

import signal
import sys
import time

import rclpy
from erlap_core.topics import (
    EXPERIENCE_QOS,
    EXPERIENCE_TOPIC,
    POPULATION_TOPIC,
    RL_SEQUENCES_TOPIC,
    STATS_TOPIC,
    STATUS_QOS,
)
from erlap_msgs.msg import LearnerStats, PopulationSummary, PrimitiveSequence, Transition
from rclpy.executors import ExternalShutdownException
from rclpy.experimental import EventsExecutor
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions

from .bag import BagWriter, erlap_typestore

TOPICS = {  # topic -> (message class, QoS)
    EXPERIENCE_TOPIC: (Transition, EXPERIENCE_QOS),
    RL_SEQUENCES_TOPIC: (PrimitiveSequence, EXPERIENCE_QOS),
    POPULATION_TOPIC: (PopulationSummary, STATUS_QOS),
    STATS_TOPIC: (LearnerStats, STATUS_QOS),
}


def type_name(cls) -> str:
    return f'erlap_msgs/msg/{cls.__name__}'


class RecorderNode(Node):
    def __init__(self):
        super().__init__('recorder')
        # a bag directory; one that exists (a restarted recorder) is continued with a new segment
        self.declare_parameter('bag_path', 'runs/recorder/bag')
        self.declare_parameter('topics', list(TOPICS))
        self.declare_parameter('flush_period', 1.0)                # s between flushes of complete chunks
        self.declare_parameter('split_size_mb', 0.0)               # > 0: start a new bag after this many MB
        self.declare_parameter('split_duration', 0.0)              # > 0: ... or after this many seconds
        self.declare_parameter('report_period', 10.0)
        topics = list(self.get_parameter('topics').value)
        unknown = [t for t in topics if t not in TOPICS]
        if unknown:
            raise ValueError(f'cannot record {unknown}: known topics are {list(TOPICS)}')
        path = self.get_parameter('bag_path').value
        self.bag = BagWriter(path, {t: type_name(TOPICS[t][0]) for t in topics}, erlap_typestore(),
                             split_bytes=int(self.get_parameter('split_size_mb').value * 1e6),
                             split_seconds=float(self.get_parameter('split_duration').value))
        self.counts = dict.fromkeys(topics, 0)
        self.writers = {topic: self._writer_for(topic) for topic in topics}
        self.subscriptions_by_topic = {topic: self.create_subscription(TOPICS[topic][0], topic, self.writers[topic],
                                                                       TOPICS[topic][1], raw=True)
                                       for topic in topics}
        self.create_timer(float(self.get_parameter('flush_period').value), self.flush)
        self.create_timer(float(self.get_parameter('report_period').value), self.report)
        for torn, n in self.bag.repaired.items():
            self.get_logger().warn(f'{torn} was left without metadata.yaml: repaired, {n} messages recovered')
        self.get_logger().info(f'recording {", ".join(topics)} to {self.bag.bags[-1]}'
                               f'{" (continuing the bag in a new segment)" if self.bag.continued else ""}')

    def _writer_for(self, topic: str):
        def write(data: bytes) -> None:
            if self.bag.write(topic, time.time_ns(), data):
                self.counts[topic] += 1
        return write

    def flush(self) -> None:
        """Take whatever the subscriptions still hold, then write complete chunks. Once, CPU-starved in a test,
        the recorder stopped at 1,561 of 3,000 messages and took nothing more for 50 s (the cause was not
        found; a missed notification of the events executor, which takes one message per notification, would
        look so). The take costs nothing when they hold nothing."""
        for topic, sub in self.subscriptions_by_topic.items():
            with sub.handle:
                while (taken := sub.handle.take_message(sub.msg_type, True)) is not None:
                    self.writers[topic](taken[0])
        self.bag.flush()

    def report(self) -> None:
        again = f'; {self.bag.duplicates} messages already in earlier segments skipped' if self.bag.duplicates else ''
        self.get_logger().info('recorded ' + ', '.join(f'{t} {n}' for t, n in self.counts.items()) + again)

    def close(self) -> None:
        self.bag.close()
        self.report()
        self.get_logger().info(f'bag closed: {", ".join(str(p) for p in self.bag.bags)}')


def main(args=None):
    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    try:
        node = RecorderNode()
    except Exception as err:     # noqa: BLE001 - bad topics, an existing bag directory (WriterError) ...
        print(f'recorder: {err}', file=sys.stderr)
        rclpy.try_shutdown()
        sys.exit(2)
    # The events executor dispatches a message in a few microseconds; the default executors' per-message
    # wait-set rebuild capped a raw subscription at about 3,000 messages/s here (about 30,000 with this).
    executor = EventsExecutor()
    executor.add_node(node)
    stopping = []      # set by SIGINT/SIGTERM; the loop below then closes the bag
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, lambda *_: stopping.append(True))
    try:
        while not stopping and rclpy.ok():
            executor.spin_once(timeout_sec=0.1)
    except ExternalShutdownException:
        pass
    finally:
        node.close()
        node.destroy_node()
        rclpy.try_shutdown()


if __name__ == '__main__':
    main()
