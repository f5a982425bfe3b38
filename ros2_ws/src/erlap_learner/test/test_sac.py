"""Unit tests of the hierarchical SAC core: losses against explicit per-type computations, and its precision."""

import math

import numpy as np
import pytest
import torch
from erlap_core.cpu import CpuInfo
from erlap_core.experience import ActionSpace
from erlap_learner.policies import parameter_mask
from erlap_learner.sac import Batch, HierarchicalSAC, SACConfig, resolve_precision

SPACE = ActionSpace(types=(0, 3, 4), param_dims=(2, 1, 2))
OBS_DIM = 3


def small_agent(**overrides) -> HierarchicalSAC:
    config = SACConfig(hidden=(8,), batch_size=4, **{'success_reward': 0.5, **overrides})   # exercise every term
    return HierarchicalSAC(OBS_DIM, SPACE, config, seed=3)


def random_batch(n=4, seed=0) -> Batch:
    g = torch.Generator().manual_seed(seed)
    types = torch.randint(0, SPACE.n_types, (n,), generator=g)
    params = torch.rand(n, SPACE.max_dim, generator=g) * 2 - 1
    params *= parameter_mask(SPACE)[types]
    return Batch(torch.randn(n, OBS_DIM, generator=g), types, params, torch.rand(n, generator=g),
                 torch.randn(n, OBS_DIM, generator=g), torch.tensor([0.0, 1.0, 1.0, 0.0][:n]),   # a success and
                 torch.tensor([0.0, 1.0, 0.0, 0.0][:n]))                                        # a failed end


def squashed_gaussian_log_prob(u: float, mean: float, log_std: float) -> float:
    """log density of x = tanh(u), u ~ N(mean, exp(log_std)^2), written the textbook way."""
    std = math.exp(log_std)
    normal = -0.5 * ((u - mean) / std) ** 2 - math.log(std) - 0.5 * math.log(2 * math.pi)
    return normal - math.log(1 - math.tanh(u) ** 2)


def test_critic_target_is_the_exact_expectation_over_types_eq2():
    agent = small_agent()
    batch = random_batch()
    torch.manual_seed(11)
    target = agent.critic_target_value(batch)

    # the same noise the batched pass drew, then one type and one sample at a time
    torch.manual_seed(11)
    noise = torch.randn(SPACE.n_types, len(batch.reward), SPACE.max_dim)
    with torch.no_grad():
        mean, log_std = agent.param_nets.distribution(batch.next_obs)
        probs, log_probs = agent.task_net(batch.next_obs)
        gamma, a_t, a_p = agent.config.gamma, agent.alpha_type, agent.alpha_param
        for b in range(len(batch.reward)):
            value = 0.0
            for a in range(SPACE.n_types):
                d = SPACE.param_dims[a]
                u = mean[a, b, :d] + log_std[a, b, :d].exp() * noise[a, b, :d]
                x = torch.zeros(SPACE.max_dim)
                x[:d] = torch.tanh(u)
                log_px = sum(squashed_gaussian_log_prob(float(u[i]), float(mean[a, b, i]), float(log_std[a, b, i]))
                             for i in range(d))
                q = agent.critic_target(batch.next_obs[b:b + 1], torch.tensor([a]), x[None]).min().item()
                value += probs[b, a].item() * (q - a_t * log_probs[b, a].item() - a_p * log_px)
            terminal, success = batch.terminal[b].item(), batch.success[b].item()
            scale = agent.config.reward_scale
            absorbing = scale * agent.config.success_reward / (1 - gamma)
            expected = scale * batch.reward[b].item() + gamma * ((1 - terminal) * value + success * absorbing)
            assert target[b].item() == pytest.approx(expected, rel=1e-4, abs=1e-4)


