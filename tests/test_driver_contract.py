"""The driver contract of docs/driver.md, checked against any node that serves the interfaces.

By default the test runs against the sim node and against erlap_driver_skeleton. To check another driver
(a real arm, another simulator), run it first, then:
    ERLAP_DRIVER_NAMESPACE=/my_arm ERLAP_DRIVER_SESSION=arm scripts/test tests/test_driver_contract.py -n 0
(``-n 0``: one test at a time, since they share the driver's session.) Only the interfaces are used:
names, types, the TaskSpec it reports, results and error codes. The test moves the robot with REACH
primitives inside the reported workspace only.
"""

from __future__ import annotations

import math
import os
import threading
import time

import numpy as np
import pytest
from erlap_msgs.action import ExecutePrimitive
from erlap_msgs.msg import Primitive, PrimitiveResult, SceneElement
from erlap_msgs.srv import ResetEpisode, StepPrimitive
from geometry_msgs.msg import PoseStamped
from sensor_msgs.msg import JointState

EXTERNAL = os.environ.get('ERLAP_DRIVER_NAMESPACE')
SESSION = os.environ.get('ERLAP_DRIVER_SESSION', 'contract')
JOINTS = [f'joint{k}' for k in range(1, 8)] + ['finger_left', 'finger_right']


# without an external driver: the sim node, and the skeleton driver of docs/driver.md (its loopback arm)
LOCAL = {'sim': ('erlap_sim', 'sim_node'), 'skeleton': ('erlap_driver_skeleton', 'driver_node')}


@pytest.fixture(params=['external'] if EXTERNAL else list(LOCAL))
def driver(request, launch, ros):
    if EXTERNAL is None:
        # a local driver runs unpaced, unless the test asks for its control steps to take real time
        realtime = request.node.get_closest_marker('realtime')
        pace = ['-p', 'realtime_factor:=1.0'] if realtime else []
        launch(*LOCAL[request.param], '--ros-args', '-p', 'task:=lift', *pace, '-r', '__ns:=/contract')
    ns = (EXTERNAL or '/contract').rstrip('/')
    return {'ns': ns, 'kind': request.param, 'reset': ros.service(ResetEpisode, f'{ns}/reset_episode', timeout=60),
            'step': ros.service(StepPrimitive, f'{ns}/step_primitive'),
            'action': ros.action(ExecutePrimitive, f'{ns}/execute_primitive')}


def reset(ros, driver, seed=1):
    response = ros.call(driver['reset'], ResetEpisode.Request(session=SESSION, seed=seed))
    assert response.error_code == PrimitiveResult.OK, response.error_message
    return response


def step(ros, driver, ptype, params, session=SESSION):
    request = StepPrimitive.Request(session=session)
    request.primitive = Primitive(type=ptype, params=[float(v) for v in params])
    return ros.call(driver['step'], request, timeout=120).result


def test_task_spec_is_self_consistent(ros, driver):
    response = reset(ros, driver)
    spec = response.spec
    assert spec.task and spec.reward_mode in ('dense', 'sparse') and spec.max_execution_length > 0
    assert spec.control_period > 0 and spec.max_reward > 0
    # the layout tiles the observation exactly, in order, with units and frames named
    start = 0
    for field in spec.observation_layout:
        assert field.start == start and field.size > 0 and field.name and field.unit
        start += field.size
    assert start == spec.observation_dim == len(response.observation)
    assert all(math.isfinite(v) for v in response.observation)
    assert spec.primitives, 'a driver serves at least one primitive type'
    for p in spec.primitives:
        assert p.type in (0, 1, 2, 3, 4, 5) and p.name and p.execution_length > 0
        assert len(p.param_names) == len(p.param_units) == len(p.low) == len(p.high) > 0
        assert all(lo < hi for lo, hi in zip(p.low, p.high))
    assert len({p.type for p in spec.primitives}) == len(spec.primitives)


def test_scene_elements_are_located_by_observation_fields(ros, driver):
    # what object-frame genes anchor to (docs/driver.md): the grip's pose, and each element's position and
    # orientation by field name, so a driver that reports objects from perception gets the same evolver
    first, other = reset(ros, driver, seed=1), reset(ros, driver, seed=2)
    spec = first.spec
    fields = {f.name: f for f in spec.observation_layout}
    assert fields['grip_pos'].size == 3 and fields['grip_yaw_cos_sin'].size == 2
    assert spec.elements, 'a driver lists the objects and places its primitives act on'
    assert len({e.name for e in spec.elements}) == len(spec.elements)
    moved = False
    for e in spec.elements:
        assert e.kind in (SceneElement.OBJECT, SceneElement.GOAL) and e.name
        assert fields[e.position_field].size == 3
        assert 0.0 <= e.yaw_period <= 2 * math.pi + 1e-6
        if e.orientation_field:
            q = np.asarray(first.observation)[fields[e.orientation_field].start:][:4]
            assert fields[e.orientation_field].size == 4 and abs(np.linalg.norm(q) - 1) < 1e-3
        f = fields[e.position_field]
        moved |= not np.allclose(first.observation[f.start:f.start + 3], other.observation[f.start:f.start + 3])
    assert moved or EXTERNAL, 'the sim places its objects by the seed'


