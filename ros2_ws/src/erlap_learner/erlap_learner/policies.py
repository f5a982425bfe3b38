"""Networks of the hierarchical policy: task network, parameter networks, twin critics.

Every primitive type has its own parameter network pi_p^a and the critics are a pair, but each family is
stored as one stack of weights (``StackedLinear``) and evaluated in one batched matrix product. That is
what lets the SAC losses take the exact expectation over all types without a Python loop over types.

Parameters of types with fewer dimensions than the largest are padded: a constant mask zeroes the
padding in the actions fed to the critic and removes it from the log-probabilities.
"""

from __future__ import annotations

import math

import torch
from erlap_core.experience import ActionSpace
from torch import nn
from torch.nn import functional as F

LOG_STD_MIN, LOG_STD_MAX = -5.0, 2.0      # SAC's usual clamp of the Gaussian's log standard deviation


def parameter_mask(space: ActionSpace) -> torch.Tensor:
    """(n_types, max_dim) with 1 where a type has a real parameter, 0 on padding."""
    dims = torch.tensor(space.param_dims)
    return (torch.arange(space.max_dim)[None, :] < dims[:, None]).float()


class ObservationNormalizer(nn.Module):
    """Running mean and variance of the observations entering D; the networks see
    (s - mean) / max(std, min_std), clipped to +-clip.

    Raw observations are metres and unit quaternions: a cube's +-3 cm of placement spread is a tiny input
    next to a table height of 0.8, and without rescaling the parameter networks barely react to where the
    object is. ``min_std`` keeps near-constant entries (a resting cube's height) from being amplified past
    one unit per centimetre.
    """

    def __init__(self, dim: int, min_std: float = 0.01, clip: float = 10.0):
        super().__init__()
        self.min_std, self.clip = min_std, clip
        self.register_buffer('count', torch.zeros((), dtype=torch.float64))
        self.register_buffer('mean', torch.zeros(dim, dtype=torch.float64))
        self.register_buffer('m2', torch.zeros(dim, dtype=torch.float64))   # sum of squared deviations

    def update(self, obs: torch.Tensor) -> None:
        """Merge a batch (n, dim) into the running moments (Chan et al.'s parallel variance update)."""
        obs = obs.to(torch.float64).reshape(-1, self.mean.numel())
        n = obs.shape[0]
        if n == 0:
            return
        batch_mean = obs.mean(0)
        batch_m2 = ((obs - batch_mean) ** 2).sum(0)
        total = self.count + n
        delta = batch_mean - self.mean
        self.mean += delta * (n / total)
        self.m2 += batch_m2 + delta ** 2 * (self.count * n / total)
        self.count.copy_(total)

    def std(self) -> torch.Tensor:
        if self.count < 2:
            return torch.ones_like(self.mean)
        return (self.m2 / self.count).sqrt().clamp_min(self.min_std)

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        scaled = (obs - self.mean.to(obs.dtype)) / self.std().to(obs.dtype)
        return scaled.clamp(-self.clip, self.clip)


class StackedLinear(nn.Module):
    """``k`` independent linear layers applied in one batched matmul: (k, B, in) -> (k, B, out).

    Under ``torch.autocast`` (the bfloat16 update, see ``HierarchicalSAC.precision``) the product runs in
    bfloat16 on the CPU's AMX/AVX-512 units, accumulating in float32, while the weights stay float32.
    """

    def __init__(self, k: int, in_features: int, out_features: int):
        super().__init__()
        self.weight = nn.Parameter(torch.empty(k, in_features, out_features))
        self.bias = nn.Parameter(torch.empty(k, 1, out_features))
        bound = 1.0 / math.sqrt(in_features)    # nn.Linear's default initialization, per member
        nn.init.uniform_(self.weight, -bound, bound)
        nn.init.uniform_(self.bias, -bound, bound)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return torch.baddbmm(self.bias, x, self.weight)


class StackedMLP(nn.Module):
    """``k`` MLPs with ReLU hidden layers, evaluated together. The output is float32 whatever the compute
    precision (mixed-precision practice: the losses and distributions are computed in float32)."""

    def __init__(self, k: int, in_features: int, hidden: tuple[int, ...], out_features: int):
        super().__init__()
        sizes = (in_features, *hidden, out_features)
        self.layers = nn.ModuleList(StackedLinear(k, a, b) for a, b in zip(sizes[:-1], sizes[1:]))

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        for layer in self.layers[:-1]:
            x = torch.relu_(layer(x))      # in place: the matmul's backward does not need its output
        return self.layers[-1](x).float()