def test_actor_losses_match_eq3_and_eq4_by_hand():
    agent = small_agent()
    batch = random_batch()
    torch.manual_seed(5)
    losses = agent.actor_losses(batch)
    torch.manual_seed(5)
    with torch.no_grad():
        probs, log_probs = agent.task_net(batch.obs)
        x, log_px = agent.param_nets(batch.obs)
    a_t, a_p = agent.alpha_type, agent.alpha_param
    task, param = 0.0, 0.0
    n = len(batch.reward)
    for b in range(n):
        for a in range(SPACE.n_types):
            q = agent.critic(batch.obs[b:b + 1], torch.tensor([a]), x[a, b][None]).min().item()
            task += probs[b, a].item() * (a_t * log_probs[b, a].item() - q) / n            # Eq. 3
            param += probs[b, a].item() * (a_p * log_px[a, b].item() - q) / n              # Eq. 4
    assert losses['task'].item() == pytest.approx(task, rel=1e-4, abs=1e-5)
    assert losses['param'].item() == pytest.approx(param, rel=1e-4, abs=1e-5)


def test_critic_loss_is_squared_error_of_both_critics():
    agent = small_agent()
    batch = random_batch()
    torch.manual_seed(2)
    loss, _ = agent.critic_loss(batch)
    torch.manual_seed(2)
    target = agent.critic_target_value(batch)
    with torch.no_grad():
        q = agent.critic(batch.obs, batch.type_index, batch.params)
    assert loss.item() == pytest.approx(0.5 * sum(((q[j] - target) ** 2).mean().item() for j in range(2)), rel=1e-5)


@pytest.mark.parametrize('bound', [False, True])
def test_success_lower_bound_raises_targets_to_the_return_got(bound):
    agent = small_agent(success_lower_bound=bound)
    batch = random_batch()
    torch.manual_seed(5)
    plain = agent.critic_target_value(batch)
    # a return far above the target, one far below it, and two transitions of episodes that failed
    batch.mc_return = torch.tensor([-math.inf, 50.0, -50.0, -math.inf])
    torch.manual_seed(5)
    target = agent.critic_target_value(batch)
    expected = plain.clone()
    if bound:
        expected[1] = agent.config.reward_scale * 50.0
    assert torch.allclose(target, expected)


def test_padding_dimensions_carry_no_log_probability_and_no_action():
    agent = small_agent()
    x, log_px = agent.param_nets(torch.randn(6, OBS_DIM))
    assert torch.all(x[1, :, 1:] == 0)               # 'open' has one parameter
    mean, log_std = agent.param_nets.distribution(torch.randn(6, OBS_DIM))
    assert x.shape == (3, 6, 2) and log_px.shape == (3, 6)


def test_gradients_of_actor_losses_do_not_reach_the_critic():
    agent = small_agent()
    losses = agent.actor_losses(random_batch())
    (losses['task'] + losses['param']).backward()
    assert all(p.grad is None for p in agent.critic.parameters())
    assert any(p.grad is not None and p.grad.abs().sum() > 0 for p in agent.param_nets.parameters())


@pytest.mark.parametrize('scale, per_dim, direction', [(1.0, 5.0, +1), (0.0, -50.0, -1)])
def test_temperatures_move_toward_their_targets(scale, per_dim, direction):
    # targets above any reachable entropy raise both alphas; targets below it lower them
    agent = small_agent(type_entropy_scale=scale, param_entropy_per_dim=per_dim, alpha_lr=1e-2)
    before = agent.alpha_type, agent.alpha_param
    for k in range(20):
        agent.update(random_batch(seed=k))
    after = agent.alpha_type, agent.alpha_param
    if direction > 0:
        assert after[0] > before[0] and after[1] > before[1]
    else:
        assert after[0] < before[0] and after[1] < before[1]


def test_one_type_library_is_flat_sac():
    agent = HierarchicalSAC(OBS_DIM, ActionSpace((5,), (4,)), SACConfig(hidden=(8,)), seed=0)
    before = agent.alpha_type
    batch = Batch(torch.randn(4, OBS_DIM), torch.zeros(4, dtype=torch.long), torch.rand(4, 4) * 2 - 1,
                  torch.rand(4), torch.randn(4, OBS_DIM), torch.zeros(4), torch.zeros(4))
    for _ in range(5):
        agent.update(batch)
    assert agent.alpha_type == pytest.approx(before)     # a certain choice has nothing to tune
    ptype, params = agent.act(np.zeros(OBS_DIM, np.float32))
    assert ptype == 5 and params.shape == (4,)


def test_act_returns_the_types_own_parameters_in_range():
    agent = small_agent()
    for deterministic in (False, True):
        for _ in range(20):
            ptype, params = agent.act(np.random.randn(OBS_DIM).astype(np.float32), deterministic)
            assert params.shape == (SPACE.param_dims[SPACE.index(ptype)],)
            assert np.all(np.abs(params) <= 1)