def test_a_primitive_charges_its_length_and_returns_a_full_result(ros, driver):
    spec = reset(ros, driver).spec
    p = spec.primitives[0]
    result = step(ros, driver, p.type, np.zeros(len(p.low)))
    assert result.error_code == PrimitiveResult.OK, result.error_message
    assert result.execution_length == p.execution_length == result.episode_length
    assert len(result.observation) == spec.observation_dim and all(math.isfinite(v) for v in result.observation)
    assert math.isfinite(result.reward) and result.reward <= spec.max_reward + 1e-6
    assert not (result.success and not result.terminal)       # success ends the episode


def test_malformed_requests_get_their_error_codes_and_move_nothing(ros, driver):
    spec = reset(ros, driver).spec
    p = spec.primitives[0]
    dim = len(p.low)
    unknown_type = next(t for t in range(256) if t not in {q.type for q in spec.primitives})
    cases = [
        (p.type, [0.0] * (dim + 1), PrimitiveResult.WRONG_PARAM_COUNT),
        (p.type, [float('nan')] + [0.0] * (dim - 1), PrimitiveResult.NON_FINITE_PARAM),
        (p.type, [float('inf')] + [0.0] * (dim - 1), PrimitiveResult.NON_FINITE_PARAM),
        (p.type, [1.5] + [0.0] * (dim - 1), PrimitiveResult.OUT_OF_RANGE),
        (unknown_type, [0.0] * dim, PrimitiveResult.UNKNOWN_TYPE),
    ]
    for ptype, params, code in cases:
        result = step(ros, driver, ptype, params)
        assert result.error_code == code and result.error_message, (ptype, params, result.error_message)
        assert result.execution_length == 0 and result.reward == 0.0
    assert step(ros, driver, p.type, [0.0] * dim, session='never-reset-' + SESSION).error_code \
        == PrimitiveResult.UNKNOWN_SESSION
    assert ros.call(driver['reset'], ResetEpisode.Request(session=SESSION, task='no_such_task')).error_code \
        == PrimitiveResult.UNKNOWN_TASK
    # and the episode is intact: a valid primitive still runs from length 0
    ok = step(ros, driver, p.type, np.zeros(dim))
    assert ok.error_code == PrimitiveResult.OK and ok.episode_length == p.execution_length


