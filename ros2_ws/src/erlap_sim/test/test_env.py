"""Unit tests of the MuJoCo primitive environment (no ROS)."""

import math

import numpy as np
import pytest
from erlap_sim import primitives as prim
from erlap_sim.embedded import EmbeddedEnv, play
from erlap_sim.env import EnvConfig, ErrorCode, PrimitiveEnv, PrimitiveError
from erlap_sim.tasks import TASKS


def reward_mode(task: str) -> str:
    return 'dense' if TASKS[task].dense else 'sparse'


def oracle_episode(env: PrimitiveEnv, seed: int):
    """The task's scripted oracle for one episode, through the loop the nodes run."""
    return play(EmbeddedEnv.wrapping(env), seed)


@pytest.fixture(scope='module')
def lift_env():
    return PrimitiveEnv(task='lift')


@pytest.mark.parametrize('task', sorted(TASKS))
def test_oracle_solves_task_in_at_least_90_percent_of_50_seeds(task):
    env = PrimitiveEnv(task=task, reward_mode=reward_mode(task))
    successes = sum(oracle_episode(env, seed).success for seed in range(50))
    assert successes >= 45, f'{task}: oracle succeeded in {successes}/50 seeds'


@pytest.mark.parametrize('task', sorted(TASKS))
def test_every_task_s_cap_leaves_its_oracle_three_primitives_to_spare(task):
    """The learner cannot see how much of L is left: at no slack one wasted primitive is a failure (cleanup at
    L = 150 plateaued near 70 % training success with its oracle at 140)."""
    env = PrimitiveEnv(task=task, reward_mode=reward_mode(task))
    assert env.config.max_execution_length == TASKS[task].max_execution_length
    longest = max(spec.execution_length for spec in env.library.values())
    used = max(oracle_episode(env, seed).execution_length for seed in range(5))
    assert used + 3 * longest <= env.config.max_execution_length, f'{task}: oracle used {used}'


def test_a_session_may_ask_for_another_cap_but_not_a_negative_one():
    assert PrimitiveEnv(task='cleanup').config.max_execution_length == 210
    assert PrimitiveEnv(task='cleanup', max_execution_length=150).config.max_execution_length == 150
    assert PrimitiveEnv(task='lift').spec.max_execution_length == 150
    with pytest.raises(PrimitiveError, match="the cap L must be at least 1"):
        PrimitiveEnv(task='lift', max_execution_length=-5)


@pytest.mark.parametrize('task', sorted(TASKS))
def test_random_primitives_rarely_succeed(task):
    env = PrimitiveEnv(task=task, reward_mode=reward_mode(task))
    rng = np.random.default_rng(123)
    types = sorted(env.library)
    successes = 0
    for seed in range(30):
        env.reset(seed)
        while not env.done:
            ptype = int(rng.choice(types))
            try:
                result = env.step(ptype, rng.uniform(-1, 1, env.library[ptype].param_dim))
            except PrimitiveError as err:
                assert err.code == ErrorCode.CAP_EXCEEDED
                break
            successes += result.success
    assert successes <= 3, f'{task}: random primitives succeeded in {successes}/30 episodes'


def test_same_seed_and_sequence_give_identical_observations():
    def rollout():
        env = PrimitiveEnv(task='stack')
        observations = [env.reset(7)]
        rng = np.random.default_rng(5)
        for _ in range(6):
            ptype = int(rng.integers(0, 5))
            observations.append(env.step(ptype, rng.uniform(-1, 1, env.library[ptype].param_dim)).observation)
        return np.stack(observations)

    first, second = rollout(), rollout()
    assert np.array_equal(first, second)
    assert not np.allclose(first[0], first[-1])   # the arm really moved


def test_different_seeds_place_objects_differently(lift_env):
    a, b = lift_env.reset(1), lift_env.reset(2)
    cube = next(f for f in lift_env.spec.observation_layout if f.name == 'cube_pos')
    assert not np.allclose(a[cube.start:cube.start + 3], b[cube.start:cube.start + 3])


