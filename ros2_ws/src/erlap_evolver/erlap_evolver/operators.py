"""Primitive-sequence operators of ERLAP (paper: "Sequence Evolution in EA Module", Fig. 2), without ROS.

An individual is a whole primitive sequence. Crossover swaps segments of the top two of P_s; mutations
replace, delete or add a segment, or disturb every parameter with Gaussian noise. Segments are 1/4 to
1/2 of the (longer) parent's length.

Replace/delete/add change which state each later primitive starts from, so from the changed position to
the end the primitives are flagged ``reinstantiate``: the evolver asks the learner's parameter network
for their parameters when the state is known, at execution time. Gaussian offspring keep their order
and execute as they are; an object-frame gene (see ``frames``) is disturbed in physical units (cm of its
anchor-relative position, degrees of its relative yaw). Every offspring holds only valid types,
parameters in [-1, 1], and fits the cap L (primitives past it are cut).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

KINDS = ('replace', 'delete', 'add', 'gauss')


@dataclass
class Gene:
    """One primitive of a sequence: type a, normalized parameters x, re-instantiation flag, and for an
    object-frame gene its anchor (a scene element's index, or frames.GRIP) and its pose relative to it."""
    ptype: int
    params: np.ndarray            # normalized world-frame parameters (as first executed, for anchored genes)
    reinstantiate: bool = False   # the learner's parameter network instantiates it at every execution
    anchor: int | None = None     # None: a world-frame gene, executed with ``params``
    local: np.ndarray | None = None   # x, y, z (m, in the anchor's yaw frame) and yaw (rad) of its pose params

    def copy(self) -> 'Gene':
        return Gene(self.ptype, self.params.copy(), self.reinstantiate, self.anchor,
                    None if self.local is None else self.local.copy())

    def key(self) -> tuple:
        local = b'' if self.local is None else self.local.tobytes()
        return self.ptype, self.reinstantiate, self.params.tobytes(), self.anchor, local

    def to_json(self) -> dict:
        d = {'type': int(self.ptype), 'params': [float(v) for v in self.params],
             'reinstantiate': bool(self.reinstantiate)}
        if self.anchor is not None:
            d.update(anchor=int(self.anchor), local=[float(v) for v in self.local])
        return d

    @classmethod
    def from_json(cls, d: dict) -> 'Gene':
        local = np.asarray(d['local'], np.float32) if 'local' in d else None
        return cls(int(d['type']), np.asarray(d['params'], np.float32), bool(d['reinstantiate']), d.get('anchor'),
                   local)


@dataclass(frozen=True)
class Library:
    """What a valid sequence may contain: type -> (param_dim, execution length l), and the cap L."""
    types: dict[int, tuple[int, int]]
    max_execution_length: int

    @classmethod
    def from_info(cls, info) -> 'Library':
        """The library an executor serves (an erlap_core EnvInfo: its types, parameter sizes, lengths, cap)."""
        return cls({t: (d, l) for t, d, l in zip(info.space.types, info.space.param_dims, info.execution_lengths)},
                   info.max_execution_length)

    def length(self, genes: list[Gene]) -> int:
        return sum(self.types[g.ptype][1] for g in genes)

    def random_gene(self, rng: np.random.Generator) -> Gene:
        ptype = int(rng.choice(sorted(self.types)))
        dim = self.types[ptype][0]
        return Gene(ptype, rng.uniform(-1, 1, dim).astype(np.float32), reinstantiate=True)

    def valid(self, genes: list[Gene]) -> bool:
        return (len(genes) > 0 and all(g.ptype in self.types and g.params.shape == (self.types[g.ptype][0],)
                                       and np.all(np.abs(g.params) <= 1.0) and np.all(np.isfinite(g.params))
                                       for g in genes)
                and self.length(genes) <= self.max_execution_length)


@dataclass
class OperatorConfig:
    """Operator settings; ROS parameters of the evolver node under the same names."""
    crossover_prob: float = 0.3       # chance an offspring comes from crossover (else from a mutation)
    replace_prob: float = 0.25        # the mutation kind, in proportion to these four weights
    delete_prob: float = 0.25
    add_prob: float = 0.25
    gauss_prob: float = 0.25
    gauss_sigma: float = 0.1          # std of the Gaussian disturbance of world-frame parameters (normalized)
    gauss_sigma_cm: float = 1.0       # ... of an object-frame gene's anchor-relative position (cm)
    gauss_sigma_deg: float = 5.0      # ... of its anchor-relative yaw (degrees)
    segment_min: float = 0.25         # segment length bounds, as fractions of the parent's max length
    segment_max: float = 0.5


def segment_length(max_length: int, config: OperatorConfig, rng: np.random.Generator) -> int:
    """A length in [ceil(min * m), floor(max * m)], at least 1 (short parents still mutate)."""
    low = max(1, math.ceil(config.segment_min * max_length))
    high = max(low, math.floor(config.segment_max * max_length))
    return int(rng.integers(low, high + 1))


def copy_genes(genes: list[Gene]) -> list[Gene]:
    return [g.copy() for g in genes]


def disturb(gene: Gene, config: OperatorConfig, rng: np.random.Generator) -> None:
    """Fig. 2(e) on one gene: an object-frame gene's relative pose in cm and degrees, else its parameters."""
    if gene.anchor is None:
        gene.params = np.clip(gene.params + rng.normal(0.0, config.gauss_sigma, gene.params.shape), -1, 1
                              ).astype(np.float32)
        return
    sigma = np.full(gene.local.shape, config.gauss_sigma_cm / 100.0)
    if gene.local.size != 3:              # a yaw is last (x, y, z, yaw or yaw alone)
        sigma[-1] = math.radians(config.gauss_sigma_deg)
    gene.local = (gene.local + rng.normal(0.0, sigma)).astype(np.float32)


def flag_from(genes: list[Gene], start: int) -> list[Gene]:
    for g in genes[start:]:
        g.reinstantiate = True
    return genes


def fit_cap(genes: list[Gene], library: Library) -> list[Gene]:
    """Cut primitives from the end until the sequence fits the cap L (the sim would drop them anyway)."""
    while len(genes) > 1 and library.length(genes) > library.max_execution_length:
        genes.pop()
    return genes


def crossover(a: list[Gene], b: list[Gene], library: Library, config: OperatorConfig,
              rng: np.random.Generator) -> tuple[list[Gene], list[Gene]]:
    """Fig. 2(a): swap a random segment of each parent; segment length from the longer parent, at most
    the shorter parent's length."""
    k = min(segment_length(max(len(a), len(b)), config, rng), len(a), len(b))
    i, j = int(rng.integers(len(a) - k + 1)), int(rng.integers(len(b) - k + 1))
    child_a = copy_genes(a[:i]) + copy_genes(b[j:j + k]) + copy_genes(a[i + k:])
    child_b = copy_genes(b[:j]) + copy_genes(a[i:i + k]) + copy_genes(b[j + k:])
    return fit_cap(child_a, library), fit_cap(child_b, library)


def mutate(parent: list[Gene], library: Library, config: OperatorConfig,
           rng: np.random.Generator) -> tuple[list[Gene], str]:
    """One of Fig. 2(b)-(e), chosen by the configured weights. Returns the offspring and the kind."""
    weights = np.array([config.replace_prob, config.delete_prob, config.add_prob, config.gauss_prob], float)
    kind = KINDS[int(rng.choice(len(KINDS), p=weights / weights.sum()))]
    if kind == 'delete' and len(parent) < 2:
        kind = 'add'          # deleting from a one-primitive sequence would leave nothing
    genes = copy_genes(parent)
    if kind == 'gauss':
        # Fig. 2(e): noise on every parameter, order unchanged, no re-instantiation
        for g in genes:
            disturb(g, config, rng)
        return genes, kind
    k = segment_length(len(parent), config, rng)
    if kind == 'replace':     # Fig. 2(b): a segment becomes a random one of the same length
        k = min(k, len(genes))
        i = int(rng.integers(len(genes) - k + 1))
        genes[i:i + k] = [library.random_gene(rng) for _ in range(k)]
    elif kind == 'delete':    # Fig. 2(c): a segment is removed
        k = min(k, len(genes) - 1)
        i = int(rng.integers(len(genes) - k + 1))
        del genes[i:i + k]
    else:                     # Fig. 2(d): a random segment is inserted
        i = int(rng.integers(len(genes) + 1))
        genes[i:i] = [library.random_gene(rng) for _ in range(k)]
    return fit_cap(flag_from(genes, i), library), kind
