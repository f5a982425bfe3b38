"""Hierarchical SAC over parameterized primitives (ERLAP paper, Eqs. 2-4).

The task network pi_a(a|s) picks a primitive type, the parameter network pi_p^a(x|s) of that type picks
its parameters, twin critics Q(s, xi) judge xi = (one-hot a, x). Two temperatures, alpha_t for the
discrete choice and alpha_p for the parameters, are tuned to target entropies as in SAC.

Every expectation over types E_{a ~ pi_a} in Eqs. 2-4 is computed exactly: all types' parameters are
sampled and scored in one batched pass and weighted by pi_a(a|s) (see ``policies``).
With a one-type library (the ``atomic`` primitive) the same code is flat SAC: pi_a is then certain and
alpha_t has nothing to tune.
"""

from __future__ import annotations

import copy
import math
from dataclasses import dataclass, fields, replace

import numpy as np
import torch
from erlap_core.cpu import CpuInfo, cpu_info, native_bfloat16
from erlap_core.experience import LTL_GUIDANCE, ActionSpace

from .policies import ObservationNormalizer, ParameterNetworks, TaskNetwork, TwinCritic

PRECISIONS = ('auto', 'float32', 'bfloat16')
# A dense task's own SAC defaults, laid over SACConfig's (SACConfig.defaults). cleanup: without the success
# lower bound the learner took up the populations' rare successes late, and on seed 2 not within the budget
# (ERLAP 97 / 100 / 67 % on seeds 0-2); with it, 92 / 98 / 96 % (BENCHMARKS.md).
DENSE_TASK_DEFAULTS = {'cleanup': {'success_lower_bound': True}}


def this_cpu() -> CpuInfo:
    """/proc/cpuinfo's account of the CPU, or torch's where that file is absent (not Linux)."""
    cpu = cpu_info()
    if cpu.flags:
        return cpu
    reported = {'avx512_bf16': getattr(torch.cpu, '_is_avx512_bf16_supported', bool)(),
                'amx_bf16': getattr(torch.cpu, '_is_amx_tile_supported', bool)()}
    return CpuInfo(cpu.model, frozenset(f for f, present in reported.items() if present))


def resolve_precision(requested: str, cpu: CpuInfo | None = None) -> tuple[str, str]:
    """The update's compute precision for ``requested`` ('auto', 'float32' or 'bfloat16') and why.

    'auto' takes bfloat16 only where the CPU runs bfloat16 products natively: with AMX-BF16 it is ~2x the
    float32 update, with AVX512-BF16 alone (an AMD EPYC of family 25) 1.9x, on an AVX2-only CPU ~15x slower
    (BENCHMARKS.md, "Learner update"). An explicit choice is kept whatever the CPU."""
    if requested not in PRECISIONS:
        raise ValueError(f'unknown update_precision {requested!r}; use {", ".join(PRECISIONS)}')
    if requested != 'auto':
        return requested, 'set explicitly'
    native, why = native_bfloat16(cpu or this_cpu())
    return ('bfloat16', f'auto: {why}') if native else ('float32', f'auto: {why}')