def test_reach_lands_within_a_centimetre_of_its_target(lift_env):
    lift_env.reset(0)
    spec = lift_env.library[prim.REACH]
    for target in ([0.1, 0.1, 0.95, 0.8], [-0.1, -0.12, 0.85, -1.2], [0.0, 0.0, 1.0, 0.0]):
        lift_env.step(prim.REACH, spec.normalize(np.array(target)))
        pos, yaw = lift_env.controller.grip_pose()
        assert np.linalg.norm(pos - target[:3]) < 0.01
        assert abs(yaw - target[3]) < math.radians(2)


def test_grasp_holds_the_cube_by_friction_while_lifting(lift_env):
    assert oracle_episode(lift_env, 3).success
    # no weld or mocap: the cube is a free body held only by the two pad contacts
    assert lift_env.model.neq == 0 and lift_env.model.nmocap == 0
    assert lift_env.task.grasped(lift_env.data, lift_env.task.carried_geoms)


@pytest.mark.parametrize('ptype, params, code', [
    (9, [0, 0, 0, 0], ErrorCode.UNKNOWN_TYPE),
    (prim.ATOMIC, [0, 0, 0, 0], ErrorCode.UNKNOWN_TYPE),   # not in the 'primitives' library
    (prim.REACH, [0, 0, 0], ErrorCode.WRONG_PARAM_COUNT),
    (prim.OPEN, [0, 0], ErrorCode.WRONG_PARAM_COUNT),
    (prim.REACH, [0, float('nan'), 0, 0], ErrorCode.NON_FINITE_PARAM),
    (prim.GRASP, [0, 0, float('inf'), 0], ErrorCode.NON_FINITE_PARAM),
    (prim.REACH, [0, 0, 1.5, 0], ErrorCode.OUT_OF_RANGE),
])
def test_malformed_requests_raise_a_code_and_change_nothing(lift_env, ptype, params, code):
    obs = lift_env.reset(0)
    qpos = lift_env.data.qpos.copy()
    with pytest.raises(PrimitiveError) as err:
        lift_env.step(ptype, params)
    assert err.value.code == code and err.value.message
    assert np.array_equal(lift_env.data.qpos, qpos) and np.array_equal(lift_env.observation, obs)
    assert not lift_env.done


def test_cap_drops_the_crossing_primitive_and_ends_the_episode():
    env = PrimitiveEnv(task='lift', max_execution_length=45)
    env.reset(0)
    spec = env.library[prim.REACH]
    hold = spec.normalize(np.array([0.0, 0.0, 1.0, 0.0]))
    assert env.step(prim.REACH, hold).episode_length == 20
    assert env.step(prim.REACH, hold).episode_length == 40
    with pytest.raises(PrimitiveError) as err:
        env.step(prim.REACH, hold)           # 40 + 20 > 45: dropped
    assert err.value.code == ErrorCode.CAP_EXCEEDED and env.done and env.episode_length == 40
    with pytest.raises(PrimitiveError) as err:
        env.step(prim.OPEN, [0.0])
    assert err.value.code == ErrorCode.EPISODE_OVER


def test_cap_reached_exactly_truncates_the_last_primitive():
    env = PrimitiveEnv(task='lift', max_execution_length=21)
    env.reset(0)
    env.step(prim.REACH, env.library[prim.REACH].normalize(np.array([0.0, 0.0, 1.0, 0.0])))
    result = env.step(prim.OPEN, [0.0])
    assert result.truncated and not result.terminal and env.done


def test_cancel_ends_the_episode_after_the_requested_step(lift_env):
    lift_env.reset(0)
    with pytest.raises(PrimitiveError) as err:
        lift_env.step(prim.REACH, [0.5, 0.5, 0.5, 0.5], on_control_step=lambda done, total: done < 5)
    assert err.value.code == ErrorCode.CANCELED and lift_env.done


def test_sparse_reward_is_one_only_on_success():
    env = PrimitiveEnv(task='lift', reward_mode='sparse')
    obs = env.reset(4)
    rewards = []
    for action in env.task.oracle(env, obs):
        rewards.append(env.step(*action).reward)
    assert rewards == [0.0, 1.0]


def test_dense_return_is_a_time_average_at_most_one():
    env = PrimitiveEnv(task='stack')
    episode = oracle_episode(env, 2)
    assert episode.success and 0.5 < episode.fitness <= 1.0


