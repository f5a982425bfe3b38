"""ROS glue shared by the learner and evolver nodes: the sim as a PrimitiveEnvironment, message conversion.

``SimClient`` needs the node's executor spinning in another thread (both nodes do that): it sends a
request, then lets the caller work (``while_waiting``) until the response arrives. Primitives go either
through the ``step_primitive`` service (the fast path in simulation) or the ``execute_primitive`` action
(what a real arm's driver is built around).
"""

from __future__ import annotations

import os
import signal
import sys
import threading
import time

import numpy as np
import rclpy
from erlap_msgs.msg import Primitive, PrimitiveResult, PrimitiveSequence, Transition
from erlap_msgs.action import ExecutePrimitive
from erlap_msgs.srv import ResetEpisode, StepPrimitive
from rclpy.action import ActionClient
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.signals import SignalHandlerOptions

from .learner import EnvInfo, EpisodeRecord, Experience, StepOutcome
from .policies import ActionSpace

# Experience must not be dropped: reliable, with histories deep enough to absorb a burst of 100,000
# transitions while a subscriber catches up. (KEEP_ALL measured far slower here: rclpy + Fast DDS
# throttled the publisher to about 2,000 messages/s and still lost samples.) Writers keep that history
# for late joiners (transient local): a volatile reader misses what a writer sent between its start and
# the end of discovery, which lost a restarted learner's first episodes from the bag.
EXPERIENCE_QOS = QoSProfile(depth=100_000, history=HistoryPolicy.KEEP_LAST, reliability=ReliabilityPolicy.RELIABLE,
                            durability=DurabilityPolicy.TRANSIENT_LOCAL)
# Readers that act on experience (the learner adding to D) take only what is sent after they joined: a
# resumed learner's checkpoint already holds what it added before, and the history would add it twice.
LIVE_EXPERIENCE_QOS = QoSProfile(depth=100_000, history=HistoryPolicy.KEEP_LAST,
                                 reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE)
# Periodic status (learner stats, population summaries): the last few, latched for late joiners.
STATUS_QOS = QoSProfile(depth=10, history=HistoryPolicy.KEEP_LAST, reliability=ReliabilityPolicy.RELIABLE,
                        durability=DurabilityPolicy.TRANSIENT_LOCAL)
EXPERIENCE_TOPIC = '/erlap/experience'
RL_SEQUENCES_TOPIC = '/erlap/rl_sequences'
STATS_TOPIC = '/erlap/learner_stats'
POPULATION_TOPIC = '/erlap/population'
INSTANTIATE_SERVICE = '/erlap/instantiate_primitive'
POLL_PERIOD = 2e-4    # s between checks of a pending response when there is nothing else to do


def floats(values) -> list[float]:
    """A float32[] message field from any array-like (rosidl takes Python floats, not numpy scalars)."""
    return np.asarray(values, np.float64).ravel().tolist()


def info_from_spec(spec, library: str) -> EnvInfo:
    types = tuple(int(p.type) for p in spec.primitives)
    return EnvInfo(spec.task, spec.reward_mode, library, int(spec.observation_dim),
                   ActionSpace(types, tuple(len(p.low) for p in spec.primitives)),
                   tuple(int(p.execution_length) for p in spec.primitives), int(spec.max_execution_length))


def experience_to_msg(e: Experience, task: str, stamp) -> Transition:
    msg = Transition(episode_id=e.episode_id, step=e.step, task=task, state=floats(e.state),
                     reward=float(e.reward), next_state=floats(e.next_state),
                     terminal=bool(e.terminal), truncated=bool(e.truncated), success=bool(e.success),
                     execution_length=int(e.execution_length), source=e.source)
    msg.header.stamp = stamp
    msg.primitive = Primitive(type=int(e.ptype), params=floats(e.params))
    return msg


def msg_to_experience(msg: Transition) -> Experience:
    return Experience(msg.episode_id, msg.step, np.asarray(msg.state, np.float32), int(msg.primitive.type),
                      np.asarray(msg.primitive.params, np.float32), float(msg.reward),
                      np.asarray(msg.next_state, np.float32), msg.terminal, msg.truncated, msg.success,
                      msg.execution_length, msg.source)


def sequence_to_msg(record: EpisodeRecord, task: str, origin: str = 'rl') -> PrimitiveSequence:
    return PrimitiveSequence(
        id=record.episode_id, fitness=float(record.fitness), origin=origin, task=task, seed=record.seed,
        success=record.success, execution_length=record.execution_length,
        primitives=[Primitive(type=int(t), params=floats(p)) for t, p in record.primitives])


def wait_future(future, timeout: float, what: str, while_waiting=None, on_timeout=None):
    """Wait for an rclpy future, letting ``while_waiting()`` work meanwhile (until it returns False).
    Polled: the executor thread completes the future as soon as the answer is taken, whereas a
    done-callback waits for the executor's next wake-up. ConnectionError after ``timeout`` s."""
    deadline = time.monotonic() + timeout
    while not future.done():
        if while_waiting is not None and while_waiting():
            continue
        if time.monotonic() > deadline:
            if on_timeout is not None:
                on_timeout()
            raise ConnectionError(f'{what}: no answer within {timeout} s')
        time.sleep(POLL_PERIOD)
    return future.result()


def call_on_executor(executor, start_request, timeout: float, what: str, while_waiting=None):
    """Start an rclpy request on the executor thread (``start_request()`` returns its future) and wait for
    the answer. rclpy's ActionClient registers a request only after sending it, and an answer its executor
    takes in between is dropped ("Ignoring unexpected goal response"): action calls must start there."""
    started = wait_future(executor.create_task(start_request), timeout, what, while_waiting)
    return wait_future(started, timeout, what, while_waiting)