def run_to_the_end(ros, driver, spec, session=SESSION):
    """Small moves of the shortest primitive until the episode ends; (the last length run, the last result)."""
    shortest = min(spec.primitives, key=lambda p: p.execution_length)
    rng = np.random.default_rng(0)
    length, last = 0, None
    for _ in range(spec.max_execution_length // shortest.execution_length + 2):
        last = step(ros, driver, shortest.type, rng.uniform(-0.2, 0.2, len(shortest.low)), session)
        if last.error_code != PrimitiveResult.OK or last.terminal or last.truncated:
            break
        length = last.episode_length
    return length, last


def test_the_cap_ends_the_episode_and_nothing_runs_after_it(ros, driver):
    spec = reset(ros, driver).spec
    shortest = min(spec.primitives, key=lambda p: p.execution_length)
    dim = len(shortest.low)
    length, last = run_to_the_end(ros, driver, spec)
    assert last.error_code in (PrimitiveResult.OK, PrimitiveResult.CAP_EXCEEDED)
    assert last.terminal or last.truncated or last.error_code == PrimitiveResult.CAP_EXCEEDED
    assert max(length, last.episode_length) <= spec.max_execution_length
    after = step(ros, driver, shortest.type, np.zeros(dim))
    assert after.error_code == PrimitiveResult.EPISODE_OVER


def test_a_second_session_has_a_world_of_its_own_or_waits_its_turn_on_the_arm(ros, driver):
    """A simulator may give each session a world; a driver with one arm serves their episodes in turn: a
    reset is answered ARM_BUSY while another session's episode runs, and SimClient's reset waits for it."""
    from erlap_core.sim_client import SimClient
    spec = reset(ros, driver).spec
    other = f'{SESSION}-other'
    answer = ros.call(driver['reset'], ResetEpisode.Request(session=other, seed=2))
    assert answer.error_code == {'sim': PrimitiveResult.OK, 'skeleton': PrimitiveResult.ARM_BUSY}.get(
        driver['kind'], answer.error_code), answer.error_message
    if answer.error_code == PrimitiveResult.OK:                  # a world of its own: the two are independent
        p = spec.primitives[0]
        assert step(ros, driver, p.type, np.zeros(len(p.low)), other).episode_length == p.execution_length
        assert step(ros, driver, p.type, np.zeros(len(p.low))).episode_length == p.execution_length
        return
    assert answer.error_code == PrimitiveResult.ARM_BUSY and SESSION in answer.error_message
    assert step(ros, driver, spec.primitives[0].type, np.zeros(len(spec.primitives[0].low))).error_code \
        == PrimitiveResult.OK                                    # the first session's episode goes on
    ended = threading.Event()

    def end_first_episode():
        run_to_the_end(ros, driver, spec)
        ended.set()

    worker = threading.Thread(target=end_first_episode)
    client = SimClient(ros.node, other, namespace=driver['ns'], timeout=60.0)
    worker.start()
    obs, _ = client.reset(2)                                     # waits its turn
    assert ended.is_set() and len(obs) == spec.observation_dim
    worker.join()
    mine = ros.call(driver['reset'], ResetEpisode.Request(session=SESSION, seed=1))
    assert mine.error_code == PrimitiveResult.ARM_BUSY and other in mine.error_message


@pytest.mark.realtime      # as a real arm: a cancel then lands mid-motion on any CPU, under any load
def test_action_gives_feedback_per_control_step_and_honours_cancel(ros, driver):
    spec = reset(ros, driver).spec
    p = max(spec.primitives, key=lambda q: q.execution_length)
    feedback = []
    goal = ExecutePrimitive.Goal(session=SESSION)
    goal.primitive = Primitive(type=p.type, params=[0.0] * len(p.low))
    began = time.monotonic()
    _, response = ros.execute(driver['action'], goal, feedback=lambda f: feedback.append(f.feedback.low_level_steps))
    if EXTERNAL is None:   # paced: l control periods of motion take at least l periods (so on any CPU)
        assert time.monotonic() - began >= 0.95 * p.execution_length * spec.control_period
    assert response.result.result.error_code == PrimitiveResult.OK
    assert response.result.result.execution_length == p.execution_length
    # feedback is a topic (keep-last): a client may miss some, but what arrives counts up within l
    assert feedback and feedback == sorted(feedback) and 1 <= feedback[0] and feedback[-1] <= p.execution_length

    # cancel at the first feedback of a long reach (l control periods of real time): the goal ends
    # CANCELED before its last control step, and the episode with it
    reset(ros, driver, seed=2)
    started = threading.Event()
    goal = ExecutePrimitive.Goal(session=SESSION, primitive=Primitive(type=p.type, params=[1.0] * len(p.low)))
    handle = ros.on_executor(lambda: driver['action'].send_goal_async(
        goal, feedback_callback=lambda _f: started.set()))
    assert handle.accepted and started.wait(60)
    ros.on_executor(handle.cancel_goal_async)
    result = ros.on_executor(handle.get_result_async).result.result
    assert result.error_code == PrimitiveResult.CANCELED, result.error_message
    assert step(ros, driver, p.type, np.zeros(len(p.low))).error_code == PrimitiveResult.EPISODE_OVER


def test_joint_states_and_grip_pose_follow_every_primitive(ros, driver):
    joints, poses = [], []
    ros.node.create_subscription(JointState, f'{driver["ns"]}/joint_states', joints.append, 10)
    ros.node.create_subscription(PoseStamped, f'{driver["ns"]}/grip_pose', poses.append, 10)
    spec = reset(ros, driver).spec
    p = spec.primitives[0]
    deadline = time.monotonic() + 60        # a wide bound on discovery of the two subscriptions
    while not (joints and poses) and time.monotonic() < deadline:
        step(ros, driver, p.type, np.zeros(len(p.low)))
        time.sleep(0.2)
    assert joints and poses, 'joint_states and grip_pose are published after primitives'
    assert list(joints[-1].name) == JOINTS and len(joints[-1].position) == len(JOINTS)
    assert poses[-1].header.frame_id == 'world'
    q = poses[-1].pose.orientation
    assert math.isclose(q.x ** 2 + q.y ** 2 + q.z ** 2 + q.w ** 2, 1.0, rel_tol=1e-3)
