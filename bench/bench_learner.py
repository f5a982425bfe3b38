"""Learner update throughput: the batched hierarchical SAC against a per-type-loop reference, in one run.

  scripts/bench learner [--batch 256] [--hidden 256] [--layers 2] [--types 5] [--threads 2] [--seconds 20]

The reference computes the same losses (Eqs. 2-4, the same exact expectation over types) the way a
direct reading of the paper would: one nn.Sequential per parameter network, and the critics called
once per type in a Python loop. The batched implementation runs twice: in float32 and with its
products in bfloat16 (``sac.update_precision``). All run alternately in rounds, so
machine noise hits them alike.
"""

from __future__ import annotations

import argparse
import math
import time
from dataclasses import replace

import torch
from erlap_core.cpu import machine_line
from erlap_core.experience import ActionSpace
from erlap_learner.policies import parameter_mask
from erlap_learner.sac import Batch, HierarchicalSAC, SACConfig, resolve_precision
from torch import nn
from torch.nn import functional as F


def mlp(in_features: int, hidden: tuple[int, ...], out_features: int) -> nn.Sequential:
    sizes = (in_features, *hidden)
    layers: list[nn.Module] = []
    for a, b in zip(sizes[:-1], sizes[1:]):
        layers += [nn.Linear(a, b), nn.ReLU()]
    layers.append(nn.Linear(sizes[-1], out_features))
    return nn.Sequential(*layers)


class LoopSAC:
    """Reference: per-type parameter networks and per-type critic calls in Python loops."""

    def __init__(self, obs_dim: int, space: ActionSpace, config: SACConfig):
        self.space, self.config = space, config
        n, d = space.n_types, space.max_dim
        self.task_net = mlp(obs_dim, config.hidden, n)
        self.param_nets = nn.ModuleList(mlp(obs_dim, config.hidden, 2 * k) for k in space.param_dims)
        in_q = obs_dim + n + d
        self.critics = nn.ModuleList(mlp(in_q, config.hidden, 1) for _ in range(2))
        self.targets = nn.ModuleList(mlp(in_q, config.hidden, 1) for _ in range(2))
        self.targets.load_state_dict(self.critics.state_dict())
        self.log_alpha_t = torch.zeros((), requires_grad=True)
        self.log_alpha_p = torch.zeros((), requires_grad=True)
        # the same optimizer as HierarchicalSAC's (fused Adam), so the two differ only in the type loop
        self.actor_opt = torch.optim.Adam([*self.task_net.parameters(), *self.param_nets.parameters()], 3e-4,
                                          fused=True)
        self.critic_opt = torch.optim.Adam(self.critics.parameters(), 3e-4, fused=True)
        self.alpha_opt = torch.optim.Adam([self.log_alpha_t, self.log_alpha_p], 3e-4, fused=True)

    def sample(self, a: int, obs):
        mean, log_std = self.param_nets[a](obs).chunk(2, -1)
        log_std = log_std.clamp(-5, 2)
        u = mean + log_std.exp() * torch.randn_like(mean)
        x = torch.tanh(u)
        logp = (-0.5 * ((u - mean) / log_std.exp()) ** 2 - log_std - 0.5 * math.log(2 * math.pi)
                - 2 * (math.log(2) - u - F.softplus(-2 * u))).sum(-1)
        return F.pad(x, (0, self.space.max_dim - x.shape[-1])), logp

    def q(self, nets, obs, a: int, x):
        onehot = F.one_hot(torch.full((obs.shape[0],), a), self.space.n_types).float()
        xi = torch.cat([obs, onehot, x], -1)
        return torch.min(nets[0](xi), nets[1](xi)).squeeze(-1)

    def update(self, b: Batch):
        n, at, ap = self.space.n_types, self.log_alpha_t.exp().detach(), self.log_alpha_p.exp().detach()
        with torch.no_grad():
            logits = F.log_softmax(self.task_net(b.next_obs), -1)
            value = 0.0
            for a in range(n):
                x, logp = self.sample(a, b.next_obs)
                soft_q = self.q(self.targets, b.next_obs, a, x) - at * logits[:, a] - ap * logp
                value = value + logits[:, a].exp() * soft_q
            y = b.reward + self.config.gamma * (1 - b.terminal) * value
        onehot = F.one_hot(b.type_index, n).float()
        xi = torch.cat([b.obs, onehot, b.params], -1)
        critic_loss = sum(0.5 * ((c(xi).squeeze(-1) - y) ** 2).mean() for c in self.critics)
        self.critic_opt.zero_grad()
        critic_loss.backward()
        self.critic_opt.step()
        log_probs = F.log_softmax(self.task_net(b.obs), -1)
        probs = log_probs.exp()
        task_loss, param_loss, gap_p = 0.0, 0.0, 0.0
        for a in range(n):
            x, logp = self.sample(a, b.obs)
            q = self.q(self.critics, b.obs, a, x)
            task_loss = task_loss + (probs[:, a] * (at * log_probs[:, a] - q.detach())).mean()
            param_loss = param_loss + (probs[:, a].detach() * (ap * logp - q)).mean()
            gap_p = gap_p + probs[:, a].detach() * (logp.detach() - self.space.param_dims[a])
        self.actor_opt.zero_grad()
        (task_loss + param_loss).backward()
        self.actor_opt.step()
        gap_t = (probs * (log_probs + 0.5 * math.log(n))).sum(-1).detach()
        alpha_loss = -(self.log_alpha_t * gap_t).mean() - (self.log_alpha_p * gap_p).mean()
        self.alpha_opt.zero_grad()
        alpha_loss.backward()
        self.alpha_opt.step()
        with torch.no_grad():
            for t, c in zip(self.targets.parameters(), self.critics.parameters()):
                t.lerp_(c, self.config.tau)


