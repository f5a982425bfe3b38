"""Unit tests of the Learner around the agent: update budget, checkpoints, normalizer, sparse-reward holds."""

import numpy as np
import pytest
import torch
from erlap_core.experience import ActionSpace, EnvInfo, Experience
from erlap_learner import checkpoint
from erlap_learner.learner import EVOLVER_LAG, EVOLVER_SILENCE, Learner, LearnerConfig, load_agent
from erlap_learner.sac import HierarchicalSAC, SACConfig

SPACE = ActionSpace(types=(0, 3, 4), param_dims=(2, 1, 2))
OBS_DIM = 3

def filled_learner(seed=0) -> Learner:
    info = EnvInfo('toy', 'dense', 'primitives', OBS_DIM, SPACE, (20, 1, 2), 150)
    learner = Learner(info, LearnerConfig(seed=seed, buffer_size=64, learning_starts=8),
                      SACConfig(hidden=(8,), batch_size=8))
    rng = np.random.default_rng(seed)
    for k in range(40):
        ptype = SPACE.types[k % 3]
        learner.store(Experience(f'e{k // 4}', k % 4, rng.normal(size=OBS_DIM), ptype,
                                 rng.uniform(-1, 1, SPACE.param_dims[k % 3]), float(rng.random()),
                                 rng.normal(size=OBS_DIM), False, k % 4 == 3, k % 8 == 7, 1))
        learner.update_budget += 1
        learner.train_step_if_due()
    return learner


@pytest.mark.parametrize('per_evolver_step', [0.0, 1.0, 0.5])
def test_evolver_transitions_earn_the_updates_asked_for(per_evolver_step):
    learner = filled_learner()
    learner.config.updates_per_evolver_step = per_evolver_step
    learner.train_due()                 # spend what the RL steps earned
    before = learner.counters.updates
    rng = np.random.default_rng(5)
    for k in range(10):
        learner.add_external(Experience('ev', k, rng.normal(size=OBS_DIM), SPACE.types[0], rng.uniform(-1, 1, 2),
                                        0.0, rng.normal(size=OBS_DIM), False, False, False, 20, 'p_d'))
    learner.train_due()
    assert learner.counters.updates - before == int(10 * per_evolver_step)
    assert learner.counters.external_transitions == 10


def test_save_load_save_gives_identical_bytes(tmp_path):
    learner = filled_learner()
    path = checkpoint.save(tmp_path / 'learner.pt', learner.state_dict())
    first = path.read_bytes()
    restored = filled_learner(seed=1)           # different weights, buffer and RNG before loading
    restored.load_state_dict(checkpoint.load(path))
    assert checkpoint.content(checkpoint.to_bytes(restored.state_dict())) == checkpoint.content(first)


def test_resumed_learner_continues_exactly(tmp_path):
    def continue_training(learner):
        learner.update_budget += 3
        learner.train_due()
        return learner.counters.updates, [p.detach().clone() for p in learner.agent.param_nets.parameters()], \
            learner.choose(np.zeros(OBS_DIM))[0]

    a = filled_learner()
    path = checkpoint.save(tmp_path / 'learner.pt', a.state_dict())
    updates_a, params_a, choice_a = continue_training(a)
    b = filled_learner(seed=2)
    b.load_state_dict(checkpoint.load(path))        # also restores the global torch RNG of the save
    updates_b, params_b, choice_b = continue_training(b)
    assert updates_a == updates_b and choice_a == choice_b
    assert all(torch.equal(pa, pb) for pa, pb in zip(params_a, params_b))


def test_checkpoint_is_written_atomically(tmp_path):
    path = tmp_path / 'c.pt'
    checkpoint.save(path, {'x': torch.ones(3)})
    assert [p.name for p in tmp_path.iterdir()] == ['c.pt']    # no temp file left behind
    assert torch.equal(checkpoint.load(path)['x'], torch.ones(3))
    with pytest.raises(FileNotFoundError):
        checkpoint.load(tmp_path / 'missing.pt')


def test_evaluate_and_render_load_the_agent_or_exit_with_the_reason(tmp_path):
    learner = filled_learner()
    path = checkpoint.save(tmp_path / 'learner.pt', learner.state_dict())
    _, agent, info = load_agent(str(path), 'evaluate')
    assert info.space == SPACE and agent.updates == learner.agent.updates
    truncated = tmp_path / 'truncated.pt'
    truncated.write_bytes(path.read_bytes()[:1000])      # what a full disk can leave
    for bad in (tmp_path / 'missing.pt', truncated):
        with pytest.raises(SystemExit, match=f'evaluate: cannot read {bad}: .+'):
            load_agent(str(bad), 'evaluate')


def test_loading_a_checkpoint_of_another_task_is_refused():
    learner = filled_learner()
    other = Learner(EnvInfo('other', 'dense', 'primitives', OBS_DIM + 1, SPACE, (20, 1, 2), 150),
                    LearnerConfig(buffer_size=8), SACConfig(hidden=(8,)))
    with pytest.raises(ValueError, match='checkpoint is for task'):
        other.load_state_dict(learner.state_dict())


