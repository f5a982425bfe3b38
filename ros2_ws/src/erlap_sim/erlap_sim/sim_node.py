"""sim_node: serves the MuJoCo primitive environment over ROS 2.

Interfaces (names are relative, so ``--ros-args -r __ns:=/sim1`` moves them all):
  reset_episode      erlap_msgs/srv/ResetEpisode       start an episode in a session (created on first use)
  execute_primitive  erlap_msgs/action/ExecutePrimitive one primitive; feedback per control step; cancellable
  step_primitive     erlap_msgs/srv/StepPrimitive      the same without the action protocol (fast learning path)
  joint_states       sensor_msgs/JointState            after every primitive (header.frame_id = session)
  grip_pose          geometry_msgs/PoseStamped         grip-site pose after every primitive (frame "world")

Every request is validated; errors come back as a result with an error code and the node keeps serving.
"""

from __future__ import annotations

import math
import threading
import time
import traceback
from dataclasses import dataclass

import numpy as np
import rclpy
from erlap_core.experience import TASK_CAP, StepOutcome
from erlap_msgs.action import ExecutePrimitive
from erlap_msgs.msg import ObservationField, PrimitiveResult, PrimitiveSpec, SceneElement, TaskSpec
from erlap_msgs.srv import ResetEpisode, StepPrimitive
from geometry_msgs.msg import PoseStamped
from rclpy.action import ActionServer, CancelResponse, GoalResponse
from rclpy.callback_groups import ReentrantCallbackGroup
from rclpy.executors import ExternalShutdownException, MultiThreadedExecutor, SingleThreadedExecutor
from rclpy.node import Node
from sensor_msgs.msg import JointState

from . import primitives as prim
from .controller import ARM_JOINTS, FINGER_JOINTS
from .env import EnvConfig, ErrorCode, PrimitiveEnv, PrimitiveError, resolve_cap, task_class
from .tasks import TASKS

# The node's parameters and defaults, as config/sim.yaml states them (tested)
SIM_NODE_PARAMETERS = {
    'task': 'lift',                    # default task of sessions whose ResetEpisode names none
    'reward_mode': 'dense',            # dense | sparse
    'library': 'primitives',           # primitives | atomic
    'max_execution_length': TASK_CAP,  # cap L; 0 = the task's own (150 but for cleanup)
    'seed': 0,                         # first placement seed of each session
    'max_sessions': 16,
    'workspace_low': [0.0],            # [x, y, z]; [0.0] = the task's own
    'workspace_high': [0.0],
    'feedback_every': 1,               # control steps between action feedbacks
    'realtime_factor': 0.0,            # control steps paced at this many times real time; 0 = unpaced
    'action_result_timeout': 1.0,      # s a finished goal's result stays available
}


def spec_to_msg(env: PrimitiveEnv) -> TaskSpec:
    spec = env.spec
    msg = TaskSpec(task=spec.task, reward_mode=spec.reward_mode, observation_dim=spec.observation_dim,
                   max_execution_length=spec.max_execution_length, control_period=spec.control_period,
                   max_reward=spec.max_reward, success_reward=spec.success_reward)
    msg.observation_layout = [ObservationField(name=f.name, start=f.start, size=f.size, frame=f.frame, unit=f.unit)
                              for f in spec.observation_layout]
    msg.primitives = [PrimitiveSpec(type=p.type, name=p.name, param_names=list(p.param_names),
                                    param_units=list(p.param_units), low=p.low.tolist(), high=p.high.tolist(),
                                    execution_length=p.execution_length) for p in spec.primitives]
    msg.elements = [SceneElement(name=e.name, kind=e.kind, position_field=e.position_field,
                                 orientation_field=e.orientation_field, yaw_period=e.yaw_period)
                    for e in spec.elements]
    return msg


def result_to_msg(result: StepOutcome) -> PrimitiveResult:
    return PrimitiveResult(error_code=PrimitiveResult.OK, observation=result.observation.tolist(),
                           reward=result.reward, success=result.success, terminal=result.terminal,
                           truncated=result.truncated, execution_length=result.execution_length,
                           episode_length=result.episode_length, physics_steps=result.physics_steps,
                           progress=result.progress)


@dataclass
class Session:
    env: PrimitiveEnv
    lock: threading.Lock
    next_seed: int
    episodes: int = 0