@dataclass
class SACConfig:
    """Hyperparameters; every field is also a ROS parameter of the learner node (``sac.<name>``)."""
    hidden: tuple[int, ...] = (256, 256)     # hidden layer sizes of every network
    batch_size: int = 256
    gamma: float = 0.9                       # discount per primitive: episodes are 2-20 primitives long
    tau: float = 0.005                       # Polyak rate of the target critics
    actor_lr: float = 3e-4                   # task and parameter networks (1e-3 learned reach faster, then collapsed)
    critic_lr: float = 3e-4
    alpha_lr: float = 3e-4
    initial_alpha: float = 0.2               # both temperatures start here
    # target entropies: H_t = type_entropy_scale * log(n_types) (a fraction of the uniform choice's),
    # H_p^a = param_entropy_per_dim * d_a (SAC's -dim(A) heuristic per type)
    type_entropy_scale: float = 0.5
    param_entropy_per_dim: float = -1.0
    # Rewards enter the critic multiplied by this: the sims' dense returns are time averages in [0, 1]
    # per episode, small against the entropy terms at SAC's usual temperatures.
    reward_scale: float = 10.0
    # Per-step value of an absorbing success state, worth success_reward * gamma / (1 - gamma) after a
    # terminal transition; 0: terminal means terminal. The sims' dense success reward pays the rest of the
    # horizon, but undiscounted: a state the policy can hold and bootstrap for ever (stack's lifted cube)
    # can still be worth more than the goal to the critic. Negative (the default): the task's own value,
    # TaskSpec.success_reward (0.13 on stack, nut_assembly, peg_insert and cleanup; BENCHMARKS.md,
    # "Stack at 40,000 env steps"); see for_task. An agent built without a task takes 0.
    success_reward: float = -1.0
    # Monte-Carlo lower bound on successful episodes: a transition of an episode that reached the goal gets the
    # target max(y, scale * G_t), G_t the discounted return that episode got from it (MCAC, Wilcox et al.
    # 2022, takes that max on every transition of a buffer seeded with demonstrations; here only the
    # learner's and the evolver's own episodes that reached the goal have a G_t). Under a sparse
    # reward one-step targets carry a rare success back one primitive per round of target updates; the
    # bound carries it to every primitive of the sequence at once. On by default for dense cleanup.
    success_lower_bound: bool = False
    # Self-imitation of successful episodes (0: off): the actors also maximize, times this weight, the
    # log-likelihood log pi_a(a|s) + log pi_p^a(x|s) of the primitives of episodes that reached the goal,
    # where the critic rates that primitive above the policy's own choice (the Q filter of Nair et al. 2018;
    # Oh et al. 2018 imitate their own good episodes). The policy-gradient terms move the actors only as far as
    # the critic's slope reaches; this pulls them to the populations' successes directly (cleanup's learner
    # took those up 30,000 env steps late, BENCHMARKS.md).
    self_imitation: float = 0.0
    # Compute precision of the gradient update's matrix products: 'bfloat16' runs every layer of every
    # network on the CPU's AMX/AVX-512 bf16 units (torch.autocast, products accumulated in float32); weights,
    # Adam's state, the network outputs and the losses stay float32. Acting always computes in float32.
    # 'auto' picks bfloat16 where the CPU has those units and float32 elsewhere (resolve_precision).
    update_precision: str = 'auto'
    # Observations are standardized by running statistics of D's states before every network
    # (see ObservationNormalizer); entries whose spread is below obs_min_std are scaled by 1/obs_min_std.
    normalize_observations: bool = True
    obs_min_std: float = 0.01
    obs_clip: float = 10.0

    def __post_init__(self):
        if self.update_precision not in PRECISIONS:     # refused when the node starts, not at its first update
            raise ValueError(f'unknown update_precision {self.update_precision!r}; use {", ".join(PRECISIONS)}')

    @classmethod
    def defaults(cls, reward_mode: str, task: str = '') -> dict:
        """Every field's default on ``task`` under ``reward_mode``: the dataclass's, with the task's
        DENSE_TASK_DEFAULTS laid over them for a dense reward (TRAPs' guidance added or not)."""
        values = {f.name: f.default for f in fields(cls)}
        if reward_mode.removesuffix(LTL_GUIDANCE) == 'dense':
            values.update(DENSE_TASK_DEFAULTS.get(task, {}))
        return values

    def for_task(self, task_success_reward: float) -> 'SACConfig':
        """This config with success_reward resolved: the task's value unless one was set (>= 0)."""
        return replace(self, success_reward=task_success_reward) if self.success_reward < 0 else self

    @classmethod
    def from_dict(cls, values: dict) -> 'SACConfig':
        known = {f.name for f in fields(cls)}
        unknown = set(values) - known
        if unknown:
            raise ValueError(f'unknown SAC settings {sorted(unknown)}; known: {sorted(known)}')
        values = dict(values)
        if 'hidden' in values:
            values['hidden'] = tuple(int(h) for h in values['hidden'])
        return cls(**values)


@dataclass
class Batch:
    """A minibatch from D as tensors: types as indices into the ActionSpace, params padded to max_dim."""
    obs: torch.Tensor           # (B, D)
    type_index: torch.Tensor    # (B,) int64
    params: torch.Tensor        # (B, max_dim), zeros on padding
    reward: torch.Tensor        # (B,)
    next_obs: torch.Tensor      # (B, D)
    terminal: torch.Tensor      # (B,) 1.0 where s' is terminal (no bootstrap); truncation bootstraps
    success: torch.Tensor       # (B,) 1.0 where the transition reached the goal
    mc_return: torch.Tensor | None = None   # (B,) G_t of a successful episode, -inf elsewhere (ReplayBuffer)