def batch(obs_dim: int, space: ActionSpace, size: int) -> Batch:
    types = torch.randint(0, space.n_types, (size,))
    params = (torch.rand(size, space.max_dim) * 2 - 1) * parameter_mask(space)[types]
    return Batch(torch.randn(size, obs_dim), types, params,
                 torch.rand(size), torch.randn(size, obs_dim), torch.zeros(size), torch.zeros(size))


def rate(update, b: Batch, seconds: float) -> float:
    n, t0 = 0, time.perf_counter()
    while time.perf_counter() - t0 < seconds:
        update(b)
        n += 1
    return n / (time.perf_counter() - t0)


def matmul_gflops(size: int, dtype: torch.dtype, seconds: float = 2.0) -> float:
    """One square product's rate: what the CPU's vector units give each precision, before any network."""
    a, b = torch.randn(size, size, dtype=dtype), torch.randn(size, size, dtype=dtype)
    for _ in range(20):
        a @ b
    n, t0 = 0, time.perf_counter()
    while time.perf_counter() - t0 < seconds:
        a @ b
        n += 1
    return 2 * size ** 3 * n / (time.perf_counter() - t0) / 1e9


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--batch', type=int, default=256)
    parser.add_argument('--hidden', type=int, default=256, help='width of every hidden layer')
    parser.add_argument('--layers', type=int, default=2, help='hidden layers per network (default 2, as trained)')
    parser.add_argument('--types', type=int, default=5)
    parser.add_argument('--obs', type=int, default=26, help='observation size (lift: 26)')
    parser.add_argument('--threads', type=int, default=2)
    parser.add_argument('--seconds', type=float, default=20.0, help='total per implementation')
    parser.add_argument('--rounds', type=int, default=4)
    args = parser.parse_args()
    print(machine_line(), flush=True)
    torch.set_num_threads(args.threads)
    torch.manual_seed(0)
    dims = (4, 4, 4, 1, 4, 4, 4, 4)[:args.types]
    space = ActionSpace(tuple(range(args.types)), dims)
    # precision named for each row: the default (auto) would be bfloat16 on some CPUs
    config = SACConfig(hidden=(args.hidden,) * args.layers, batch_size=args.batch, update_precision='float32')
    impls = {
        'batched, float32': HierarchicalSAC(args.obs, space, config).update,
        'batched, bf16 update': HierarchicalSAC(args.obs, space, replace(config, update_precision='bfloat16')).update,
        'per-type loop reference': LoopSAC(args.obs, space, config).update,
    }
    products = {str(dt).removeprefix('torch.'): matmul_gflops(args.hidden, dt)
                for dt in (torch.float32, torch.bfloat16)}
    print(f'{args.hidden}x{args.hidden} matmul, {args.threads} threads ({torch.backends.cpu.get_cpu_capability()}): '
          + ', '.join(f'{name} {g:.1f} GFLOP/s' for name, g in products.items()), flush=True)
    b = batch(args.obs, space, args.batch)
    for update in impls.values():      # warm-up
        rate(update, b, 1.0)
    rates: dict[str, list[float]] = {name: [] for name in impls}
    for _ in range(args.rounds):
        for name, update in impls.items():
            rates[name].append(rate(update, b, args.seconds / args.rounds))
    mean = {name: sum(r) / len(r) for name, r in rates.items()}
    reference = mean['per-type loop reference']
    auto, why = resolve_precision('auto')
    print(f'batch {args.batch}, hidden {args.hidden}x{args.layers}, {args.types} types, obs {args.obs}, '
          f'{args.threads} threads, {args.rounds} alternating rounds; update_precision auto is {auto} here ({why})')
    for name, r in rates.items():
        print(f'  {name:28s} {mean[name]:8.1f} updates/s  {mean[name] / reference:5.2f}x the loop   '
              f'per round: {", ".join(f"{x:.0f}" for x in r)}')


if __name__ == '__main__':
    main()