def test_a_bfloat16_update_agrees_with_float32_and_keeps_float32_state():
    # same weights and batch, two precisions: the bf16 products are rounded, not wrong
    exact = HierarchicalSAC(OBS_DIM, SPACE, SACConfig(hidden=(32, 32), update_precision='float32'), seed=5)
    fast = HierarchicalSAC(OBS_DIM, SPACE, SACConfig(hidden=(32, 32), update_precision='bfloat16'), seed=5)
    batch = random_batch(n=64)
    batch.terminal = batch.success = (torch.arange(64) % 7 == 0).float()
    with fast.precision():
        q_fast = fast.critic(batch.obs, batch.type_index, batch.params)
        target_fast = fast.critic_target_value(batch)
    q_exact = exact.critic(batch.obs, batch.type_index, batch.params)
    assert q_fast.dtype == target_fast.dtype == torch.float32      # output layers compute in float32
    assert torch.allclose(q_fast, q_exact, atol=0.02, rtol=0.02)
    assert not torch.equal(q_fast, q_exact)     # the precision really changed
    torch.manual_seed(0)
    info_exact = exact.update(batch)
    torch.manual_seed(0)
    info_fast = fast.update(batch)
    assert info_fast.critic_loss == pytest.approx(info_exact.critic_loss, rel=0.05)
    for a, b in zip(exact.critic.parameters(), fast.critic.parameters()):
        assert b.dtype == torch.float32 and torch.allclose(a, b, atol=1e-3)   # the same step, rounded
    assert all(s.dtype == torch.float32 for state in fast.critic_optimizer.state.values() for s in state.values()
               if torch.is_tensor(s) and s.is_floating_point())
    # acting stays float32 outside the update
    assert fast.act(np.zeros(OBS_DIM, np.float32))[1].dtype == np.float32


def test_unknown_update_precision_is_refused():
    with pytest.raises(ValueError, match='update_precision'):
        small_agent(update_precision='float16')


AMX_CPU = CpuInfo('Intel Xeon', frozenset({'avx2', 'fma', 'avx512f', 'avx512_bf16', 'amx_tile', 'amx_bf16'}))
AVX2_CPU = CpuInfo('AMD EPYC', frozenset({'avx2', 'fma'}))


@pytest.mark.parametrize('cpu, environ, expected', [
    (AMX_CPU, {}, 'bfloat16'),
    (CpuInfo('Xeon', frozenset({'avx512f', 'avx512_bf16'})), {}, 'bfloat16'),     # AVX512-BF16 without AMX
    (AVX2_CPU, {}, 'float32'),
    (CpuInfo('Xeon', frozenset({'avx512f'})), {}, 'float32'),                     # AVX-512 without BF16
    (AMX_CPU, {'ONEDNN_MAX_CPU_ISA': 'AVX2'}, 'float32'),          # oneDNN told not to use its bf16 kernels
    (AMX_CPU, {'ONEDNN_MAX_CPU_ISA': 'avx512_core_amx'}, 'bfloat16'),
])
def test_auto_precision_takes_bfloat16_only_where_the_cpu_has_it(monkeypatch, cpu, environ, expected):
    monkeypatch.delenv('ONEDNN_MAX_CPU_ISA', raising=False)
    for name, value in environ.items():
        monkeypatch.setenv(name, value)
    assert resolve_precision('auto', cpu)[0] == expected
    # an explicit choice wins on either CPU
    assert resolve_precision('float32', AMX_CPU) == ('float32', 'set explicitly')
    assert resolve_precision('bfloat16', AVX2_CPU) == ('bfloat16', 'set explicitly')


def test_the_agent_computes_its_update_in_the_precision_auto_resolves_to(monkeypatch):
    import erlap_learner.sac as sac
    monkeypatch.delenv('ONEDNN_MAX_CPU_ISA', raising=False)
    for cpu, dtype in ((AMX_CPU, torch.bfloat16), (AVX2_CPU, torch.float32)):
        monkeypatch.setattr(sac, 'this_cpu', lambda cpu=cpu: cpu)
        agent = small_agent()
        assert agent.config.update_precision == 'auto' and 'auto' in agent.precision_reason
        with agent.precision():
            batch = random_batch()
            hidden = agent.critic.net.layers[0](batch.obs.new_zeros(2, 4, OBS_DIM + SPACE.n_types + SPACE.max_dim))
        assert hidden.dtype == dtype