def call_service(client, request, timeout: float, while_waiting=None):
    """Call a service and wait for its answer (see wait_future). ConnectionError if the server is absent
    or silent for ``timeout`` s."""
    if not client.service_is_ready():
        raise ConnectionError(f'{client.srv_name} is not available')
    future = client.call_async(request)
    return wait_future(future, timeout, client.srv_name, while_waiting,
                       lambda: client.remove_pending_request(future))


def run_node(node_class, args=None) -> None:
    """Main of a node whose work loop runs in the main thread (``node.run()``) while a single-threaded
    executor serves its callbacks in the background. SIGINT/SIGTERM set ``node.stop``; the loop then
    saves its state and returns.

    Single-threaded on purpose: rclpy's MultiThreadedExecutor spins hot on a subscription that receives
    its own node's messages (measured: 73 ms instead of 8 ms per sim call, a core burnt)."""
    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    try:
        node = node_class()
    except ValueError as err:       # a bad parameter value: say which, no traceback
        print(f'{node_class.__name__}: {err}', file=sys.stderr)
        rclpy.try_shutdown()
        sys.exit(2)
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, lambda *_: node.stop.set())
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    spinner = threading.Thread(target=executor.spin, daemon=True)
    spinner.start()
    code = 0
    try:
        node.run()
    except ExternalShutdownException:
        pass
    except Exception as err:        # noqa: BLE001 - report; run() saved what it had in its finally
        node.get_logger().fatal(f'{node.get_name()} failed: {err!r}')
        code = 1
    executor.shutdown(timeout_sec=5.0)
    spinner.join(timeout=10)
    if spinner.is_alive():
        # state is saved; a callback that never returns (seen once, after its peers died) must not keep
        # a stopping node alive
        node.get_logger().error('executor did not stop; exiting anyway')
        os._exit(code)
    node.destroy_node()
    rclpy.try_shutdown()
    sys.exit(code)


class SimClient:
    """A session of a sim node (or any driver serving the same interfaces) as a PrimitiveEnvironment."""

    INTERFACES = ('service', 'action')

    def __init__(self, node: Node, session: str, task: str = '', reward_mode: str = '', library: str = '',
                 namespace: str = '', timeout: float = 30.0, interface: str = 'service'):
        if interface not in self.INTERFACES:
            raise ValueError(f'unknown sim interface {interface!r}; use {" or ".join(self.INTERFACES)}')
        self.node, self.session, self.timeout, self.interface = node, session, timeout, interface
        self.task, self.reward_mode, self.library = task, reward_mode, library
        prefix = namespace.rstrip('/') + '/' if namespace else ''
        self.reset_client = node.create_client(ResetEpisode, prefix + 'reset_episode')
        self.step_client = node.create_client(StepPrimitive, prefix + 'step_primitive')
        self.action_name = prefix + 'execute_primitive'
        self.action_client = ActionClient(node, ExecutePrimitive, self.action_name) if interface == 'action' else None
        self.info: EnvInfo | None = None
        self.spec = None

    def connect(self, stop: threading.Event) -> EnvInfo | None:
        """Wait (logging every 10 s) until the sim answers a reset; its task spec, or None if stopped first."""
        log = self.node.get_logger()
        while not stop.is_set():
            if self.wait_for_sim(2.0):
                try:
                    return self.reset(0)[1]
                except ConnectionError as err:
                    log.warn(f'sim not answering ({err}); retrying')
            else:
                log.info('waiting for the sim (reset_episode, step_primitive)...', throttle_duration_sec=10.0)
        return None

    def wait_for_sim(self, timeout: float) -> bool:
        if not self.reset_client.wait_for_service(timeout_sec=timeout):
            return False
        if self.action_client is not None:
            return self.action_client.wait_for_server(timeout_sec=timeout)
        return self.step_client.wait_for_service(timeout_sec=timeout)

    def _call(self, client, request, while_waiting=None):
        return call_service(client, request, self.timeout, while_waiting)

    def reset(self, seed: int):
        request = ResetEpisode.Request(session=self.session, task=self.task, reward_mode=self.reward_mode,
                                       seed=int(seed), library=self.library)
        response = self._call(self.reset_client, request)
        if response.error_code != PrimitiveResult.OK:
            raise ValueError(f'the sim refused to reset: {response.error_message}')
        if self.info is None or self.spec != response.spec:
            self.spec = response.spec
            self.info = info_from_spec(response.spec, self.library or 'primitives')
        return np.asarray(response.observation, np.float32), self.info

    def step(self, ptype, params, while_waiting=None) -> StepOutcome:
        primitive = Primitive(type=int(ptype), params=floats(params))
        if self.action_client is None:
            r = self._call(self.step_client, StepPrimitive.Request(session=self.session, primitive=primitive),
                           while_waiting).result
        else:
            r = self._execute(ExecutePrimitive.Goal(session=self.session, primitive=primitive), while_waiting)
        return StepOutcome(np.asarray(r.observation, np.float32), float(r.reward), r.success, r.terminal,
                           r.truncated, int(r.execution_length), int(r.episode_length), int(r.error_code),
                           r.error_message)

    def _execute(self, goal, while_waiting) -> PrimitiveResult:
        """One ExecutePrimitive goal, accepted and finished (requests start on the executor thread)."""
        if not self.action_client.server_is_ready():
            raise ConnectionError(f'{self.action_name} is not available')
        executor, name, timeout = self.node.executor, self.action_name, self.timeout
        handle = call_on_executor(executor, lambda: self.action_client.send_goal_async(goal), timeout, name,
                                  while_waiting)
        if not handle.accepted:
            raise ConnectionError(f'{name} rejected the goal')
        return call_on_executor(executor, handle.get_result_async, timeout, name, while_waiting).result.result
