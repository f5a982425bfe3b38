"""System tests: the real sim node as its own process, driven across processes over Fast DDS."""

import math
import time

import numpy as np
import pytest
from action_msgs.msg import GoalStatus
from erlap_msgs.action import ExecutePrimitive
from erlap_msgs.msg import Primitive, PrimitiveResult
from erlap_msgs.srv import ResetEpisode, StepPrimitive
from erlap_sim.env import ErrorCode


@pytest.fixture
def sim(launch, ros):
    node = launch('erlap_sim', 'sim_node', '--ros-args', '-p', 'task:=lift')
    reset = ros.service(ResetEpisode, 'reset_episode')
    step = ros.service(StepPrimitive, 'step_primitive')
    action = ros.action(ExecutePrimitive, 'execute_primitive')
    return node, reset, step, action


def reset_request(session='learner', seed=3, task=''):
    return ResetEpisode.Request(session=session, task=task, seed=seed)


def test_error_codes_mirror_the_message_constants():
    for code in ErrorCode:
        assert getattr(PrimitiveResult, code.name) == code.value


def test_a_task_s_own_cap_resolves_before_a_session_s_env_is_compared():
    """A session keeps its env while a reset asks for the same config: cleanup's own cap L (210) must not
    make every reset rebuild it."""
    import rclpy
    from erlap_sim.sim_node import SimNode
    rclpy.init()
    try:
        node = SimNode()
        config = node._config(ResetEpisode.Request(session='learner', task='cleanup'))
        assert config.max_execution_length == 210
        assert node.make_env(config).config == config
        node.destroy_node()
    finally:
        rclpy.shutdown()


def test_reset_and_execute_round_trip_across_processes(sim, ros):
    node, reset, step, action = sim
    response = ros.call(reset, reset_request())
    assert response.error_code == PrimitiveResult.OK, response.error_message
    spec = response.spec
    assert spec.task == 'lift' and len(response.observation) == spec.observation_dim
    assert [p.name for p in spec.primitives] == ['reach', 'grasp', 'release', 'open', 'micro_move']
    assert spec.max_execution_length == 150
    cube = next(f for f in spec.observation_layout if f.name == 'cube_pos')
    cube_pos = np.array(response.observation[cube.start:cube.start + 3])

    grasp = next(p for p in spec.primitives if p.name == 'grasp')
    target = np.array([*cube_pos, 0.0])
    params = 2 * (target - np.array(grasp.low)) / (np.array(grasp.high) - np.array(grasp.low)) - 1
    feedback = []
    goal = ExecutePrimitive.Goal(session='learner', primitive=Primitive(type=Primitive.GRASP,
                                                                         params=params.tolist()))
    _, answer = ros.execute(action, goal, feedback=lambda msg: feedback.append(msg.feedback.low_level_steps))
    result = answer.result.result
    assert result.error_code == PrimitiveResult.OK, result.error_message
    assert result.execution_length == 20 and result.episode_length == 20 and result.physics_steps == 500
    assert feedback and feedback == sorted(feedback) and feedback[-1] <= 20    # a topic: some may be missed
    assert len(result.observation) == spec.observation_dim
    assert result.progress == pytest.approx(1 / 3)      # F(grasped & F(carried & F goal)): grasped

    up = np.array(params)
    up[2] = 1.0
    lifted = ros.call(step, StepPrimitive.Request(session='learner', primitive=Primitive(
        type=Primitive.REACH, params=up.tolist()))).result
    assert lifted.error_code == PrimitiveResult.OK and lifted.success and lifted.terminal and lifted.progress == 1.0
    assert math.isclose(lifted.reward, (150 - 20) / 150, rel_tol=1e-6)   # success pays the rest of the horizon
    assert node.alive()


def test_cancel_stops_a_primitive_mid_execution(sim, ros):
    node, reset, step, action = sim
    ros.call(reset, reset_request(session='c'))
    handle = ros.on_executor(lambda: action.send_goal_async(ExecutePrimitive.Goal(
        session='c', primitive=Primitive(type=Primitive.REACH, params=[1.0, 1.0, 1.0, 1.0]))))
    ros.on_executor(handle.cancel_goal_async)
    result = ros.on_executor(handle.get_result_async).result.result
    # a 20-step reach takes ~0.3 s here, so the cancel usually lands mid-way; either way nothing is lost
    assert result.error_code in (PrimitiveResult.CANCELED, PrimitiveResult.OK)
    if result.error_code == PrimitiveResult.CANCELED:
        again = ros.call(step, StepPrimitive.Request(session='c', primitive=Primitive(type=Primitive.OPEN,
                                                                                       params=[0.0])))
        assert again.result.error_code == PrimitiveResult.EPISODE_OVER