def test_hovering_near_the_goal_until_the_cap_pays_less_than_reaching_it():
    env = PrimitiveEnv(task='reach')
    obs = env.reset(3)
    target = obs[-6:-3]
    spec = env.library[prim.REACH]
    hover = 0.0
    first = env.step(prim.REACH, spec.normalize(np.array([*(target + [0, 0, 0.05]), 0.0])))   # 5 cm above
    hover += first.reward
    while not env.done:
        try:
            hover += env.step(prim.MICRO_MOVE, [0.0, 0.0, 0.0, 0.0]).reward
        except PrimitiveError:
            break
    assert not first.success and env.episode_length == 150
    episode = oracle_episode(env, 3)
    assert episode.success and episode.fitness > 2 * hover


def test_atomic_library_moves_the_grip_by_small_deltas():
    env = PrimitiveEnv(task='lift', library='atomic')
    env.reset(0)
    assert sorted(env.library) == [prim.ATOMIC] and env.library[prim.ATOMIC].execution_length == 1
    before, _ = env.controller.grip_pose()
    for _ in range(5):
        env.step(prim.ATOMIC, [0.0, 0.0, -1.0, 1.0])     # down 5 cm per step, gripper open
    after, _ = env.controller.grip_pose()
    assert 0.15 < before[2] - after[2] < 0.3 and abs(after[0] - before[0]) < 0.02


@pytest.mark.parametrize('overrides, code', [
    ({'task': 'juggle'}, ErrorCode.UNKNOWN_TASK),
    ({'reward_mode': 'medium'}, ErrorCode.BAD_REQUEST),
    ({'library': 'torques'}, ErrorCode.BAD_REQUEST),
])
def test_bad_configuration_is_reported(overrides, code):
    with pytest.raises(PrimitiveError) as err:
        PrimitiveEnv(EnvConfig(**overrides))
    assert err.value.code == code


def test_spec_layout_covers_the_observation(lift_env):
    spec = lift_env.spec
    ends = [f.start + f.size for f in spec.observation_layout]
    assert ends[-1] == spec.observation_dim == lift_env.reset(0).size
    assert [f.start for f in spec.observation_layout[1:]] == ends[:-1]
    assert [p.name for p in spec.primitives] == ['reach', 'grasp', 'release', 'open', 'micro_move']
    assert [p.execution_length for p in spec.primitives] == [20, 20, 20, 1, 2]


def test_an_object_thrown_off_the_table_ends_the_episode_without_success():
    # found by the evolver: this grasp pinches the cube's edge against the table and MuJoCo launches it
    env = PrimitiveEnv(task='lift')
    env.reset(96)
    result = env.step(prim.GRASP, [0.65, -0.21, -0.93, 0.67])
    assert not env.task.objects_in_scene(env.data)
    assert not result.success and result.terminal and not result.truncated and env.done and result.reward < 0.01


def test_a_cube_thrown_up_without_a_grasp_is_not_lifted():
    # found by the evolver: on seed 1019 this single grasp leaves the cube 11 cm up in the air, not held
    env = PrimitiveEnv(task='lift')
    env.reset(1019)
    result = env.step(prim.GRASP, [0.2188, -0.1456, -0.7968, 0.3380])
    assert env.task.lifted(env.data) and not env.task.grasped(env.data, env.task.carried_geoms)
    assert not result.success


def test_the_drawer_slides_and_its_opening_is_randomized():
    env = PrimitiveEnv(task='put_into_drawer', reward_mode='sparse')
    openings = {round(env.task.opening(env.data), 5) for seed in range(5) if env.reset(seed) is not None}
    assert len(openings) == 5 and all(0.09 < o < 0.14 for o in openings)
    with pytest.raises(PrimitiveError) as err:
        PrimitiveEnv(task='put_into_drawer', reward_mode='dense')
    assert err.value.code == ErrorCode.BAD_REQUEST


def test_tasks_that_pay_for_holding_short_of_the_goal_make_a_success_absorbing():
    absorbing = {name for name, task in TASKS.items() if task.success_reward > 0}
    assert {'stack', 'nut_assembly', 'peg_insert', 'cleanup'} <= absorbing and 'lift' not in absorbing
    embedded = EmbeddedEnv('stack')
    assert embedded.spec.success_reward == TASKS['stack'].success_reward == embedded.info.success_reward