def test_checkpoints_of_other_networks_or_older_learners_are_refused_clearly():
    learner = filled_learner()
    wider = Learner(learner.info, LearnerConfig(buffer_size=8), SACConfig(hidden=(16,)))
    with pytest.raises(ValueError, match=r'hidden layers \[8\], this learner \[16\]'):
        wider.load_state_dict(learner.state_dict())
    old = learner.state_dict()
    del old['agent']['obs_normalizer']            # what checkpoints before observation standardization hold
    with pytest.raises(ValueError, match='older learner: it has no obs_normalizer'):
        filled_learner(seed=1).load_state_dict(old)


def test_learner_feeds_the_normalizer_and_checkpoints_it(tmp_path):
    learner = Learner(EnvInfo('t', 'dense', 'primitives', OBS_DIM, SPACE, (20, 1, 2), 150), LearnerConfig(),
                      SACConfig(hidden=(8,)))
    for k in range(10):
        learner.store(Experience('e', k, np.full(OBS_DIM, k, np.float32), 0, np.zeros(2, np.float32), 0.0,
                                 np.zeros(OBS_DIM, np.float32), False, k == 9, False, 20))
    assert float(learner.agent.obs_normalizer.count) == 10
    assert np.allclose(learner.agent.obs_normalizer.mean.numpy(), 4.5)
    path = tmp_path / 'c.pt'
    checkpoint.save(path, learner.state_dict())
    restored = Learner(learner.info, LearnerConfig(), SACConfig(hidden=(8,)))
    restored.load_state_dict(checkpoint.load(path))
    assert torch.equal(restored.agent.obs_normalizer.m2, learner.agent.obs_normalizer.m2)


def test_a_success_reward_left_to_the_task_takes_the_task_spec_s():
    info = EnvInfo('toy', 'dense', 'primitives', OBS_DIM, SPACE, (20, 1, 2), 150, success_reward=0.13)
    assert SACConfig().success_reward < 0           # the default: the task's
    assert Learner(info, LearnerConfig(buffer_size=8), SACConfig(hidden=(8,))).agent.config.success_reward == 0.13
    chosen = Learner(info, LearnerConfig(buffer_size=8), SACConfig(hidden=(8,), success_reward=0.0))
    assert chosen.agent.config.success_reward == 0.0 and chosen.sac_config.success_reward == 0.0
    assert HierarchicalSAC(OBS_DIM, SPACE, SACConfig(hidden=(8,))).config.success_reward == 0.0   # no task


def test_temperatures_can_be_held_until_a_success_enters_d():
    info = EnvInfo('toy', 'sparse', 'primitives', OBS_DIM, SPACE, (20, 1, 2), 150)
    rng = np.random.default_rng(0)

    def transition(k, success=False):
        return Experience(f'e{k // 4}', k % 4, rng.normal(size=OBS_DIM), SPACE.types[k % 3],
                          rng.uniform(-1, 1, SPACE.param_dims[k % 3]), float(success), rng.normal(size=OBS_DIM),
                          success, success or k % 4 == 3, success, 1)

    def trained(hold, successes_from=None):
        learner = Learner(info, LearnerConfig(buffer_size=64, learning_starts=8,
                                              hold_temperatures_until_success=hold),
                          SACConfig(hidden=(8,), batch_size=8))
        for k in range(40):
            learner.store(transition(k, success=successes_from is not None and k >= successes_from))
            learner.update_budget += 1
            learner.train_step_if_due()
        return learner.agent

    initial = SACConfig().initial_alpha
    held = trained(hold=True)
    assert held.alpha_type == pytest.approx(initial) and held.alpha_param == pytest.approx(initial)
    tuned = trained(hold=False)
    assert tuned.alpha_type != pytest.approx(initial) and tuned.alpha_param != pytest.approx(initial)
    released = trained(hold=True, successes_from=20)      # tuned from the first success on
    assert released.alpha_type != pytest.approx(initial) and released.updates == tuned.updates


def test_the_warm_up_can_last_until_a_success_enters_d():
    info = EnvInfo('toy', 'sparse', 'primitives', OBS_DIM, SPACE, (20, 1, 2), 150)
    learner = Learner(info, LearnerConfig(seed=3, buffer_size=64, warmup_steps=0, warmup_until_success=True),
                      SACConfig(hidden=(8,)))
    obs = np.random.default_rng(0).normal(size=OBS_DIM).astype(np.float32)

    def draws_from_the_warm_up_rng() -> bool:      # the warm-up's uniform primitives come from learner.rng
        before = learner.rng.bit_generator.state
        learner.choose(obs)
        return learner.rng.bit_generator.state != before

    assert draws_from_the_warm_up_rng() and not learner.success_in_buffer
    learner.store(Experience('e0', 0, obs, SPACE.types[0], np.zeros(2), 0.0, obs, False, False, False, 20))
    assert draws_from_the_warm_up_rng()             # a transition that failed changes nothing
    learner.store(Experience('e0', 1, obs, SPACE.types[0], np.zeros(2), 1.0, obs, True, True, True, 20))
    assert learner.success_in_buffer and not draws_from_the_warm_up_rng()    # the policy acts from now on
    resumed = Learner(info, LearnerConfig(buffer_size=64, warmup_until_success=True), SACConfig(hidden=(8,)))
    resumed.load_state_dict(learner.state_dict())
    assert resumed.success_in_buffer                  # read back from the resumed D