class SimNode(Node):
    def __init__(self):
        super().__init__('sim')
        for name, default in SIM_NODE_PARAMETERS.items():
            self.declare_parameter(name, default)
        self._sessions: dict[str, Session] = {}
        self._sessions_lock = threading.Lock()
        self.create_service(ResetEpisode, 'reset_episode', self._on_reset)
        self.create_service(StepPrimitive, 'step_primitive', self._on_step)
        # The action lives on a second node with its own two-thread executor, so one thread can run a
        # primitive while the other takes its cancel request. The services stay on a single-threaded
        # executor: rclpy's MultiThreadedExecutor lost about one service call in 17,000 here with two
        # clients (a 30 s stall for the learner) and was slower; its experimental EventsExecutor served a
        # primitive no faster (BENCHMARKS.md).
        self.action_node = Node('sim_action', context=self.context)
        self._action = ActionServer(self.action_node, ExecutePrimitive, 'execute_primitive', self._on_execute,
                                    goal_callback=lambda _goal: GoalResponse.ACCEPT,
                                    cancel_callback=lambda _goal: CancelResponse.ACCEPT,
                                    callback_group=ReentrantCallbackGroup(),
                                    # every kept goal is in each status message, and clients ask for the
                                    # result at acceptance: rclpy's default of 900 s halved the rate within
                                    # 1,000 goals, 10 s cost 14-34 % at 35 goals/s (BENCHMARKS.md)
                                    result_timeout=float(self._param('action_result_timeout')))
        self._joint_pub = self.create_publisher(JointState, 'joint_states', 10)
        self._pose_pub = self.create_publisher(PoseStamped, 'grip_pose', 10)
        self.get_logger().info(f'sim ready: default task {self._param("task")!r} '
                               f'({self._param("reward_mode")}), tasks: {", ".join(sorted(TASKS))}')

    def _param(self, name):
        return self.get_parameter(name).value

    def make_env(self, config: EnvConfig) -> PrimitiveEnv:
        """A session's executor of primitives: the MuJoCo core here; a driver overrides this with its robot's."""
        return PrimitiveEnv(config)

    # -- sessions -----------------------------------------------------------------------------
    def _config(self, request: ResetEpisode.Request) -> EnvConfig:
        config = EnvConfig(task=request.task or self._param('task'),
                           reward_mode=request.reward_mode or self._param('reward_mode'),
                           library=request.library or self._param('library'),
                           max_execution_length=int(self._param('max_execution_length')))
        task = task_class(config.task)
        low, high = list(self._param('workspace_low')), list(self._param('workspace_high'))
        config.workspace = (prim.Workspace(tuple(low), tuple(high), task.workspace.yaw)
                            if len(low) == 3 and len(high) == 3 else task.workspace)
        # resolved here, so a session's env compares equal to the next reset's config
        config.max_execution_length = resolve_cap(config.task, config.max_execution_length)
        return config

    def _on_reset(self, request: ResetEpisode.Request, response: ResetEpisode.Response):
        name = request.session or 'default'
        try:
            config = self._config(request)
            with self._sessions_lock:
                session = self._sessions.get(name)
                if session is None and len(self._sessions) >= self._param('max_sessions'):
                    raise PrimitiveError(ErrorCode.BAD_REQUEST, f'too many sessions ({len(self._sessions)}); '
                                         'raise max_sessions or reuse one')
                if session is None:
                    start = int(self._param('seed')) + 1_000_003 * len(self._sessions)
                    session = Session(self.make_env(config), threading.Lock(), start)
                    self._sessions[name] = session
            self.admit(name)
            with session.lock:
                env = session.env
                if env.config != config:      # another task, mode, library, cap or workspace
                    env = session.env = self.make_env(config)
                if request.seed >= 0:
                    seed = int(request.seed) % 2**32
                else:
                    seed, session.next_seed = session.next_seed % 2**32, session.next_seed + 1
                obs = env.reset(seed)
                session.episodes += 1
                response.episode_id = f'{name}-{session.episodes}'
                response.seed = seed
                response.observation = obs.tolist()
                response.spec = spec_to_msg(env)
            response.error_code = PrimitiveResult.OK
        except PrimitiveError as err:
            response.error_code, response.error_message = int(err.code), err.message
            if err.code != ErrorCode.ARM_BUSY:       # a client waiting its turn asks many times
                self.get_logger().warning(f'reset_episode({name!r}): {err.message}')
        except Exception as err:  # the node keeps serving whatever happens
            response.error_code = PrimitiveResult.INTERNAL_ERROR
            response.error_message = f'{type(err).__name__}: {err}'
            self.get_logger().error(f'reset_episode({name!r}) failed:\n{traceback.format_exc()}')
        return response

    def _execute(self, session_name: str, primitive, on_control_step=None) -> PrimitiveResult:
        name = session_name or 'default'
        session = self._sessions.get(name)
        if session is None:
            return PrimitiveResult(error_code=PrimitiveResult.UNKNOWN_SESSION,
                                   error_message=f'unknown session {name!r}: call reset_episode first')
        with session.lock:
            env, failed = session.env, False
            try:
                result = result_to_msg(env.step(int(primitive.type), np.asarray(primitive.params, dtype=float),
                                                self._paced(on_control_step, env.spec.control_period)))
            except PrimitiveError as err:
                result = PrimitiveResult(error_code=int(err.code), error_message=err.message,
                                         observation=env.observation.tolist(), episode_length=env.episode_length,
                                         truncated=err.code == ErrorCode.CAP_EXCEEDED)
            except Exception as err:
                env.done, failed = True, True
                self.get_logger().error(f'primitive in session {name!r} failed:\n{traceback.format_exc()}')
                result = PrimitiveResult(error_code=PrimitiveResult.INTERNAL_ERROR,
                                         error_message=f'{type(err).__name__}: {err}; the episode is over')
            if not failed:
                self._publish_state(name, env)
        self.after_step(name, result)
        return result

    def _paced(self, on_control_step, period: float):
        """``on_control_step``, first waiting until the control step is due at ``realtime_factor``: to watch
        the arm at its real speed, or to stand in for a driver whose arm takes its control period."""
        factor = float(self._param('realtime_factor'))
        if factor <= 0.0:
            return on_control_step
        start = time.monotonic()

        def paced(done: int, total: int) -> bool:
            time.sleep(max(0.0, start + done * period / factor - time.monotonic()))
            return on_control_step is None or on_control_step(done, total)
        return paced

    # -- hooks of a driver with one arm for all sessions (the sim gives each session a world of its own)
    def admit(self, session: str) -> None:
        """Before a session's reset: raise PrimitiveError(ARM_BUSY) while another session's episode holds the arm."""

    def after_step(self, session: str, result: PrimitiveResult) -> None:
        """After each primitive request of a session, answered with ``result``."""

    def _on_step(self, request: StepPrimitive.Request, response: StepPrimitive.Response):
        response.result = self._execute(request.session, request.primitive)
        return response

    def _on_execute(self, goal_handle):
        goal = goal_handle.request
        every = max(1, int(self._param('feedback_every')))
        feedback = ExecutePrimitive.Feedback()

        def on_control_step(done: int, total: int) -> bool:
            if goal_handle.is_cancel_requested:
                return False
            if done % every == 0 or done == total:
                feedback.low_level_steps, feedback.execution_length = done, total
                goal_handle.publish_feedback(feedback)
            return True

        result = self._execute(goal.session, goal.primitive, on_control_step)
        if result.error_code == PrimitiveResult.CANCELED:
            goal_handle.canceled()
        else:
            goal_handle.succeed()
        return ExecutePrimitive.Result(result=result)

    def _publish_state(self, session: str, env: PrimitiveEnv) -> None:
        stamp = self.get_clock().now().to_msg()
        data, ctrl = env.data, env.controller
        joints = JointState()
        joints.header.stamp, joints.header.frame_id = stamp, session
        joints.name = list(ARM_JOINTS + FINGER_JOINTS)
        qpos = np.concatenate((data.qpos[ctrl.arm_qpos], data.qpos[ctrl.finger_qpos]))
        qvel = np.concatenate((data.qvel[ctrl.arm_dofs], data.qvel[env.model.jnt_dofadr[
            [env.model.joint(n).id for n in FINGER_JOINTS]]]))
        joints.position, joints.velocity = qpos.tolist(), qvel.tolist()
        self._joint_pub.publish(joints)
        pos, yaw = ctrl.grip_pose()
        pose = PoseStamped()
        pose.header.stamp, pose.header.frame_id = stamp, 'world'
        pose.pose.position.x, pose.pose.position.y, pose.pose.position.z = (float(v) for v in pos)
        # hand pointing down, turned by yaw: q = Rz(yaw) * Rx(pi)
        pose.pose.orientation.x = math.cos(yaw / 2)
        pose.pose.orientation.y = math.sin(yaw / 2)
        pose.pose.orientation.w = 0.0          # the message's default is 1, which would break the unit norm
        self._pose_pub.publish(pose)


def main(args=None, node_class=None):
    rclpy.init(args=args)
    node = (node_class or SimNode)()
    actions = MultiThreadedExecutor(num_threads=2)
    actions.add_node(node.action_node)
    action_thread = threading.Thread(target=actions.spin, daemon=True)
    action_thread.start()
    services = SingleThreadedExecutor()
    services.add_node(node)
    try:
        # not spin(): once, after SIGTERM, the action thread ended but this wait never woke (a missed
        # wake-up); a bounded wait re-checks the context twice a second
        while rclpy.ok():
            services.spin_once(timeout_sec=0.5)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        actions.shutdown(timeout_sec=5.0)
        action_thread.join(timeout=10)
        node.action_node.destroy_node()
        node.destroy_node()
        rclpy.try_shutdown()


if __name__ == '__main__':
    main()
