"""The evolver's rules as one dataclass, every field a ROS parameter of the evolver node, and their defaults
by reward mode and task."""

from __future__ import annotations

from dataclasses import dataclass, field, fields

from erlap_core.experience import LTL_GUIDANCE

from .frames import ANCHOR_RULES, GENE_FRAMES, OBJECT_FRAME
from .operators import OperatorConfig

RANKS = ('fitness', 'success_first', 'novelty', 'progress')   # what "better" is when P_s keeps, replaces, promotes
# Where a sparse reward's defaults differ (EvolverConfig.defaults). Every fitness is 0 until a first success,
# so P_s breaks the ties by progress along the task's formula, and a success of re-instantiated primitives
# joins P_s as it ran, so that it recurs. Table 2's runs chose them (docs/evolver.md).
SPARSE_DEFAULTS = {'rank': 'progress', 'keep_instantiated_successes': True}
# A dense task's own, laid over the dataclass's. nut_assembly: by fitness P_s turned away sequences that fit
# the nut on a third of fresh placements, for holders that seldom do and score more. Ranked by success first,
# ERLAP had 96 / 100 / 100 % on seeds 0-2 (a second run of seed 0: 83 %), by fitness 81 / 99 / 0 % (BENCHMARKS.md).
DENSE_TASK_DEFAULTS = {'nut_assembly': {'rank': 'success_first'}}


@dataclass
class EvolverConfig:
    """Population rules; every field is a ROS parameter of the evolver node."""
    success_size: int = 10          # |P_s|
    development_size: int = 40      # |P_d|: larger than P_s, as in the paper
    evolve_every: int = 10          # T: RL episodes between generations
    offspring: int = 8              # offspring per generation
    # C of Eq. 6 (paper: 4), on the summed reward L f: this project's fitness f is the time average of the
    # per-step reward over the horizon L, so L f is robosuite's per-step sum, the scale the paper's C = 4
    # was set on (on f itself the bonus, ~8.6 at N = 100 and n = 1, made P_d selection least-sampled-first)
    ucb_c: float = 4.0
    ema_old: float = 0.9            # alpha of Eq. 5 (paper: 0.9)
    ema_new: float = 0.1            # beta of Eq. 5 (paper: 0.1)
    seed: int = 0
    gene_frame: str = OBJECT_FRAME  # object: pose parameters relative to scene elements; world: the paper's
    anchor_rule: str = 'nearest_xy'  # how an object-frame gene picks its anchor (see frames.ANCHOR_RULES)
    rank: str = 'fitness'           # fitness: the paper's; success_first: success rate, then fitness;
    #                                 novelty: fitness, then novelty; progress: fitness, then progress
    #                                 (the default of a sparse reward, SPARSE_DEFAULTS; some dense
    #                                 tasks have their own, DENSE_TASK_DEFAULTS)
    novelty_k: int = 10             # nearest earlier outcomes a novelty is the mean distance to
    novelty_archive: int = 2000     # earlier outcomes kept for it
    keep_instantiated_successes: bool = False   # a re-instantiated execution that reached the goal joins P_s
    #                                             (on by default for a sparse reward)
    operators: OperatorConfig = field(default_factory=OperatorConfig)

    def __post_init__(self):
        if self.gene_frame not in GENE_FRAMES:
            raise ValueError(f'gene_frame must be one of {list(GENE_FRAMES)}, not {self.gene_frame!r}')
        if self.rank not in RANKS:
            raise ValueError(f'rank must be one of {list(RANKS)}, not {self.rank!r}')
        if self.novelty_k < 1 or self.novelty_archive < 1:
            raise ValueError(f'novelty_k and novelty_archive must be at least 1, got {self.novelty_k}, '
                             f'{self.novelty_archive}')
        if self.anchor_rule not in ANCHOR_RULES:
            raise ValueError(f'anchor_rule must be one of {list(ANCHOR_RULES)}, not {self.anchor_rule!r}')

    @classmethod
    def defaults(cls, reward_mode: str, task: str = '') -> dict:
        """Every field's default under ``reward_mode`` on ``task`` (but the operators'): the dataclass's, with
        SPARSE_DEFAULTS laid over them for a sparse reward (TRAPs' guidance added or not), or the task's
        DENSE_TASK_DEFAULTS for a dense one."""
        values = {f.name: f.default for f in fields(cls) if f.name != 'operators'}
        mode = reward_mode.removesuffix(LTL_GUIDANCE)
        values.update(SPARSE_DEFAULTS if mode == 'sparse' else DENSE_TASK_DEFAULTS.get(task, {}))
        return values

    @classmethod
    def from_dict(cls, values: dict) -> 'EvolverConfig':
        own = {f.name for f in fields(cls)} - {'operators'}
        ops = {f.name for f in fields(OperatorConfig)}
        return cls(**{k: v for k, v in values.items() if k in own},
                   operators=OperatorConfig(**{k: v for k, v in values.items() if k in ops}))