def critic_after_one_success(bound: bool, updates: int = 150) -> float:
    """The critic's value of a successful sequence's first primitive after ``updates`` updates on D holding
    that sequence (sparse: paid 1 at its fourth primitive only) and 20 failed ones."""
    info = EnvInfo('toy', 'sparse', 'primitives', OBS_DIM, SPACE, (20, 1, 2), 150)
    learner = Learner(info, LearnerConfig(buffer_size=512, learning_starts=1, updates_per_evolver_step=0.0),
                      SACConfig(hidden=(32, 32), batch_size=64, critic_lr=3e-3, success_lower_bound=bound))
    rng = np.random.default_rng(0)
    states = [rng.normal(size=OBS_DIM) for _ in range(5)]
    params = np.array([0.5, -0.5])
    for k in range(4):
        learner.add_external(Experience('good', k, states[k], SPACE.types[0], params, float(k == 3), states[k + 1],
                                        k == 3, False, k == 3, 20, 'p_s'))
    for j in range(20):
        for k in range(4):
            learner.add_external(Experience(f'bad{j}', k, rng.normal(size=OBS_DIM), SPACE.types[k % 3],
                                            rng.uniform(-1, 1, SPACE.param_dims[k % 3]), 0.0,
                                            rng.normal(size=OBS_DIM), False, k == 3, False, 20, 'p_d'))
    learner.update_budget += updates
    learner.train_due()
    agent = learner.agent
    with torch.no_grad():
        s = agent.network_input(torch.as_tensor(states[0], dtype=torch.float32)[None])
        return float(agent.critic(s, torch.tensor([0]), torch.as_tensor(params, dtype=torch.float32)[None]).min())


def test_the_success_lower_bound_values_a_sequence_s_first_primitive_at_once():
    returned = 10.0 * 0.9 ** 3           # reward scale times the discounted return from the first primitive
    plain, bounded = critic_after_one_success(False), critic_after_one_success(True)
    # one-step targets have carried the success back little in 150 updates (slow target critics); the bound
    # regresses the first primitive's value onto what the sequence got
    assert bounded > 0.5 * returned and bounded - plain > 0.25 * returned, (plain, bounded)


def test_the_learner_waits_for_an_evolver_behind_its_share_and_not_for_a_silent_one():
    learner = filled_learner()
    learner.counters.rl_steps = 500
    served, now = [], [0.0]

    def evolver_sends(n):
        for k in range(n):
            learner.add_external(Experience('ev', k, np.zeros(OBS_DIM), SPACE.types[0], np.zeros(2), 0.0,
                                            np.zeros(OBS_DIM), False, False, False, 20, 'p_d'))

    def serve(timeout):            # the node's callbacks: here, the evolver delivers 50 transitions a call
        served.append(timeout)
        now[0] += 0.1
        evolver_sends(50)

    assert not learner.wait_for_evolver(serve, clock=lambda: now[0])
    assert served == [] and not learner.evolver_behind()      # no evolver has sent anything: MAPLE's case
    evolver_sends(1)
    assert learner.evolver_behind()
    assert not learner.wait_for_evolver(serve, clock=lambda: now[0])
    assert 500 - EVOLVER_LAG <= learner.counters.external_transitions < 500 - EVOLVER_LAG + 50
    assert not learner.evolver_behind() and learner.waited_for_evolver == pytest.approx(0.1 * len(served))
    assert 0.0 in served          # updates came due with its transitions: callbacks ran between them

    learner.counters.rl_steps = 2000                          # far ahead; the evolver stops sending
    silent = []

    def serve_nothing(timeout):
        silent.append(timeout)
        now[0] += 0.5

    assert learner.wait_for_evolver(serve_nothing, clock=lambda: now[0])     # it says it went on
    assert EVOLVER_SILENCE / 0.5 <= len(silent) <= EVOLVER_SILENCE / 0.5 + 1    # gave up after the silence
    assert not learner.evolver_behind()                       # and waits no more until it sends again ...
    evolver_sends(1)
    assert not learner.evolver_behind()                       # ... and trails by EVOLVER_LAG from where it fell
    learner.counters.rl_steps += EVOLVER_LAG + 2              # silent (what a restarted learner never received)
    assert learner.evolver_behind()
    assert not learner.wait_for_evolver(serve, clock=lambda: now[0])   # one wait for those, not one an episode
    learner.config.evolver_steps_per_rl_step = 0.0
    assert not learner.evolver_behind()                       # 0: never wait