def test_finished_goals_are_forgotten_after_the_result_timeout(launch, ros):
    # rclpy's default keeps every finished goal 900 s and sends them all in each status message
    launch('erlap_sim', 'sim_node', '--ros-args', '-p', 'action_result_timeout:=0.5')
    reset = ros.service(ResetEpisode, 'reset_episode')
    action = ros.action(ExecutePrimitive, 'execute_primitive')
    ros.call(reset, reset_request(session='t'))
    handle, answer = ros.execute(action, ExecutePrimitive.Goal(session='t', primitive=Primitive(
        type=Primitive.OPEN, params=[0.0])))
    assert answer.status == GoalStatus.STATUS_SUCCEEDED and answer.result.result.error_code == PrimitiveResult.OK
    time.sleep(1.5)
    again = ros.on_executor(handle.get_result_async)
    assert again.status == GoalStatus.STATUS_UNKNOWN      # the server no longer holds it


def test_sessions_are_independent(sim, ros):
    node, reset, step, action = sim
    a = ros.call(reset, reset_request(session='a', seed=11))
    b = ros.call(reset, reset_request(session='b', seed=11, task='stack'))
    assert a.spec.task == 'lift' and b.spec.task == 'stack'
    moved = ros.call(step, StepPrimitive.Request(session='a', primitive=Primitive(
        type=Primitive.REACH, params=[0.0, 0.0, 1.0, 0.0]))).result
    assert moved.error_code == PrimitiveResult.OK
    again = ros.call(reset, reset_request(session='a', seed=11))
    assert np.allclose(again.observation, a.observation)


def test_fuzz_1000_malformed_goals_get_error_codes_and_the_node_keeps_serving(sim, ros):
    node, reset, step, action = sim
    rng = np.random.default_rng(2024)
    ros.call(reset, reset_request(session='fuzz'))
    bad_values = [float('nan'), float('inf'), -float('inf'), 1.5, -7.0, 1e30]
    for i in range(1000):
        kind = i % 6
        session, ptype = 'fuzz', int(rng.integers(0, 5))
        dim = 1 if ptype == Primitive.OPEN else 4
        params = rng.uniform(-1, 1, dim).tolist()
        if kind == 0:
            ptype, want = int(rng.choice([5, 6, 17, 200, 255])), PrimitiveResult.UNKNOWN_TYPE
        elif kind == 1:
            params, want = rng.uniform(-1, 1, int(rng.choice([0, 2, 3, 5, 9]))).tolist(), \
                PrimitiveResult.WRONG_PARAM_COUNT
            if len(params) == dim:
                params.append(0.0)
        elif kind == 2:
            params[int(rng.integers(0, dim))] = float(rng.choice(bad_values[:3]))
            want = PrimitiveResult.NON_FINITE_PARAM
        elif kind == 3:
            params[int(rng.integers(0, dim))] = float(rng.choice(bad_values[3:]))
            want = PrimitiveResult.OUT_OF_RANGE
        elif kind == 4:
            session, want = f'nobody-{i}', PrimitiveResult.UNKNOWN_SESSION
        else:
            session, ptype, params = '', 9, [float('nan')] * int(rng.integers(0, 7))
            want = PrimitiveResult.UNKNOWN_SESSION     # no 'default' session was ever reset
        goal = ExecutePrimitive.Goal(session=session, primitive=Primitive(type=ptype, params=params))
        check(ros, lambda goal=goal: action.send_goal_async(goal), want)
    assert node.alive()
    # still serving real work in the fuzzed session: nothing moved, the episode is intact
    ok = ros.call(step, StepPrimitive.Request(session='fuzz', primitive=Primitive(type=Primitive.OPEN,
                                                                                   params=[0.0]))).result
    assert ok.error_code == PrimitiveResult.OK and ok.episode_length == 1


def check(ros, send_goal, want):
    handle = ros.on_executor(send_goal)
    assert handle.accepted
    result = ros.on_executor(handle.get_result_async).result.result
    assert result.error_code == want, (result.error_code, want, result.error_message)
    assert result.error_message


def test_bad_reset_requests_are_reported(sim, ros):
    node, reset, step, action = sim
    unknown = ros.call(reset, ResetEpisode.Request(session='x', task='juggle'))
    assert unknown.error_code == PrimitiveResult.UNKNOWN_TASK and 'juggle' in unknown.error_message
    mode = ros.call(reset, ResetEpisode.Request(session='x', reward_mode='loud'))
    assert mode.error_code == PrimitiveResult.BAD_REQUEST
    assert ros.call(reset, reset_request(session='x')).error_code == PrimitiveResult.OK
    # an existing session asking for an unknown task gets the same answer
    again = ros.call(reset, ResetEpisode.Request(session='x', task='juggle'))
    assert again.error_code == PrimitiveResult.UNKNOWN_TASK
    assert node.alive()