@dataclass
class UpdateInfo:
    critic_loss: float
    task_loss: float
    param_loss: float
    alpha_type: float
    alpha_param: float
    type_entropy: float
    q_mean: float


def absorbing_value(config: SACConfig) -> float:
    """success_reward / (1 - gamma), unscaled: the value of staying at the goal for ever (0 by default)."""
    return config.success_reward / (1.0 - config.gamma)


def bootstrapped_target(batch: Batch, next_value: torch.Tensor, config: SACConfig) -> torch.Tensor:
    """y = scale * r + gamma * ((1 - terminal) * V(s') + success * scale * absorbing_value); with
    success_lower_bound, y <- max(y, scale G_t) where the batch holds a return (successful episodes)."""
    bootstrap = (1.0 - batch.terminal) * next_value + batch.success * config.reward_scale * absorbing_value(config)
    target = config.reward_scale * batch.reward + config.gamma * bootstrap
    if not config.success_lower_bound or batch.mc_return is None:
        return target
    return torch.maximum(target, config.reward_scale * batch.mc_return)


class HierarchicalSAC:
    def __init__(self, obs_dim: int, space: ActionSpace, config: SACConfig | None = None, seed: int = 0):
        self.config = config = (config or SACConfig()).for_task(0.0)
        self.space, self.obs_dim = space, obs_dim
        torch.manual_seed(seed)
        # what the update computes in (config.update_precision may be 'auto'), and why
        self.update_precision, self.precision_reason = resolve_precision(config.update_precision)
        self.obs_normalizer = ObservationNormalizer(obs_dim, config.obs_min_std, config.obs_clip)
        self.task_net = TaskNetwork(obs_dim, space, config.hidden)
        self.param_nets = ParameterNetworks(obs_dim, space, config.hidden)
        self.critic = TwinCritic(obs_dim, space, config.hidden)
        self.critic_target = copy.deepcopy(self.critic).requires_grad_(False)
        self.log_alpha_type = torch.tensor(math.log(config.initial_alpha), requires_grad=True)
        self.log_alpha_param = torch.tensor(math.log(config.initial_alpha), requires_grad=True)
        self.target_entropy_type = config.type_entropy_scale * math.log(space.n_types)
        self.target_entropy_param = config.param_entropy_per_dim * torch.tensor(space.param_dims,
                                                                                dtype=torch.float32)
        # fused: one kernel per step instead of a Python loop over the parameter tensors (the loop took
        # ~10 % of an update here; the fused step is ~3x faster)
        self.actor_optimizer = torch.optim.Adam([*self.task_net.parameters(), *self.param_nets.parameters()],
                                                lr=config.actor_lr, fused=True)
        self.critic_optimizer = torch.optim.Adam(self.critic.parameters(), lr=config.critic_lr, fused=True)
        self.alpha_optimizer = torch.optim.Adam([self.log_alpha_type, self.log_alpha_param], lr=config.alpha_lr,
                                                fused=True)
        self.updates = 0

    @property
    def alpha_type(self) -> float:
        return float(self.log_alpha_type.detach().exp())

    @property
    def alpha_param(self) -> float:
        return float(self.log_alpha_param.detach().exp())

    # -- acting -------------------------------------------------------------------------------------
    @torch.no_grad()
    def act(self, obs: np.ndarray, deterministic: bool = False) -> tuple[int, np.ndarray]:
        """Algorithm 1 lines 6-7: a ~ pi_a(.|s), x ~ pi_p^a(.|s); deterministic = argmax type, mean params.
        Returns the erlap_msgs type constant and the type's own (unpadded) parameters."""
        s = self.network_input(torch.as_tensor(obs, dtype=torch.float32).unsqueeze(0))
        probs, _ = self.task_net(s)
        index = int(probs.argmax()) if deterministic else int(torch.multinomial(probs[0], 1))
        return self.space.types[index], self.instantiate_index(s, index, deterministic)

    @torch.no_grad()
    def instantiate(self, obs: np.ndarray, ptype: int, deterministic: bool = False) -> np.ndarray:
        """x ~ pi_p^a(.|s) for a given type a: what the evolver asks for re-instantiated primitives."""
        s = self.network_input(torch.as_tensor(obs, dtype=torch.float32).unsqueeze(0))
        return self.instantiate_index(s, self.space.index(ptype), deterministic)

    def observe(self, obs: np.ndarray) -> None:
        """Fold observations entering D, (n, obs_dim) or (obs_dim,), into the input statistics."""
        if self.config.normalize_observations:
            self.obs_normalizer.update(torch.as_tensor(np.asarray(obs, dtype=np.float32)))

    def network_input(self, obs: torch.Tensor) -> torch.Tensor:
        return self.obs_normalizer(obs) if self.config.normalize_observations else obs

    def instantiate_index(self, s: torch.Tensor, index: int, deterministic: bool) -> np.ndarray:
        x, _ = self.param_nets(s, deterministic)
        return x[index, 0, :self.space.param_dims[index]].numpy().astype(np.float32)

    # -- learning -----------------------------------------------------------------------------------
    def critic_target_value(self, batch: Batch) -> torch.Tensor:
        """The bracket of Eq. 2 with E_{a'} taken exactly over all types:
        y = r + gamma (1 - terminal) sum_a' pi_a(a'|s') [min_j Q'_j(s', a', x'_a') - alpha_t log pi_a(a'|s')
                                                          - alpha_p log pi_p^a'(x'_a'|s')],  x'_a' ~ pi_p^a'
        plus, on successful (terminal) transitions, the absorbing state's value (SACConfig.success_reward);
        with success_lower_bound, y <- max(y, scale G_t) on the transitions of successful episodes."""
        with torch.no_grad():
            probs, log_probs = self.task_net(batch.next_obs)                  # (B, T)
            next_params, next_param_log_prob = self.param_nets(batch.next_obs)  # (T, B, D), (T, B)
            q_next = self.critic_target.all_types(batch.next_obs, next_params).min(0).values   # (T, B)
            soft_q = q_next - self.alpha_type * log_probs.T - self.alpha_param * next_param_log_prob
            return bootstrapped_target(batch, (probs.T * soft_q).sum(0), self.config)

    def critic_loss(self, batch: Batch) -> tuple[torch.Tensor, torch.Tensor]:
        """Eq. 2: J_Q(theta) = (Q_theta(s, xi) - y)^2 for both critics; also returns the Q values."""
        target = self.critic_target_value(batch)
        q = self.critic(batch.obs, batch.type_index, batch.params)          # (2, B)
        return 0.5 * ((q - target) ** 2).mean(1).sum(), q.detach()

    def actor_losses(self, batch: Batch) -> dict[str, torch.Tensor]:
        """Eqs. 3 and 4 and the two temperature losses, with E_{a~pi_a} taken exactly over all types."""
        probs, log_probs = self.task_net(batch.obs)                          # (B, T)
        distribution = self.param_nets.distribution(batch.obs)              # shared with the imitation term
        params, param_log_prob = self.param_nets.sample(*distribution)       # (T, B, D), (T, B)
        self.critic.requires_grad_(False)     # the actor losses move the actors only
        q_all = self.critic.all_types(batch.obs, params).min(0).values.T    # (B, T)
        self.critic.requires_grad_(True)
        alpha_t, alpha_p = self.log_alpha_type.exp().detach(), self.log_alpha_param.exp().detach()
        # Eq. 3: J_pi_a(phi) = E_{a~pi_a}[alpha_t log pi_a(a|s) - E_{x~pi_p} Q(s, xi)]
        task_loss = (probs * (alpha_t * log_probs - q_all.detach())).sum(-1).mean()
        # Eq. 4: J_pi_p(psi) = E_{a~pi_a} E_{x~pi_p}[alpha_p log pi_p^a(x|s) - Q(s, xi)]
        param_loss = (probs.detach() * (alpha_p * param_log_prob.T - q_all)).sum(-1).mean()
        # temperatures: alpha rises while the entropy is below its target and falls while above
        type_gap = (probs * (log_probs + self.target_entropy_type)).sum(-1).detach()
        param_gap = (probs * (param_log_prob.T + self.target_entropy_param)).sum(-1).detach()
        losses = {'task': task_loss, 'param': param_loss,
                  'alpha_type': -(self.log_alpha_type * type_gap).mean(),
                  'alpha_param': -(self.log_alpha_param * param_gap).mean(),
                  'type_entropy': -(probs * log_probs).sum(-1).mean().detach()}
        if self.config.self_imitation > 0 and batch.mc_return is not None:
            losses['imitation'] = self.imitation_loss(batch, log_probs, (probs * q_all).sum(-1).detach(),
                                                      distribution)
        return losses

    def imitation_loss(self, batch: Batch, log_probs: torch.Tensor, v_policy: torch.Tensor,
                       distribution: tuple[torch.Tensor, torch.Tensor] | None = None) -> torch.Tensor:
        """SACConfig.self_imitation: -w mean_B[kept (log pi_a(a|s) + log pi_p^a(x|s))] over the batch's
        (s, a, x), kept where the episode reached the goal (a finite G_t) and min_j Q_j(s, a, x) exceeds
        the policy's E_{a~pi_a} Q(s, a, x_a)."""
        with torch.no_grad():
            q_data = self.critic(batch.obs, batch.type_index, batch.params).min(0).values
            kept = (torch.isfinite(batch.mc_return) & (q_data > v_policy)).float()
        log_type = log_probs.gather(1, batch.type_index[:, None])[:, 0]
        log_param = self.param_nets.log_prob_of(batch.obs, batch.type_index, batch.params, distribution)
        return -self.config.self_imitation * (kept * (log_type + log_param)).mean()

    def precision(self) -> torch.autocast:
        return torch.autocast('cpu', dtype=torch.bfloat16, enabled=self.update_precision == 'bfloat16')

    def update(self, batch: Batch, tune_temperatures: bool = True) -> UpdateInfo:
        """One gradient step of Algorithm 1 line 17 on every network, then the target critics' Polyak step;
        with ``tune_temperatures`` False both temperatures stay where they are."""
        # the loss methods below take network inputs: observations already standardized
        batch = replace(batch, obs=self.network_input(batch.obs), next_obs=self.network_input(batch.next_obs))
        with self.precision():
            critic_loss, q = self.critic_loss(batch)
        self.critic_optimizer.zero_grad(set_to_none=True)
        critic_loss.backward()
        self.critic_optimizer.step()
        with self.precision():     # a new region: autocast's weight casts are cached per region, and the
            loss = self.actor_losses(batch)     # critic has just stepped
        self.actor_optimizer.zero_grad(set_to_none=True)
        self.alpha_optimizer.zero_grad(set_to_none=True)
        # disjoint parameters: one backward pass fills the actors' and the temperatures' gradients
        actors = loss['task'] + loss['param'] + loss.get('imitation', 0.0)
        (actors + loss['alpha_type'] + loss['alpha_param']).backward()
        self.actor_optimizer.step()
        if tune_temperatures:
            self.alpha_optimizer.step()
        with torch.no_grad():
            torch._foreach_lerp_(list(self.critic_target.parameters()), list(self.critic.parameters()),
                                 self.config.tau)
        self.updates += 1
        return UpdateInfo(float(critic_loss.detach()), float(loss['task'].detach()), float(loss['param'].detach()),
                          self.alpha_type,
                          self.alpha_param, float(loss['type_entropy']), float(q.mean()))

    # -- state --------------------------------------------------------------------------------------
    def state_dict(self) -> dict:
        return {
            'obs_normalizer': self.obs_normalizer.state_dict(),
            'task_net': self.task_net.state_dict(), 'param_nets': self.param_nets.state_dict(),
            'critic': self.critic.state_dict(), 'critic_target': self.critic_target.state_dict(),
            'log_alpha_type': self.log_alpha_type.detach().clone(),
            'log_alpha_param': self.log_alpha_param.detach().clone(),
            'actor_optimizer': self.actor_optimizer.state_dict(),
            'critic_optimizer': self.critic_optimizer.state_dict(),
            'alpha_optimizer': self.alpha_optimizer.state_dict(),
            'updates': self.updates,
        }

    def load_state_dict(self, state: dict) -> None:
        missing = sorted(set(self.state_dict()) - set(state))
        if missing:       # e.g. obs_normalizer, added on 2026-12-12
            raise ValueError(f'the checkpoint was written by an older learner: it has no {", ".join(missing)}')
        self.obs_normalizer.load_state_dict(state['obs_normalizer'])
        self.task_net.load_state_dict(state['task_net'])
        self.param_nets.load_state_dict(state['param_nets'])
        self.critic.load_state_dict(state['critic'])
        self.critic_target.load_state_dict(state['critic_target'])
        with torch.no_grad():
            self.log_alpha_type.copy_(state['log_alpha_type'])
            self.log_alpha_param.copy_(state['log_alpha_param'])
        self.actor_optimizer.load_state_dict(state['actor_optimizer'])
        self.critic_optimizer.load_state_dict(state['critic_optimizer'])
        self.alpha_optimizer.load_state_dict(state['alpha_optimizer'])
        self.updates = int(state['updates'])