def test_observation_normalizer_matches_numpy_moments_in_any_batching():
    from erlap_learner.policies import ObservationNormalizer
    rng = np.random.default_rng(0)
    data = rng.normal([0.8, 0.0, 5.0], [0.05, 0.002, 3.0], size=(500, 3))
    norm = ObservationNormalizer(3, min_std=0.01, clip=10.0)
    for chunk in np.array_split(data, [1, 2, 50, 333]):      # uneven batches, one of a single row
        norm.update(torch.as_tensor(chunk))
    assert torch.allclose(norm.mean, torch.as_tensor(data.mean(0)), atol=1e-9)
    expected_std = np.maximum(data.std(0), 0.01)          # the 2 mm spread is floored at 1 cm
    assert torch.allclose(norm.std(), torch.as_tensor(expected_std), atol=1e-9)
    out = norm(torch.tensor([[0.8, 0.0, 5.0], [10.0, 1.0, -100.0]], dtype=torch.float32))
    assert torch.allclose(out[0], torch.as_tensor((np.array([0.8, 0.0, 5.0]) - data.mean(0)) / expected_std,
                                                  dtype=torch.float32), atol=1e-4)
    assert torch.equal(out[1], torch.tensor([10.0, 10.0, -10.0]))   # clipped


def test_self_imitation_matches_its_definition_by_hand_and_is_absent_when_off():
    agent = small_agent(self_imitation=0.7)
    batch = random_batch()
    batch.mc_return = torch.tensor([2.0, 3.0, -math.inf, 1.0])       # the third's episode did not succeed
    torch.manual_seed(5)
    loss = agent.actor_losses(batch)['imitation']
    torch.manual_seed(5)
    with torch.no_grad():
        probs, log_probs = agent.task_net(batch.obs)
        x, _ = agent.param_nets(batch.obs)
        mean, log_std = agent.param_nets.distribution(batch.obs)
    expected, n = 0.0, len(batch.reward)
    for b in range(n):
        v = sum(probs[b, a].item() * agent.critic(batch.obs[b:b + 1], torch.tensor([a]), x[a, b][None]).min().item()
                for a in range(SPACE.n_types))
        a = int(batch.type_index[b])
        q = agent.critic(batch.obs[b:b + 1], batch.type_index[b:b + 1], batch.params[b:b + 1]).min().item()
        if math.isfinite(batch.mc_return[b].item()) and q > v:
            log_px = sum(squashed_gaussian_log_prob(math.atanh(float(batch.params[b, i])), float(mean[a, b, i]),
                                                    float(log_std[a, b, i])) for i in range(SPACE.param_dims[a]))
            expected -= 0.7 * (log_probs[b, a].item() + log_px) / n
    assert loss.item() == pytest.approx(expected, rel=1e-4, abs=1e-5)
    assert 'imitation' not in small_agent().actor_losses(batch)      # off by default


def test_self_imitation_pulls_the_policy_toward_a_successful_primitive():
    """The same updates on one successful transition, with and without the term: with it, the policy
    puts more likelihood on the primitive that episode ran."""
    def likelihood_after(weight):
        agent = HierarchicalSAC(OBS_DIM, SPACE, SACConfig(hidden=(16,), self_imitation=weight), seed=3)
        batch = Batch(torch.ones(8, OBS_DIM), torch.full((8,), 2), torch.tensor([[0.6, -0.4]] * 8),
                      torch.ones(8), torch.zeros(8, OBS_DIM), torch.ones(8), torch.ones(8),
                      torch.full((8,), 10.0))
        for _ in range(200):
            agent.update(batch)
        with torch.no_grad():
            _, log_probs = agent.task_net(batch.obs[:1])
            log_px = agent.param_nets.log_prob_of(batch.obs[:1], batch.type_index[:1], batch.params[:1])
        return float(log_probs[0, 2] + log_px[0])
    assert likelihood_after(1.0) > likelihood_after(0.0) + 1.0
