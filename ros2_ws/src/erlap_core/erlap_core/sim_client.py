"""A session of a sim node, or of a real-robot driver serving the same interfaces, as a PrimitiveEnvironment.

``SimClient`` sends a request, then lets the caller work (``while_waiting``) until the response arrives. The
node's executor spins either in another thread, or (``spin_here``, the learner) in the waiting thread.
Primitives go either through the ``step_primitive`` service (the fast path in simulation) or the
``execute_primitive`` action (what a real arm's driver is built around).
"""

from __future__ import annotations

import threading
import time

import numpy as np
from erlap_msgs.action import ExecutePrimitive
from erlap_msgs.msg import Primitive, PrimitiveResult
from erlap_msgs.srv import ResetEpisode, StepPrimitive
from rclpy.action import ActionClient
from rclpy.node import Node

from .calls import FIRST_RETRY, call_on_executor, call_service, call_service_retrying
from .experience import EnvInfo, StepOutcome
from .messages import floats, info_from_spec

INTERFACES = ('service', 'action')
# A driver with one arm for several sessions answers a reset ARM_BUSY while another session's episode runs
# (at most L = 150 control steps, 7.5 s at 20 Hz, plus its reset): ask again every ARM_POLL s, for ARM_WAIT s.
ARM_POLL, ARM_WAIT = 0.05, 120.0
# The parameters every node with a sim session declares, with their defaults (the session's differs).
SIM_PARAMETERS = {
    'task': 'lift',                # task the sessions reset to
    'reward_mode': 'dense',        # dense | sparse
    'library': 'primitives',       # primitives | atomic (flat SAC)
    'sim_namespace': '',           # namespace of the sim node, e.g. /sim1
    'session': '',                 # the node's own sim session
    'sim_timeout': 10.0,           # s without an answer before the sim counts as gone
    # s before an unanswered reset is sent again, doubling after each (a first answer can be lost while
    # DDS discovery completes); a driver whose physical reset takes longer sets more than it takes
    'reset_retry': FIRST_RETRY,
    'sim_interface': 'service',    # service (step_primitive, the fast path) | action (execute_primitive)
}


class SimClient:
    INTERFACES = INTERFACES

    def __init__(self, node: Node, session: str, task: str = '', reward_mode: str = '', library: str = '',
                 namespace: str = '', timeout: float = 30.0, interface: str = 'service',
                 reset_retry: float = FIRST_RETRY, spin_here: bool = False):
        if interface not in INTERFACES:
            raise ValueError(f'unknown sim interface {interface!r}; use {" or ".join(INTERFACES)}')
        if not reset_retry > 0:
            raise ValueError(f'reset_retry must be positive, got {reset_retry}')
        self.node, self.session, self.timeout, self.interface = node, session, timeout, interface
        self.reset_retry, self.spin_here = reset_retry, spin_here
        self.task, self.reward_mode, self.library = task, reward_mode, library
        prefix = namespace.rstrip('/') + '/' if namespace else ''
        self.reset_client = node.create_client(ResetEpisode, prefix + 'reset_episode')
        self.step_client = node.create_client(StepPrimitive, prefix + 'step_primitive')
        self.action_name = prefix + 'execute_primitive'
        self.action_client = ActionClient(node, ExecutePrimitive, self.action_name) if interface == 'action' else None
        self.info: EnvInfo | None = None
        self.spec = None

    @classmethod
    def from_parameters(cls, node: Node, session: str, spin_here: bool = False) -> 'SimClient':
        """Declare the SIM_PARAMETERS on ``node`` (``session`` as the session's default) and connect them."""
        p = {name: node.declare_parameter(name, session if name == 'session' else default).value
             for name, default in SIM_PARAMETERS.items()}
        return cls(node, p['session'], p['task'], p['reward_mode'], p['library'], p['sim_namespace'],
                   float(p['sim_timeout']), p['sim_interface'], float(p['reset_retry']), spin_here)

    @property
    def spin(self):
        """The executor a wait spins in this thread, or None where another thread spins it."""
        return self.node.executor if self.spin_here else None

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

    def reset(self, seed: int):
        """A new episode in this session (a negative seed: the sim's next placement); (observation, info)."""
        request = ResetEpisode.Request(session=self.session, task=self.task, reward_mode=self.reward_mode,
                                       seed=int(seed), library=self.library)
        deadline = time.monotonic() + ARM_WAIT
        while True:
            response = call_service_retrying(self.reset_client, request, self.timeout, self.reset_retry,
                                             on_retry=self._log_retry, spin=self.spin)
            if response.error_code != PrimitiveResult.ARM_BUSY:
                break
            if time.monotonic() > deadline:
                raise ConnectionError(f'no turn on the arm in {ARM_WAIT:g} s: {response.error_message}')
            self._pause(ARM_POLL)
        if response.error_code != PrimitiveResult.OK:
            raise ValueError(f'the sim refused to reset: {response.error_message}')
        if self.info is None or self.spec != response.spec:
            self.spec = response.spec
            self.info = info_from_spec(response.spec, self.library or 'primitives')
        return np.asarray(response.observation, np.float32), self.info

    def serve(self, timeout: float) -> None:
        """Run one of this node's ready callbacks, waiting up to ``timeout`` s for one, where this thread is
        the one that spins them; elsewhere (another thread spins them) just wait."""
        if self.spin is None:
            time.sleep(timeout)
        else:
            self.spin.spin_once(timeout_sec=timeout)

    def _pause(self, seconds: float) -> None:
        """Wait, serving this node's callbacks meanwhile where this thread is the one that spins them."""
        if self.spin is None:
            time.sleep(seconds)
            return
        end = time.monotonic() + seconds
        while (left := end - time.monotonic()) > 0:
            self.spin.spin_once(timeout_sec=left)

    def _log_retry(self, attempt: int, waited: float) -> None:
        self.node.get_logger().warn(f'reset_episode: no answer in {waited:g} s (attempt {attempt}); asking again',
                                    throttle_duration_sec=5.0)

    def step(self, ptype, params, while_waiting=None) -> StepOutcome:
        primitive = Primitive(type=int(ptype), params=floats(params))
        if self.action_client is None:
            r = call_service(self.step_client, StepPrimitive.Request(session=self.session, primitive=primitive),
                             self.timeout, while_waiting, self.spin).result
        else:
            r = self._execute(ExecutePrimitive.Goal(session=self.session, primitive=primitive), while_waiting)
        return StepOutcome(np.asarray(r.observation, np.float32), float(r.reward), r.success, r.terminal,
                           r.truncated, int(r.execution_length), int(r.episode_length), int(r.error_code),
                           r.error_message, int(r.physics_steps), float(r.progress))

    def _execute(self, goal, while_waiting) -> PrimitiveResult:
        """One ExecutePrimitive goal, accepted and finished (requests start on the executor thread)."""
        if not self.action_client.server_is_ready():
            raise ConnectionError(f'{self.action_name} is not available')
        executor, name, timeout = self.node.executor, self.action_name, self.timeout
        handle = call_on_executor(executor, lambda: self.action_client.send_goal_async(goal), timeout, name,
                                  while_waiting, self.spin)
        if not handle.accepted:
            raise ConnectionError(f'{name} rejected the goal')
        return call_on_executor(executor, handle.get_result_async, timeout, name, while_waiting,
                                self.spin).result.result