class TaskNetwork(nn.Module):
    """pi_a(a|s): logits of a categorical distribution over primitive types."""

    def __init__(self, obs_dim: int, space: ActionSpace, hidden: tuple[int, ...]):
        super().__init__()
        self.net = StackedMLP(1, obs_dim, hidden, space.n_types)

    def forward(self, obs: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """(probabilities, log-probabilities), each (B, n_types)."""
        log_probs = F.log_softmax(self.net(obs.unsqueeze(0))[0], dim=-1)
        return log_probs.exp(), log_probs


class ParameterNetworks(nn.Module):
    """pi_p^a(x|s) for every type a at once: tanh-squashed diagonal Gaussians over each type's own dims."""

    def __init__(self, obs_dim: int, space: ActionSpace, hidden: tuple[int, ...]):
        super().__init__()
        self.n_types, self.max_dim = space.n_types, space.max_dim
        self.net = StackedMLP(space.n_types, obs_dim, hidden, 2 * space.max_dim)
        self.register_buffer('mask', parameter_mask(space))

    def distribution(self, obs: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """Mean and log-std of the pre-tanh Gaussian of every type, each (n_types, B, max_dim)."""
        out = self.net(obs.unsqueeze(0).expand(self.n_types, -1, -1))
        mean, log_std = out.chunk(2, dim=-1)
        return mean, log_std.clamp(LOG_STD_MIN, LOG_STD_MAX)

    def forward(self, obs: torch.Tensor, deterministic: bool = False) -> tuple[torch.Tensor, torch.Tensor]:
        """Reparameterized sample x of every type and its log pi_p^a(x|s): (n_types, B, max_dim), (n_types, B).

        Padding dims of x are 0 and contribute nothing to the log-probability.
        """
        return self.sample(*self.distribution(obs), deterministic=deterministic)

    def sample(self, mean: torch.Tensor, log_std: torch.Tensor,
               deterministic: bool = False) -> tuple[torch.Tensor, torch.Tensor]:
        """``forward`` from a ``distribution`` already computed, so one pass can serve a sample and a
        ``log_prob_of``."""
        u = mean if deterministic else mean + log_std.exp() * torch.randn_like(mean)
        mask = self.mask[:, None, :]
        return torch.tanh(u) * mask, squashed_log_prob(u, mean, log_std, mask)

    def log_prob_of(self, obs: torch.Tensor, type_index: torch.Tensor, x: torch.Tensor,
                    distribution: tuple[torch.Tensor, torch.Tensor] | None = None) -> torch.Tensor:
        """log pi_p^a(x|s) of given parameters x (B, max_dim) of given types (B,): (B,), from ``distribution``
        (obs's, as ``distribution`` returns it) when given. Parameters at the bounds +-1 count as just inside
        them, where tanh's inverse is finite."""
        mean, log_std = self.distribution(obs) if distribution is None else distribution
        rows = torch.arange(obs.shape[0], device=obs.device)
        mean, log_std = mean[type_index, rows], log_std[type_index, rows]          # (B, max_dim)
        u = torch.atanh(x.clamp(-1.0 + BOUND_MARGIN, 1.0 - BOUND_MARGIN))
        return squashed_log_prob(u, mean, log_std, self.mask[type_index])


BOUND_MARGIN = 1e-4        # |x| <= 1 - this when a given x is scored: atanh(1 - 1e-4) = 4.95


def squashed_log_prob(u: torch.Tensor, mean: torch.Tensor, log_std: torch.Tensor, mask: torch.Tensor) -> torch.Tensor:
    """log density of x = tanh(u), u ~ N(mean, exp(log_std)^2), summed over the unmasked last dim: log N(u;
    mean, std) minus the tanh Jacobian log(1 - tanh(u)^2), written stably."""
    normal = -0.5 * ((u - mean) / log_std.exp()) ** 2 - log_std - 0.5 * math.log(2 * math.pi)
    log_jacobian = 2.0 * (math.log(2.0) - u - F.softplus(-2.0 * u))
    return ((normal - log_jacobian) * mask).sum(-1)


class TwinCritic(nn.Module):
    """Q_theta1, Q_theta2 (s, xi) with xi = (one-hot a, x): two critics in one stacked network."""

    def __init__(self, obs_dim: int, space: ActionSpace, hidden: tuple[int, ...]):
        super().__init__()
        self.n_types = space.n_types
        self.net = StackedMLP(2, obs_dim + space.n_types + space.max_dim, hidden, 1)

    def forward(self, obs: torch.Tensor, type_index: torch.Tensor, params: torch.Tensor) -> torch.Tensor:
        """Q of both critics, (2, B), for types given as indices (B,) and padded params (B, max_dim)."""
        xi = torch.cat([obs, F.one_hot(type_index, self.n_types).to(obs.dtype), params], dim=-1)
        return self.net(xi.unsqueeze(0).expand(2, -1, -1)).squeeze(-1)

    def all_types(self, obs: torch.Tensor, params: torch.Tensor) -> torch.Tensor:
        """Q of both critics for every type a with its own params: obs (B, D), params (n_types, B, max_dim)
        -> (2, n_types, B). One batched pass over n_types * B rows."""
        n, batch = params.shape[0], obs.shape[0]
        type_index = torch.arange(n, device=obs.device).repeat_interleave(batch)
        q = self.forward(obs.repeat(n, 1), type_index, params.reshape(n * batch, -1))
        return q.view(2, n, batch)
